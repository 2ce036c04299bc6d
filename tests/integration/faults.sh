# Shared by the fault tests (sourced after common.sh, not run):
#   source faults.sh
# The robot's mode changes as "FROM TO TIME CAUSE" lines, the kill-and-restart of one of
# the three processes, and the checks every fault test makes at the end.
vlimit=24        # [V] safety.voltage_limit
start_delay=0.2  # [s] run.start_delay (paper-network does not set it)
matches() { [[ $1 =~ $2 ]]; }  # matches STRING ERE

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

# changes_from_log ROBOT_LOG, changes_from_events EVENTS_CSV: the robot's mode changes
# from its stdout or from the recorder's events.csv into $tmp/all_changes, and without
# the blips into $tmp/changes; both printed; sets n_changes (all of them).
changes_from_log() {
  sed -nE 's/.*mode_change: ([a-z_]+) -> ([a-z_]+) at t = ([0-9.]+) s: (.*)$/\1 \2 \3 \4/p' "$1" > "$tmp/all_changes"
  split_changes
}
changes_from_events() {
  sed -nE 's/^([0-9.]+),"robot",[0-9],"mode_change","([a-z_]+) -> ([a-z_]+) at t = [0-9.]+ s: (.*)"$/\2 \3 \1 \4/p' \
    "$1" > "$tmp/all_changes"
  split_changes
}
split_changes() {
  drop_blips "$tmp/all_changes" > "$tmp/changes"
  sed 's/^/  mode change: /' "$tmp/all_changes"
  sed 's/^/  transient grace, recovered within the grace period (not a stop, left out): /' "$tmp/blips"
  n_changes=$(wc -l < "$tmp/all_changes")
}

