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

scenario="$root/deploy/scenarios/paper-network.yaml"
duration=12      # [s] the kill at ~3.3 s, the restart at ~5.3 s, re-engaged at ~5.8 s
start_delay=0.2  # [s] run.start_delay (paper-network does not set it)
vlimit=24        # [V] safety.voltage_limit
# A grace that ends within the grace period (closed_loop -> grace -> closed_loop) is not
# a stop: on a loaded machine a stream can be 50 ms late now and then. drop_blips ALL
# prints ALL ("FROM TO TIME CAUSE" lines) without such pairs; they go to $tmp/blips.
drop_blips() {
  awk -v blips="$tmp/blips" '{ l[NR] = $0; a[NR] = $1; b[NR] = $2 }
    END { printf "" > blips
      for (i = 1; i <= NR; i++) {
        if (a[i] == "closed_loop" && b[i] == "grace" && a[i + 1] == "grace" && b[i + 1] == "closed_loop") {
          print l[i] " / " l[i + 1] > blips
          i++
          continue
        }
        print l[i]
      } }' "$1"
}
out="$tmp/run"
mkdir -p "$out"
args=(--scenario "$scenario" --domain "$domain" --set duration=$duration --set "output=$out")
t_start=$EPOCHREALTIME

# The survivors run under timeout (a stall must not outlive the test); the victim must be
# the process itself, so that SIGKILL reaches it.
"$netem" "${args[@]}" > "$tmp/netem.1.log" 2>&1 &
netem_pid=$!
started_pids+=("$netem_pid")
timeout --signal=TERM 60 "$operator" "${args[@]}" > "$tmp/operator.log" 2>&1 &
operator_pid=$!
started_pids+=("$operator_pid")
timeout --signal=TERM 60 "$robot" "${args[@]}" > "$tmp/robot.log" 2>&1 &
robot_pid=$!
started_pids+=("$robot_pid")

# Kill at ~3.3 s run time: the robot logs "engaged" start_delay before t = 0.
for _ in $(seq 200); do grep -q '\] engaged:' "$tmp/robot.log" && break; sleep 0.05; done
sleep 3.5
kill -KILL "$netem_pid"
kill_wall=$EPOCHREALTIME
wait "$netem_pid" 2>/dev/null
killed_rc=$?
sleep 2
restart_wall=$EPOCHREALTIME
timeout --signal=TERM 60 "$netem" "${args[@]}" > "$tmp/netem.2.log" 2>&1 &
netem2_pid=$!
started_pids+=("$netem2_pid")
wait "$robot_pid"; robot_rc=$?
wait "$operator_pid"; operator_rc=$?
wait "$netem2_pid"; netem2_rc=$?
wall=$(awk -v a="$t_start" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.1f", b - a }')
for f in robot operator netem.2; do
  echo "  --- $f.log (without info lines):"
  grep -v '\[info\]' "$tmp/$f.log" | sed 's/^/  /'
done

check "the killed netem died of SIGKILL (status $killed_rc)" test "$killed_rc" -eq 137
check "robot exits 0 (got $robot_rc)" test "$robot_rc" -eq 0
check "operator exits 0 (got $operator_rc)" test "$operator_rc" -eq 0
check "restarted netem exits 0 (got $netem2_rc; $wall s wall for the whole test run)" test "$netem2_rc" -eq 0
check "the restarted netem joined the run in progress" grep -q 'netem joined the run in progress' "$tmp/netem.2.log"
samples2=$(ls "$out"/netem_samples.joined-*ms.csv 2>/dev/null | head -n 1)
check "the restarted netem wrote ${samples2##*/}" test -s "${samples2:-/nonexistent}"

# The kill and the restart on the run clock.
t_kill=$("$py" "$tools" log_run_time "$tmp/robot.log" "$kill_wall" "$start_delay")
t_restart=$("$py" "$tools" log_run_time "$tmp/robot.log" "$restart_wall" "$start_delay")
echo "  measured: netem killed at t = $t_kill s, restarted at t = $t_restart s (run clock)"

# The robot's mode changes, from its stdout: "FROM TO TIME CAUSE" per line.
sed -nE 's/.*mode_change: ([a-z_]+) -> ([a-z_]+) at t = ([0-9.]+) s: (.*)$/\1 \2 \3 \4/p' "$tmp/robot.log" \
  > "$tmp/all_changes"
drop_blips "$tmp/all_changes" > "$tmp/changes"
sed 's/^/  mode change: /' "$tmp/all_changes"
sed 's/^/  transient grace, recovered within the grace period (not a stop, left out): /' "$tmp/blips"
n_changes=$(wc -l < "$tmp/all_changes")
seq_got=$(awk '{ printf "%s%s->%s", (NR > 1 ? " " : ""), $1, $2 }' "$tmp/changes")
check "mode sequence closed_loop->grace grace->stopping stopping->stopped stopped->closed_loop (got: $seq_got)" \
  test "$seq_got" = "closed_loop->grace grace->stopping stopping->stopped stopped->closed_loop"
at() { awk -v k="$1" 'NR == k { print $3 }' "$tmp/changes"; }
t_grace=$(at 1) t_stopping=$(at 2) t_stopped=$(at 3) t_closed=$(at 4)
cause=$(awk 'NR == 1 { $1 = $2 = $3 = ""; sub(/^ +/, ""); print }' "$tmp/changes")
d_grace=$(awk -v a="$t_grace" -v b="$t_kill" 'BEGIN { printf "%.4f", a - b }')
echo "  measured: left closed loop $d_grace s after the kill ($cause)"
# Expected ~0.052 s: the last loop-back heading was released 2 ms before it was due, so
# it was due ~2 ms after the kill, and overdue_after 0.05 s later. Never before the kill.
check "left closed loop 0 <= $d_grace <= 0.15 s after the kill" \
  awk -v d="$d_grace" 'BEGIN { exit !(d >= 0 && d <= 0.15) }'
d_stop=$(awk -v a="$t_stopping" -v b="$t_grace" 'BEGIN { printf "%.4f", a - b }')
check "grace lasted safety.watchdog.grace = 0.2 s (got $d_stop s)" \
  awk -v d="$d_stop" 'BEGIN { exit !(d >= 0.199 && d <= 0.201) }'
# The ramp: w1 from its value at the stop to 0 at stop_deceleration 1 m/s^2.
w1_stop=$("$py" "$tools" value_at "$out/robot_log.csv" w1 "$(awk -v t="$t_stopping" 'BEGIN { print t - 0.001 }')")
d_ramp=$(awk -v a="$t_stopped" -v b="$t_stopping" 'BEGIN { printf "%.4f", a - b }')
check "stopping -> stopped after w1 / 1 m/s^2 = $w1_stop s (got $d_ramp s)" \
  awk -v d="$d_ramp" -v w="$w1_stop" 'BEGIN { exit !(d - w <= 0.005 && w - d <= 0.005) }'
check "re-engaged after the restart, within 3 s (closed_loop at $t_closed s, restart at $t_restart s)" \
  awk -v c="$t_closed" -v r="$t_restart" 'BEGIN { exit !(c > r && c - r <= 3) }'
summary=$(grep -E '^robot: [0-9]+ mode changes' "$tmp/robot.log")
check "robot: '$summary' = $n_changes changes, 1 stop, 1 re-engagement, final closed_loop" \
  test "$summary" = "robot: $n_changes mode changes (1 stops, 1 re-engagements), final mode closed_loop"
# DDS's second opinion: the killed netem's loop-back and downlink writers lose their liveliness.
check "the robot reports the netem's lost writers (DDS liveliness)" \
  grep -q "writer_lost: DDS: .* writer(s) of the loop-back or command stream lost their liveliness" "$tmp/robot.log"

# The robot's own record at 1 kHz agrees, and shows the stop.
log="$out/robot_log.csv"
seq_log=$("$py" "$tools" mode_sequence "$log")
# (a change at an inner step shows at the next 1 ms row)
seq_want="closed_loop@0.000 $(awk '{ x = $3 * 1000; c = int(x); if (x - c > 1e-6) c++
  printf "%s%s@%.3f", (NR > 1 ? " " : ""), $2, c / 1000 }' "$tmp/all_changes")"
