# The timer probe beside a run, for bench/run.sh and bench/netem_robots.sh (sourced; they
# set $build): bench_timer_floor, a thread per CPU on SCHED_FIFO 80 (as cyclictest -p 80),
# keeping every wake-up 500 us late or more with its time, so that each release the netem
# made after its gate can be set beside what the host's timer did meanwhile
# (bench/report.py judge_past_gate). One probe at a time.
timer_probe_pid=""
timer_probe_start() {  # BASE: its result into BASE.json, its log into BASE.log
  "$build/bench/bench_timer_floor" --duration 1200 --priority 80 --threshold-us 500 > "$1.json" 2> "$1.log" &
  timer_probe_pid=$!
}
timer_probe_stop() {  # ends it; its exit status (0 when none runs)
  [ -n "$timer_probe_pid" ] || return 0
  local pid="$timer_probe_pid"
  timer_probe_pid=""
  kill -TERM "$pid"
  wait "$pid"
}
timer_probe_kill() {  # ends it without a result, on a failure
  [ -z "$timer_probe_pid" ] || kill "$timer_probe_pid" 2> /dev/null
  timer_probe_pid=""
}
