#!/usr/bin/env bash
# A 1 s outage of the uplink (robot -> operator headings) in a real-time run of
# paper-network (tau 0.295 + 0.005), 9 s, through deploy/launch.sh: the scenario key
# links.uplink.episodes: [{kind: outage, start: 3.0, duration: 1.0}] makes the netem lose
# every uplink heading stamped in [3.0, 4.0). The operator extrapolates its last heading
# (stamped 2.999 s, due 3.294 s); each command carries the stamp of the heading it used,
# so the robot sees the operator's heading overdue by > overdue_after 0.05 s in the
# command computed at 3.345 s, which reaches it tau_down later: grace at ~3.350 s, with
# the uplink named as the cause; stopping 0.2 s later; once the headings stamped from
# 4.0 s on reach the operator (4.295 s) and its commands the robot (4.300 s), every input
# is on time, and recover_after 0.2 s later, at ~4.500 s, it re-engages. The model must be
# matched again at the end.
#
# What makes it fail, e.g.: a watchdog that ignores the operator's heading stamp in the
# commands (the robot would run on regardless: no mode change, or a cause other than
# the uplink), an outage episode the netem does not apply (lost < 1000), a grace /
# recover_after not applied (the instants move; after a host stall longer than
# overdue_after, only an early grace or re-engagement is caught), a robot that does not
# re-engage, a re-engagement that is not bumpless enough to keep the voltages within the
# limit, or a loop that does not re-converge (the tail errors).
#   tests/integration/test_fault_uplink_outage.sh BUILD_DIR DOMAIN_ID
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
source "$(dirname "${BASH_SOURCE[0]}")/faults.sh"

scenario="$tmp/uplink-outage.yaml"
sed 's/^  uplink:.*/&\n    episodes: [{kind: outage, start: 3.0, duration: 1.0}]/' \
  "$root/deploy/scenarios/paper-network.yaml" > "$scenario"
check "scenario: the outage episode is in links.uplink" \
  bash -c "sed -n '/^  uplink:/,/^  loopback:/p' '$scenario' | grep -q 'episodes: \[{kind: outage, start: 3.0, duration: 1.0}\]'"

out="$tmp/run"
launch "$out" "$scenario" realtime --duration 9 --timeout 60
check "the three processes exit 0 (${launch_wall} s wall for 9 s)" test "$launch_rc" -eq 0

# The netem lost the whole outage.
lost=$("$py" "$tools" netem_stat "$out/netem_summary.json" uplink lost)
check "netem: uplink lost $lost >= 1000 (the outage's 1000 samples and ~1 % of the rest)" test "${lost:-0}" -ge 1000
read -r n_out first last <<< "$("$py" "$tools" fate_stamps "$out/netem_samples.csv" 0 1 3.0 4.0)"
check "netem_samples.csv: every uplink heading stamped in [3.0, 4.0) lost ($n_out, stamps $first .. $last)" \
  test "$n_out" -eq 1000
read -r n_loop _ <<< "$("$py" "$tools" fate_stamps "$out/netem_samples.csv" 1 1 3.0 4.0)"
echo "  measured: loop-back headings lost in [3.0, 4.0): $n_loop (its 1 % loss only)"
check "the outage is on the uplink only: loop-back lost $n_loop < 100 in [3.0, 4.0)" test "$n_loop" -lt 100

# The robot's mode changes, as the recorder has them (events.csv): "FROM TO TIME CAUSE".
changes_from_events "$out/events.csv"
seq_got=$(awk '{ printf "%s%s", (NR > 1 ? " " : ""), $2 }' "$tmp/changes")
check "mode sequence grace, stopping, [stopped,] closed_loop (got: $seq_got)" \
  bash -c "[ '$seq_got' = 'grace stopping stopped closed_loop' ] || [ '$seq_got' = 'grace stopping closed_loop' ]"
t_grace=$(awk 'NR == 1 { print $3 }' "$tmp/changes")
t_stopping=$(awk '$2 == "stopping" { print $3; exit }' "$tmp/changes")
t_closed=$(awk '$2 == "closed_loop" { print $3; exit }' "$tmp/changes")
cause=$(awk 'NR == 1 { $1 = $2 = $3 = ""; sub(/^ +/, ""); print }' "$tmp/changes")
stop_cause=$(awk '$2 == "stopping" { $1 = $2 = $3 = ""; sub(/^ +/, ""); print; exit }' "$tmp/changes")
echo "  measured: grace at $t_grace s ($cause), stopping at $t_stopping s, closed_loop at $t_closed s"
# A host stall longer than overdue_after (0.05 s) makes an input overdue however right
# the code is: that is the watchdog doing its job. After such a stall the grace may begin
# before the outage's heading is overdue (then the uplink is the cause of the stop, not
# of the grace), and the re-engagement, whose recover_after wait a stall restarts, need
# only come before the tail that must track.
stall=$(largest_stall_ms "$out")
echo "  measured: the longest hold-up of a node by the host: ${stall:-?} ms (netem release error, loop timing)"
earliest=3.3 latest=4.6 uplink_named="$cause"
if awk -v s="${stall:-0}" 'BEGIN { exit !(s >= 45) }'; then
  earliest=3.0 latest=5.5 uplink_named="$cause / $stop_cause"
  echo "  a stall of ${stall} ms >= 45 ms can make an input overdue: grace from $earliest s, re-engagement until $latest s"
fi
check "left closed loop at $earliest <= $t_grace <= 3.45 s (heading 2.999 due 3.294 + 0.05 overdue + tau_down)" \
  awk -v t="${t_grace:-x}" -v lo="$earliest" 'BEGIN { exit !(t ~ /^[0-9.]+$/ && t >= lo && t <= 3.45) }'
check "the cause names the uplink ('$uplink_named')" matches "$uplink_named" '\(uplink\)'
check "stopping a grace of 0.2 s later ($t_stopping s)" \
  awk -v a="${t_stopping:-x}" -v b="${t_grace:-0}" 'BEGIN { exit !(a ~ /^[0-9.]+$/ && a - b >= 0.199 && a - b <= 0.201) }'
check "re-engaged at 4.49 <= $t_closed <= $latest s (outage end 4.0 + tau 0.3 + recover_after 0.2)" \
  awk -v t="${t_closed:-x}" -v hi="$latest" 'BEGIN { exit !(t ~ /^[0-9.]+$/ && t >= 4.49 && t <= hi) }'
summary=$("$py" "$tools" json "$out/robot_summary.json" mode_changes stops reengagements final_mode)
check "robot_summary.json: mode changes, stops, re-engagements, final mode '$summary' = $n_changes 1 1 closed_loop" \
  test "$summary" = "$n_changes 1 1 closed_loop"
seq_log=$("$py" "$tools" mode_sequence "$out/robot_log.csv")
echo "  robot_log.csv: $seq_log"
check "robot_log.csv goes through the same modes" \
  test "$(echo "$seq_log" | sed -E 's/@[0-9.]+//g')" = "closed_loop $(awk '{ print $2 }' "$tmp/all_changes" | paste -sd' ' -)"

check_voltages "$out/robot_log.csv" "$out/run.csv"
check "no NaN or Inf in robot_log.csv, run.csv, robot.csv, operator.csv, netem_samples.csv, netem_stats.csv" \
  tool all_finite "$out/robot_log.csv" "$out/run.csv" "$out/robot.csv" "$out/operator.csv" "$out/netem_samples.csv" \
  "$out/netem_stats.csv"

check_tracks_again "$out/run.csv"

finish
