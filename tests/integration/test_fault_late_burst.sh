#!/usr/bin/env bash
# A late burst on the uplink, in lockstep (deterministic): paper.yaml (tau_up 0.3,
# tau_down 0) with links.uplink.episodes: [{kind: delay, start: 2.0, duration: 0.5,
# extra_delay: 0.4}]. Every uplink heading stamped in [2.0, 2.5) gets 0.4 s of network
# delay on top of the link's 0, beyond its 0.3 s hold: the netem drops exactly those 500
# as late, loses none. The operator extrapolates its heading stamped 1.999 s; the robot
# sees it overdue by 0.051 s > overdue_after in the command of 2.350 s: grace at exactly
# 2.350 s, stopping at 2.550 s (grace 0.2 s); the headings stamped from 2.5 s on reach the
# operator at 2.8 s, and recover_after 0.2 s later, at exactly 3.000 s, the robot
# re-engages (the ramp, 0.55 m/s at 1 m/s^2, has not reached 0 by then: no stopped). The
# control stays bounded, and the whole run is bit for bit the in-process simulator's
# (ddmr-sim runs the same SafeMode and netem episodes), and the same on a second run.
#
# What makes it fail, e.g.: an episode applied to other stamps or not beyond the hold
# (late != 500, or lost / late rows outside [2.0, 2.5)), a late sample delivered anyway
# (the operator would use a heading after its hold: no grace, and run.csv differs from
# the simulator's), a watchdog threshold off by a step (the instants are exact here), a
# process that drifts from the simulator in the safe mode (cmp fails), or any
# non-determinism in the three processes' safe mode (the second run differs).
#   tests/integration/test_fault_late_burst.sh BUILD_DIR DOMAIN_ID
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
source "$(dirname "${BASH_SOURCE[0]}")/faults.sh"

scenario="$tmp/late-burst.yaml"
sed 's/^  tau_down:.*/&\n  uplink:\n    episodes: [{kind: delay, start: 2.0, duration: 0.5, extra_delay: 0.4}]/' "$paper" > "$scenario"
check "scenario: the late-burst episode is in links.uplink" \
  bash -c "sed -n '/^links:/,/^rates:/p' '$scenario' | grep -qE '^    episodes: \[\{kind: delay, start: 2.0, duration: 0.5, extra_delay: 0.4\}\]'"

out="$tmp/a"
launch "$out" "$scenario" lockstep --timeout 60
check "lockstep: the three processes exit 0 (${launch_wall} s wall)" test "$launch_rc" -eq 0

# The netem: exactly the burst late, nothing lost.
for link in uplink loopback downlink; do
  for field in lost late; do
    declare "${link}_$field=$("$py" "$tools" netem_stat "$out/netem_summary.json" "$link" "$field")"
  done
done
check "netem: uplink late = $uplink_late, exactly the 500 samples stamped in [2.0, 2.5)" test "$uplink_late" = 500
check "netem: nothing lost (uplink $uplink_lost, loop-back $loopback_lost, downlink $downlink_lost), nothing else late (loop-back $loopback_late, downlink $downlink_late)" \
  test "$uplink_lost/$loopback_lost/$downlink_lost/$loopback_late/$downlink_late" = 0/0/0/0/0
read -r n_late first last <<< "$("$py" "$tools" fate_stamps "$out/netem_samples.csv" 0 2)"
check "netem_samples.csv: the late uplink offers are the stamps 2.000 .. 2.499 ($n_late, $first .. $last)" \
  test "$n_late $first $last" = "500 2.000 2.499"

# The robot's mode changes (events.csv): exact in lockstep.
sed -nE 's/^([0-9.]+),"robot",[0-9],"mode_change","([a-z_]+) -> ([a-z_]+) at t = [0-9.]+ s: (.*)"$/\2 \3 \1 \4/p' \
  "$out/events.csv" > "$tmp/changes"
sed 's/^/  mode change: /' "$tmp/changes"
got=$(awk '{ printf "%s%s@%.4f", (NR > 1 ? " " : ""), $2, $3 }' "$tmp/changes")
check "mode changes grace@2.3500 stopping@2.5500 closed_loop@3.0000 (got: $got)" \
  test "$got" = "grace@2.3500 stopping@2.5500 closed_loop@3.0000"
cause=$(awk 'NR == 1 { $1 = $2 = $3 = ""; sub(/^ +/, ""); print }' "$tmp/changes")
check "the cause names the uplink ('$cause')" matches "$cause" '\(uplink\)'
summary=$("$py" "$tools" json "$out/robot_summary.json" mode_changes stops reengagements final_mode)
check "robot_summary.json: mode changes, stops, re-engagements, final mode '$summary' = 3 1 1 closed_loop" \
  test "$summary" = "3 1 1 closed_loop"
seq_log=$("$py" "$tools" mode_sequence "$out/robot_log.csv")
check "robot_log.csv: $seq_log" test "$seq_log" = "closed_loop@0.000 grace@2.350 stopping@2.550 closed_loop@3.000"
v_min=$("$py" - "$out/robot_log.csv" <<'EOF'
import sys
import numpy as np
with open(sys.argv[1]) as f:
    h = f.readline().strip().split(",")
d = np.loadtxt(sys.argv[1], delimiter=",", skiprows=1)
print("%.4f" % d[:, h.index("v")].min())
EOF
)
echo "  measured: the stop slowed the robot to v = $v_min m/s before it re-engaged"

# Bounded control, finite records.
check_voltages "$out/robot_log.csv" "$out/run.csv"
check "no NaN or Inf in robot_log.csv, run.csv, robot.csv, operator.csv, netem_samples.csv" \
  tool all_finite "$out/robot_log.csv" "$out/run.csv" "$out/robot.csv" "$out/operator.csv" "$out/netem_samples.csv"
read -r e1 _ <<< "$("$py" "$tools" tail_max_abs "$out/run.csv" err_y1 0.5)"
read -r e2 _ <<< "$("$py" "$tools" tail_max_abs "$out/run.csv" err_y2 0.5)"
echo "  measured: max |err_y2| over the last 0.5 s = $e2 rad, max |err_y1| = $e1 m/s (1 s after re-engaging)"

# The in-process simulator computes the same run, bit for bit.
simulate "$tmp/sim" "$scenario"
check "ddmr-sim exits 0" test "$sim_rc" -eq 0
sed 's/^/  /' "$tmp/sim.sim"
if cmp -s "$out/run.csv" "$tmp/sim/run.csv"; then
  pass "run.csv is byte-identical to ddmr-sim's ($(($(wc -l < "$out/run.csv") - 1)) rows)"
else
  fail "run.csv is byte-identical to ddmr-sim's"
  tool compare "$out/run.csv" "$tmp/sim/run.csv" 0
fi
check "the netem's statistics equal the simulator's" tool stats_vs_sim "$out/netem_summary.json" "$tmp/sim/summary.json"
sim_modes=$("$py" "$tools" json "$tmp/sim/summary.json" mode_changes reengagements final_mode)
check "ddmr-sim's safe mode: 3 mode changes, 1 re-engagement, final closed_loop (got: $sim_modes)" \
  test "$sim_modes" = "3 1 closed_loop"

# Deterministic: a second run gives the same bytes.
launch "$tmp/b" "$scenario" lockstep --timeout 60
check "second lockstep run exits 0 (${launch_wall} s wall)" test "$launch_rc" -eq 0
for f in run.csv robot_log.csv events.csv; do
  check "the second run's $f is byte-identical" cmp "$out/$f" "$tmp/b/$f"
done

finish
