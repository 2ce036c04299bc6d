#!/usr/bin/env bash
# Configuration mismatches found while running (issue: faults):
#  1. A robot_id that nobody serves: the robot waits run.discovery_timeout, then exits 1
#     with one line naming its id and the ids the netem on the domain serves.
#  2. A netem restarted during a real-time run with another delay (replaced once robot and
#     operator have seen it): the robot refuses it (it stops, mode_change "refused: ..."
#     naming both values), the operator withholds its commands; both keep running to the
#     end and report it. Undone (the netem restarted with the engaged delay), the robot
#     re-engages.
#   tests/integration/test_config_mismatch_at_run_time.sh BUILD_DIR DOMAIN_ID
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

# 1. robot_id 7 while the netem serves robot_id 1.
out="$tmp/unserved"
mkdir -p "$out"
common=(--scenario "$paper" --clock lockstep --domain "$domain" --output "$out" --quiet --set run.discovery_timeout=2)
"$netem" "${common[@]}" > "$out/netem.log" 2>&1 &
netem_pid=$!
started_pids+=("$netem_pid")
timeout 30 "$robot" "${common[@]}" --set run.robot_id=7 > "$out/robot.log" 2>&1
rc=$?
sed 's/^/  robot.log: /' "$out/robot.log"
check "an unserved robot exits 1 (got $rc)" test "$rc" -eq 1
check "its one line names its robot_id and the one the netem serves" \
  grep -q "no link configuration for robot_id 7 within run.discovery_timeout (2.0* s); on domain $domain the netem serves robot_id 1, not 7" \
  "$out/robot.log"
check "it is one line" test "$(wc -l < "$out/robot.log")" -eq 1
kill -TERM "$netem_pid" 2>/dev/null
wait "$netem_pid" 2>/dev/null

# 2. Real time, 12 s: the netem is replaced at ~2.5 s by one with tau_up 0.35 s, and once
#    the robot has refused that, by one with the engaged 0.295 s again.
out="$tmp/changed"
mkdir -p "$out"
scenario="$root/deploy/scenarios/paper-network.yaml"
common=(--scenario "$scenario" --domain "$domain" --set duration=12)
"$netem" "${common[@]}" --output "$out/netem1" > "$out/netem1.log" 2>&1 &
n1=$!
started_pids+=("$n1")
"$operator" "${common[@]}" --output "$out" > "$out/operator.log" 2>&1 &
op=$!
started_pids+=("$op")
"$robot" "${common[@]}" --output "$out" > "$out/robot.log" 2>&1 &
rb=$!
started_pids+=("$rb")
sleep 3
kill -KILL "$n1"
"$netem" "${common[@]}" --set links.tau_up=0.35 --output "$out/netem2" > "$out/netem2.log" 2>&1 &
n2=$!
started_pids+=("$n2")
# Until robot and operator have both seen it (each discovers a new participant on its own,
# which can take seconds on a loaded machine).
for _ in $(seq 1 80); do
  grep -q "config_mismatch" "$out/robot.log" && grep -q "config_mismatch" "$out/operator.log" && break
  sleep 0.1
done
sleep 0.5
kill -KILL "$n2"
"$netem" "${common[@]}" --output "$out/netem3" > "$out/netem3.log" 2>&1 &
n3=$!
started_pids+=("$n3")
wait "$rb"; rb_rc=$?
wait "$op"; op_rc=$?
wait "$n3"; n3_rc=$?
grep -E "config_mismatch|mode_change" "$out/robot.log" | cut -c 1-240 | sed 's/^/  robot: /'
grep -E "config_mismatch" "$out/operator.log" | cut -c 1-240 | sed 's/^/  operator: /'
check "robot, operator and the last netem exit 0 (got $rb_rc, $op_rc, $n3_rc)" \
  test "$rb_rc" -eq 0 -a "$op_rc" -eq 0 -a "$n3_rc" -eq 0
[ "$n3_rc" -eq 0 ] || sed 's/^/  netem3.log: /' "$out/netem3.log"
check "the robot names the changed delay with both values" \
  grep -q "config_mismatch: the netem's link configuration changed during the run: tau_up 0.350000 s, tau_down 0.005000 s (new) vs tau_up 0.295000 s, tau_down 0.005000 s (in use); refusing it: stopping" \
  "$out/robot.log"
# Refused, the robot does not re-engage (it was already stopping: the first netem died).
refused_at=$(grep -n "refusing it: stopping" "$out/robot.log" | head -1 | cut -d: -f1)
undone_at=$(grep -n "matches again" "$out/robot.log" | head -1 | cut -d: -f1)
check "the robot does not re-engage while refused (lines $refused_at..$undone_at of its log)" \
  test -n "$refused_at" -a -n "$undone_at" -a \
  "$(sed -n "${refused_at:-1},${undone_at:-1}p" "$out/robot.log" | grep -c -- "-> closed_loop")" -eq 0
withheld=$("$py" "$tools" json "$out/summary.json" operator.commands_withheld)
check "the operator withholds its commands meanwhile (summary.json: operator.commands_withheld $withheld)" \
  test "${withheld:-0}" -gt 0
refusals=$("$py" "$tools" json "$out/robot_summary.json" config_refusals)
check "the robot counts the refused change (robot_summary.json: config_refusals $refusals)" test "${refusals:-0}" -ge 1
check "both see the engaged delay again" \
  test "$(grep -c "config_mismatch.*\(matches again\|engaged ones again\)" "$out/robot.log" "$out/operator.log" | awk -F: '{ s += $2 } END { print s }')" -ge 2
final=$("$py" "$tools" json "$out/robot_summary.json" final_mode)
check "the robot re-engages and ends in closed loop (robot_summary.json: final_mode $final)" test "$final" = closed_loop
check "the events of both are recorded" \
  test "$(grep -c config_mismatch "$out/events.csv")" -ge 3

finish
