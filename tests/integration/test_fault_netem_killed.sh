#!/usr/bin/env bash
# The netem SIGKILLed in the middle of a real-time run (paper-network, tau 0.295 + 0.005)
# and restarted 2 s later. With the netem gone, the robot's loop-back headings and
# commands stop: it must leave closed loop overdue_after (0.05 s) after the last sample it
# got was due (that is within ~0.05 s of the kill), stop under its own control (grace
# 0.2 s, w1 ramped to 0 at 1 m/s^2, the wheels at rest), keep its voltages within the
# drives' limit, and re-engage once the restarted netem (which joins the run in progress)
# delivers again: 1 stop, 1 re-engagement, final mode closed_loop, and the heading and
# velocity matching the model again at the end of the run.
#
# What makes it fail, e.g.: no watchdog (the robot never leaves closed_loop), an
# overdue_after or grace that is not applied (the grace / stopping instants move), a stop
# ramp at another deceleration, a robot that does not re-engage (final mode stopped, 0
# re-engagements) or re-engages without a working loop (the tail errors), a netem that
# cannot join a run in progress (it waits for a run start and the others stall in stop).
#   tests/integration/test_fault_netem_killed.sh BUILD_DIR DOMAIN_ID
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
source "$(dirname "${BASH_SOURCE[0]}")/faults.sh"

scenario="$root/deploy/scenarios/paper-network.yaml"
duration=12      # [s] the kill at ~3.3 s, the restart at ~5.3 s, re-engaged at ~5.8 s
out="$tmp/run"
mkdir -p "$out"
args=(--scenario "$scenario" --domain "$domain" --set duration=$duration --set "output=$out")
kill_and_restart netem 60

check_exit_codes_after_kill netem
check "the restarted netem joined the run in progress" grep -q 'netem joined the run in progress' "$tmp/netem.2.log"
joined_at=$("$py" "$tools" json "$out/netem_summary.json" joined_at)
check "the restarted netem's netem_summary.json has the join time (joined_at $joined_at s, after the restart at $t_restart s)" \
  awk -v j="$joined_at" -v r="$t_restart" 'BEGIN { exit !(j ~ /^[0-9.]+$/ && j > r && j - r < 3) }'
samples2=$(ls "$out"/netem_samples.joined-*ms.csv 2>/dev/null | head -n 1)
check "the restarted netem wrote ${samples2##*/}" test -s "${samples2:-/nonexistent}"

# The robot's mode changes, from its stdout: "FROM TO TIME CAUSE" per line.
changes_from_log "$tmp/robot.log"
# It leaves closed loop ~0.052 s after the kill: the last loop-back heading was released
# 2 ms before it was due, so it was due ~2 ms after the kill, and overdue_after 0.05 s later.
check_stop_and_reengage
# DDS's second opinion: the killed netem's loop-back and downlink writers lose their liveliness.
check "the robot reports the netem's lost writers (DDS liveliness)" \
  grep -q "writer_lost: DDS: .* writer(s) of the loop-back or command stream lost their liveliness" "$tmp/robot.log"
lost=$("$py" "$tools" json "$out/robot_summary.json" dds.writers_lost)
check "robot_summary.json counts them (dds.writers_lost $lost >= 1)" test "${lost:-0}" -ge 1
check_voltages "$log" "$out/run.csv"

# No NaN or Inf in what the living processes wrote (the killed netem's netem_samples.csv
# ends wherever SIGKILL cut it).
check "no NaN or Inf in robot_log.csv, run.csv, robot.csv, operator.csv, netem_stats.csv, ${samples2##*/}" \
  tool all_finite "$log" "$out/run.csv" "$out/robot.csv" "$out/operator.csv" "$out/netem_stats.csv" "${samples2:-/nonexistent}"

# The operator's recorder has the mode changes as events, at the same times.
grep mode_change "$out/events.csv" | sed 's/^/  events.csv: /'
ev=$(grep -E '"robot",[0-9],"mode_change"' "$out/events.csv" | cut -d, -f1 | awk '{ printf "%s%.3f", (NR > 1 ? " " : ""), $1 }')
want=$(awk '{ printf "%s%.3f", (NR > 1 ? " " : ""), $3 }' "$tmp/all_changes")
check "events.csv has the robot's $n_changes mode_change events at $want s (got: $ev)" test -n "$want" -a "$ev" = "$want"

# Tracking again at the end (the operator's run.csv is complete: the operator lived).
check_tracks_again "$out/run.csv"

finish