echo "  robot_log.csv: $seq_log"
check "robot_log.csv goes through the same modes at the same 1 kHz rows" test -n "$seq_log" -a "$seq_log" = "$seq_want"
read -r v_entry <<< "$("$py" "$tools" value_at "$log" v "$t_stopped")"
read -r v_rest n_rest <<< "$("$py" "$tools" max_abs_in_modes "$log" v 4 0.6)"
# The wheels lag the ramp (the velocity loop's double pole at -10/s): |v| ~0.2 m/s when
# the ramp reaches 0, < 0.01 m/s 0.4 s later.
echo "  measured: v = $v_entry m/s when the ramp reached 0; max |v| while stopped, from 0.6 s on: $v_rest m/s ($n_rest rows)"
check "at rest while stopped: max |v| = $v_rest m/s < 0.01 m/s from 0.6 s after stopping on ($n_rest rows)" \
  bash -c "[ '$n_rest' -ge 100 ] && awk -v v='$v_rest' 'BEGIN { exit !(v < 0.01) }'"
for f in "$log" "$out/run.csv"; do
  for c in voltage_l voltage_r; do
    m=$("$py" "$tools" max_abs "$f" "$c")
    check "${f##*/}: max |$c| = $m V <= $vlimit V" le "$m" "$vlimit"
  done
done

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
read -r e2 n2 from2 <<< "$("$py" "$tools" tail_max_abs "$out/run.csv" err_y2 3)"
read -r e1 n1 from1 <<< "$("$py" "$tools" tail_max_abs "$out/run.csv" err_y1 2)"
echo "  measured: max |err_y2| over the last 3 s (from $from2 s, $n2 rows) = $e2 rad; max |err_y1| over the last 2 s = $e1 m/s"
check "tracks again: max |err_y2| over the last 3 s = $e2 rad < 1e-3" le "$e2" 1e-3
check "tracks again: max |err_y1| over the last 2 s = $e1 m/s < 1e-3" le "$e1" 1e-3
check "run.csv covers the whole run ($n2 rows in the last 3 s)" test "$n2" -ge 2900

finish
