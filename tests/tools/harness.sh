# What the tool tests share (sourced): a scratch folder, check NAME COMMAND... counting
# passes and failures, JSON and number helpers, and the closing "N passed, N failed".
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
passed=0
failed=0
check() {  # check NAME COMMAND...: passes when the command succeeds
  local name="$1"
  shift
  if "$@"; then passed=$((passed + 1)); echo "PASS: $name"; else failed=$((failed + 1)); echo "FAIL: $name"; fi
}
# json_value FILE KEY: the value at a dotted KEY of a JSON file (csvtools.py json).
json_value() { /usr/bin/python3 "$root/tests/integration/csvtools.py" json "$1" "$2"; }
below() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a + 0 <= b + 0) }'; }
