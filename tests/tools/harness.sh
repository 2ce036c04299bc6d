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
# expect_config_error NAME PATTERN TOOL ARGS...: the tool exits 2 with exactly one line on
# stderr, matching PATTERN (a configuration error names the option or key and the rule).
expect_config_error() {
  local name="$1" pattern="$2"
  shift 2
  "$@" > /dev/null 2> "$tmp/err.txt"
  local rc=$?
  if [ $rc -eq 2 ] && [ "$(wc -l < "$tmp/err.txt")" -eq 1 ] && grep -q -- "$pattern" "$tmp/err.txt"; then
    passed=$((passed + 1)); echo "PASS: $name"
  else
    failed=$((failed + 1)); echo "FAIL: $name (exit $rc)"; cat "$tmp/err.txt"
  fi
}
