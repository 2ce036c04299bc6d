#!/usr/bin/env bash
# How many participant lease checks the netem runs on its peers during the four-robot
# lockstep test (tests/integration/test_four_robots.sh). Each one can race, in Fast DDS
# 2.9.1, with the orderly leave of the peer it checks, and abort the netem (assertion in
# PDP::check_remote_participant_liveliness); lockstep participants announce an infinite
# lease (dds::ParticipantOptions::infinite_lease) so that none runs. Counted with a gdb
# breakpoint on that function (the library's exported symbol), the netem under gdb.
#   bench/lease_checks.sh [domain_id]          (default 59; needs gdb)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${DDMR_BUILD_DIR:-$root/build}"
domain="${1:-59}"
command -v gdb > /dev/null || { echo "lease_checks: gdb is not installed (apt-get install gdb)" >&2; exit 2; }
symbol=_ZN8eprosima8fastrtps4rtps3PDP35check_remote_participant_livelinessEPNS1_20ParticipantProxyDataE
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

# A build directory whose netem is a wrapper running the real one under gdb.
mkdir -p "$tmp/build/netem"
for entry in "$build"/*; do
  [ "$(basename "$entry")" = netem ] || ln -s "$entry" "$tmp/build/$(basename "$entry")"
done
cat > "$tmp/count.gdb" << EOF
set pagination off
set breakpoint pending on
set \$checks = 0
break $symbol
commands
silent
set \$checks = \$checks + 1
continue
end
run
printf "lease checks: %d\n", \$checks
EOF
cat > "$tmp/build/netem/ddmr-netem" << EOF
#!/usr/bin/env bash
exec gdb -q -batch -x "$tmp/count.gdb" --args "$build/netem/ddmr-netem" "\$@"
EOF
chmod +x "$tmp/build/netem/ddmr-netem"

rc=0
DDMR_KEEP_TEST_OUTPUT=1 bash "$root/tests/integration/test_four_robots.sh" "$tmp/build" "$domain" > "$tmp/test.log" 2>&1 || rc=$?
out=$(grep -o "kept the test's files in [^ ]*" "$tmp/test.log" | awk '{ print $NF }')
echo "four-robot test: $(grep -E "^[0-9]+ passed" "$tmp/test.log") (exit $rc)"
grep -q "^Breakpoint 1 .* pending" "$out/lockstep/netem.log" ||
  { echo "lease_checks: gdb did not set its breakpoint on $symbol" >&2; exit 1; }
grep "^lease checks:" "$out/lockstep/netem.log" | sed 's/^/netem /' ||
  { echo "lease_checks: the netem under gdb did not finish (see $out/lockstep/netem.log)" >&2; exit 1; }
rm -rf "$out"
