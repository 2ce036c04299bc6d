#!/usr/bin/env bash
# The operator SIGKILLed in the middle of a real-time run (paper-network, tau 0.295 +
# 0.005) and restarted 2 s later. With the operator gone, no commands come: the robot
# must leave closed loop overdue_after (0.05 s) after the last command was due (that is
# ~0.055 s after the kill), name the commands as the cause, stop under its own control
# (grace 0.2 s, w1 ramped to 0 at 1 m/s^2, the wheels at rest), keep its voltages within
# the drives' limit, and re-engage once the restarted operator (which joins the run in
# progress, its records in <output>/joined-<ms>ms/) commands again: 1 stop, 1
# re-engagement, final mode closed_loop. The robot-side checks read robot_log.csv (the
# first operator's records end wherever SIGKILL cut them); the restarted operator's
# run.csv must show the model matched again at its end, and it must exit 0.
#
# What makes it fail, e.g.: no watchdog on the commands (the robot extrapolates the last
# command forever and never leaves closed_loop), a grace or ramp not applied, a robot
# that does not re-engage, an operator that cannot join a run in progress (it would start
# a run of its own at t = 0 and wait for a run start, or write over the first operator's
# files), or a joined operator whose model is not brought to the run's time (its run.csv
# errors at the end).
#   tests/integration/test_fault_operator_killed.sh BUILD_DIR DOMAIN_ID
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
source "$(dirname "${BASH_SOURCE[0]}")/faults.sh"

scenario="$root/deploy/scenarios/paper-network.yaml"
duration=12      # [s] the kill at ~3.3 s, the restart at ~5.3 s, re-engaged at ~6 s
out="$tmp/run"
mkdir -p "$out"
args=(--scenario "$scenario" --domain "$domain" --set duration=$duration --set "output=$out")
kill_and_restart operator 60

check_exit_codes_after_kill operator
joined=$(ls -d "$out"/joined-*ms 2>/dev/null | head -n 1)
check "the restarted operator joined the run in progress, its records in ${joined##*/}" \
  bash -c "grep -q 'operator joined the run in progress' '$tmp/operator.2.log' && [ -s '${joined:-/nonexistent}/run.csv' ]"
joined="${joined:-/nonexistent}"

# The robot's mode changes, from its stdout: "FROM TO TIME CAUSE" per line.
changes_from_log "$tmp/robot.log"
# It leaves closed loop ~0.055 s after the kill: the last command, stamped at the kill,
# was due tau_down = 5 ms later, and overdue overdue_after 0.05 s after that.
check_stop_and_reengage
check "the cause is the commands ('$cause')" matches "$cause" '^commands [0-9.]+ s overdue$'
check_voltages "$log" "$joined/run.csv"

# No NaN or Inf in what the living processes wrote (the killed operator's files end
# wherever SIGKILL cut them).
check "no NaN or Inf in robot_log.csv, netem_samples.csv and the restarted operator's CSV files" \
  tool all_finite "$log" "$out/netem_samples.csv" "$joined/run.csv" "$joined/robot.csv" "$joined/operator.csv" \
  "$joined/netem_stats.csv"

# The restarted operator records the events from its joining on: the re-engagement.
grep -E 'mode_change|joined' "$joined/events.csv" | sed 's/^/  joined events.csv: /'
want=$(awk 'NR == 4 { printf "%.3f", $3 }' "$tmp/changes")
check "the restarted operator's events.csv has the re-engagement at $want s" \
  grep -qE "^${want:-x}0*,\"robot\",[0-9],\"mode_change\",\"stopped -> closed_loop" "$joined/events.csv"

# Tracking again at the end of the restarted operator's run.csv.
check_tracks_again "$joined/run.csv" "$duration"

finish
