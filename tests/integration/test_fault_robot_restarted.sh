#!/usr/bin/env bash
# The robot SIGKILLed in the middle of a real-time run (paper-network, tau 0.295 + 0.005)
# and restarted 2 s later; the netem and the operator carry on (and exit 0). The new
# robot learns from the netem's link configuration that a run is in progress and joins
# it: it says so (a joined event; joined_at in robot_summary.joined-<ms>ms.json), writes
# robot_log.joined-<ms>ms.csv, starts stopped (mode stopping/stopped: it has no inputs of
# its own yet) and engages once its inputs have been on time for recover_after (its first
# loop-back heading is due tau = 0.3 s after it joined, so no earlier than join + 0.5 s);
# its final mode is closed_loop.
# The simulated plant restarts with the process (at the operating point, heading 1 rad
# against the model's 1.2), so the heading error must decay in closed loop: the
# operator's run.csv must show the model matched again at its end. The operator records
# fewer robot rows than the run has (the gap while no robot ran): that is expected.
#
# What makes it fail, e.g.: a restarted robot that starts a run of its own at t = 0
# (no joined report, robot_log.csv overwritten, the netem and operator see stamps from
# the past), one that engages at once on nothing (first row in closed_loop, or engaged
# before join + 0.5 s), one that never engages (final mode stopped), or a loop that does
# not re-converge (the tail errors).
#   tests/integration/test_fault_robot_restarted.sh BUILD_DIR DOMAIN_ID
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
source "$(dirname "${BASH_SOURCE[0]}")/faults.sh"

scenario="$root/deploy/scenarios/paper-network.yaml"
# [s] the kill at ~3.3 s, the restart at ~5.3 s, engaged at ~6 s; the heading error from
# the new plant's 0.2 rad decays below 1e-3 rad by ~12 s, hence 16 s.
duration=16
out="$tmp/run"
mkdir -p "$out"
args=(--scenario "$scenario" --domain "$domain" --set duration=$duration --set "output=$out")
kill_and_restart robot 80

check_exit_codes_after_kill robot

report=$(ls "$out"/robot_summary.joined-*ms.json 2>/dev/null | head -n 1)
report="${report:-/nonexistent}"
# joined_at is on the sensor grid (1 ms): to 3 decimals, as events.csv's time column starts.
t_join=$("$py" "$tools" json "$report" joined_at | awk 'NF { printf "%.3f", $1 }')
check "the new robot joined the run in progress: ${report##*/} joined_at ${t_join:-?} s, after its restart" \
  awk -v j="${t_join:-x}" -v r="$t_restart" 'BEGIN { exit !(j ~ /^[0-9.]+$/ && j > r && j - r < 3) }'
log=$(ls "$out"/robot_log.joined-*ms.csv 2>/dev/null | head -n 1)
check "the new robot wrote its own log ${log##*/} (robot_log.csv kept)" \
  bash -c "[ -s '${log:-/nonexistent}' ] && [ -s '$out/robot_log.csv' ]"
log="${log:-/nonexistent}"

# Its modes: from stopping / stopped to closed_loop, once its inputs are on time.
changes_from_log "$tmp/robot.2.log"
seq_log=$("$py" "$tools" mode_sequence "$log")
echo "  ${log##*/}: $seq_log"
check "the new robot starts stopped (its log's first mode: ${seq_log%% *})" \
  matches "$seq_log" '^(stopping|stopped)@'
last_mode="${seq_log##* }"
check "the new robot ends in closed_loop (its log's last mode: $last_mode)" test "${last_mode%@*}" = closed_loop
t_closed=$(awk '$2 == "closed_loop" { print $3; exit }' "$tmp/changes")
cause=$(awk '$2 == "closed_loop" { $1 = $2 = $3 = ""; sub(/^ +/, ""); print; exit }' "$tmp/changes")
d_engage=$(awk -v c="${t_closed:-nan}" -v j="${t_join:-nan}" 'BEGIN { printf "%.4f", c - j }')
echo "  measured: engaged $d_engage s after joining ($cause)"
check "engaged 0.5 <= $d_engage <= 2 s after joining (tau + recover_after at the earliest)" \
  awk -v d="$d_engage" 'BEGIN { exit !(d >= 0.499 && d <= 2) }'
summary=$("$py" "$tools" json "$report" mode_changes stops reengagements final_mode)
check "new robot: mode changes, stops, re-engagements, final mode '$summary' = $n_changes 0 1 closed_loop" \
  test "$summary" = "$n_changes 0 1 closed_loop"
read -r v_rest n_rest <<< "$("$py" "$tools" max_abs_in_modes "$log" v 4 0.6)"
echo "  measured: max |v| while stopped, from 0.6 s on: $v_rest m/s ($n_rest rows; the new robot may engage before it is at rest)"
check "at rest if it stayed stopped 0.6 s: max |v| = $v_rest m/s < 0.01 m/s" \
  bash -c "[ '$v_rest' = none ] || awk -v v='$v_rest' 'BEGIN { exit !(v < 0.01) }'"
check_voltages "$log" "$out/run.csv"

# The operator's record: a gap while no robot ran, the new robot's rows after it.
grep -hE 'recorded [0-9]+ of [0-9]+ robot telemetry rows' "$tmp/operator.log" | sed 's/^/  /'
check "no NaN or Inf in ${log##*/}, run.csv, robot.csv, operator.csv, netem_samples.csv, netem_stats.csv" \
  tool all_finite "$log" "$out/run.csv" "$out/robot.csv" "$out/operator.csv" "$out/netem_samples.csv" \
  "$out/netem_stats.csv"
seq_run=$("$py" "$tools" mode_sequence "$out/run.csv")
echo "  run.csv: $seq_run"
grep -E '"robot",[0-9],"(joined|mode_change)"' "$out/events.csv" | sed 's/^/  events.csv: /'
check "events.csv has the new robot's joined event at $t_join s" \
  grep -qE "^${t_join:-x}0*,\"robot\",[0-9],\"joined\"" "$out/events.csv"
check "events.csv has its engagement at $t_closed s" \
  grep -qE "^${t_closed:-x}0*,\"robot\",[0-9],\"mode_change\",\"[a-z]+ -> closed_loop" "$out/events.csv"

check_tracks_again "$out/run.csv" "$duration"

finish
