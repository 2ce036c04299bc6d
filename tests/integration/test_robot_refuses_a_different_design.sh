#!/usr/bin/env bash
# The robot derives its layer-2 tuning itself and engages only if the operator's
# published design is the same: with k2 = 0.2 on the robot and 0.1 on the operator, the
# robot exits 2 with one line naming the field and both values.
#   tests/integration/test_robot_refuses_a_different_design.sh BUILD_DIR DOMAIN_ID
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

out="$tmp/mismatch"
mkdir -p "$out"
common=(--scenario "$paper" --clock lockstep --domain "$domain" --output "$out" --quiet)
"$netem" "${common[@]}" > "$out/netem.log" 2>&1 &
started_pids+=($!)
"$operator" "${common[@]}" > "$out/operator.log" 2>&1 &
started_pids+=($!)
timeout 60 "$robot" "${common[@]}" --set design.k2=0.2 > "$out/robot.log" 2>&1
rc=$?
sed 's/^/  robot.log: /' "$out/robot.log"
check "the robot exits with status 2 (got $rc)" test "$rc" -eq 2
check "its message names the first differing field and both values" \
  grep -q "configuration error: design.k2: the operator's design differs from the robot's: k2 = 0.1.* (operator) vs 0.2.* (robot); refusing to engage" \
  "$out/robot.log"
check "it is one line" test "$(wc -l < "$out/robot.log")" -eq 1

finish