# kill_and_restart VICTIM LIMIT: runs netem, operator and robot with "${args[@]}"; at ~3.3 s
# run time (3.5 s after the robot logged "engaged", start_delay before t = 0) kills VICTIM
# with SIGKILL and restarts it 2 s later. The survivors and the restarted one run under
# `timeout LIMIT` (a stall must not outlive the test); the victim runs bare, so that
# SIGKILL reaches the process itself. Logs: $tmp/NAME.log, the victim's $tmp/VICTIM.1.log
# and .2.log (printed without info lines). Sets killed_rc, rc[NAME] (the restarted one
# under its name), wall, t_kill and t_restart (on the run clock, from the first robot's log).
declare -A rc
kill_and_restart() {
  local victim="$1" limit="$2" name first_robot_log="$tmp/robot.log" t_start kill_wall restart_wall
  local -A pid
  [ "$victim" = robot ] && first_robot_log="$tmp/robot.1.log"
  t_start=$EPOCHREALTIME
  for name in netem operator robot; do
    if [ "$name" = "$victim" ]; then
      "${!name}" "${args[@]}" > "$tmp/$name.1.log" 2>&1 &
    else
      timeout --signal=TERM "$limit" "${!name}" "${args[@]}" > "$tmp/$name.log" 2>&1 &
    fi
    pid[$name]=$!
    started_pids+=("${pid[$name]}")
  done
  for _ in $(seq 200); do grep -q '\] engaged:' "$first_robot_log" && break; sleep 0.05; done
  sleep 3.5
  kill -KILL "${pid[$victim]}"
  kill_wall=$EPOCHREALTIME
  wait "${pid[$victim]}" 2>/dev/null
  killed_rc=$?
  sleep 2
  restart_wall=$EPOCHREALTIME
  timeout --signal=TERM "$limit" "${!victim}" "${args[@]}" > "$tmp/$victim.2.log" 2>&1 &
  pid[$victim]=$!
  started_pids+=("${pid[$victim]}")
  for name in robot netem operator; do
    wait "${pid[$name]}"
    rc[$name]=$?
  done
  wall=$(awk -v a="$t_start" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.1f", b - a }')
  for name in netem operator robot; do
    [ "$name" = "$victim" ] && name="$victim.2"
    echo "  --- $name.log (without info lines):"
    grep -v '\[info\]' "$tmp/$name.log" | sed 's/^/  /'
  done
  t_kill=$("$py" "$tools" log_run_time "$first_robot_log" "$kill_wall" "$start_delay")
  t_restart=$("$py" "$tools" log_run_time "$first_robot_log" "$restart_wall" "$start_delay")
  echo "  measured: $victim killed at t = $t_kill s, restarted at t = $t_restart s (run clock)"
}

# check_exit_codes_after_kill VICTIM (after kill_and_restart VICTIM): the killed one died
# of SIGKILL, the two others carried on and exit 0, and so does the restarted one.
check_exit_codes_after_kill() {
  local victim="$1" name
  check "the killed $victim died of SIGKILL (status $killed_rc)" test "$killed_rc" -eq 137
  for name in robot netem operator; do
    [ "$name" = "$victim" ] && continue
    check "$name carried on and exits 0 (got ${rc[$name]})" test "${rc[$name]}" -eq 0
  done
  check "restarted $victim exits 0 (got ${rc[$victim]}; $wall s wall for the whole test run)" test "${rc[$victim]}" -eq 0
}

# largest_stall_ms RUN_DIR: the longest the host held a node back in a launch run, in ms:
# the largest of the netem's release error maxima (each link) and the loop timing maxima
# of the operator and the robot, from RUN_DIR/logs. A hold-up longer than the watchdog's
# overdue_after makes an input overdue however right the code is; the tests that time a
# watchdog instant read this to tell the host's doing from the code's.
largest_stall_ms() {
  cat "$1/logs/netem.log" "$1/logs/operator.log" |
    sed -nE 's/.*(release error|loop timing).* max ([0-9.]+) us.*/\2/p' |
    awk 'BEGIN { m = -1 } { if ($1 > m) m = $1 } END { if (m < 0) exit 1; printf "%.1f", m / 1000 }'
}

# check_voltages FILE...: |voltage_l|, |voltage_r| <= vlimit in every FILE.
check_voltages() {
  local f c m
  for f in "$@"; do
    for c in voltage_l voltage_r; do
      m=$("$py" "$tools" max_abs "$f" "$c")
      check "${f#$out/}: max |$c| = $m V <= $vlimit V" le "$m" "$vlimit"
    done
  done
}

# check_tracks_again RUN_CSV [DURATION]: max |err_y2| over the last 3 s and |err_y1| over
# the last 2 s below 1e-3, with the rows of a full 3 s; with DURATION, those rows must
# reach the end of the run.
check_tracks_again() {
  local e1 e2 n1 n2 from1 from2
  read -r e2 n2 from2 <<< "$("$py" "$tools" tail_max_abs "$1" err_y2 3)"
  read -r e1 n1 from1 <<< "$("$py" "$tools" tail_max_abs "$1" err_y1 2)"
  echo "  measured (${1#$out/}): max |err_y2| over the last 3 s (from $from2 s, $n2 rows) = $e2 rad;" \
    "max |err_y1| over the last 2 s = $e1 m/s"
  check "tracks again: max |err_y2| over the last 3 s = $e2 rad < 1e-3" le "$e2" 1e-3
  check "tracks again: max |err_y1| over the last 2 s = $e1 m/s < 1e-3" le "$e1" 1e-3
  if [ $# -ge 2 ]; then
    check "${1#$out/} reaches the end of the run ($n2 rows in its last 3 s, from $from2 s)" \
      bash -c "[ '$n2' -ge 2900 ] && awk -v f='$from2' -v d=$2 'BEGIN { exit !(f + 3 >= d - 0.01) }'"
  else
    check "${1#$out/} covers the end of the run ($n2 rows in the last 3 s)" test "$n2" -ge 2900
  fi
}

# check_stop_and_reengage: after changes_from_log and kill_and_restart, the checks of a kill
# and a restart: the robot went closed_loop -> grace -> stopping -> stopped -> closed_loop,
# left closed loop within 0.15 s after the kill (never before), graced 0.2 s, ramped w1 to
# 0 at 1 m/s^2, re-engaged within 3 s of the restart, and its robot_log.csv shows the same
# modes and the wheels at rest while stopped. Sets t_grace, t_stopping, t_stopped,
# t_closed, cause (of leaving closed loop) and log (robot_log.csv).
check_stop_and_reengage() {
  seq_got=$(awk '{ printf "%s%s->%s", (NR > 1 ? " " : ""), $1, $2 }' "$tmp/changes")
  check "mode sequence closed_loop->grace grace->stopping stopping->stopped stopped->closed_loop (got: $seq_got)" \
    test "$seq_got" = "closed_loop->grace grace->stopping stopping->stopped stopped->closed_loop"
  at() { awk -v k="$1" 'NR == k { print $3 }' "$tmp/changes"; }
  t_grace=$(at 1) t_stopping=$(at 2) t_stopped=$(at 3) t_closed=$(at 4)
  cause=$(awk 'NR == 1 { $1 = $2 = $3 = ""; sub(/^ +/, ""); print }' "$tmp/changes")
  d_grace=$(awk -v a="$t_grace" -v b="$t_kill" 'BEGIN { printf "%.4f", a - b }')
  echo "  measured: left closed loop $d_grace s after the kill ($cause)"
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
  summary=$("$py" "$tools" json "$out/robot_summary.json" mode_changes stops reengagements final_mode)
  check "robot_summary.json: mode changes, stops, re-engagements, final mode '$summary' = $n_changes 1 1 closed_loop" \
    test "$summary" = "$n_changes 1 1 closed_loop"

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
}
