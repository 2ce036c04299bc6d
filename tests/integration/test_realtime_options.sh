#!/usr/bin/env bash
# The real-time path's options on each executable (docs/realtime.md): bad values exit 2
# with one line naming the flag; in a real-time run the process is on SCHED_FIFO, pinned
# when asked, with its memory locked, as the kernel reports it (chrt, /proc); where that
# is not permitted (capabilities dropped), one warning line each, and the process runs on.
# Each process runs alone: it gives up after run.discovery_timeout (1 s) for want of
# peers, exit 1, which is all these checks need.
#   tests/integration/test_realtime_options.sh BUILD_DIR DOMAIN_ID
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

names=(robot netem operator)
exes=("$robot" "$netem" "$operator")
rt=(--clock realtime --set links.tau_up=0.295 --set links.tau_down=0.005 --set run.discovery_timeout=1
  --domain "$domain")

# 1. Bad values: exit 2, one line naming the flag, before anything joins a domain.
for i in 0 1 2; do
  name=${names[$i]} exe=${exes[$i]}
  for bad in "--rt-priority 100:--rt-priority" "--rt-priority -1:--rt-priority" "--cpu 4096:--cpu" \
    "--spin-us 1000:--spin-us" "--spin-us -5:--spin-us" "--loop-boost -1:--loop-boost" \
    "--loop-boost 80:--loop-boost"; do
    opt=${bad%%:*} flag=${bad#*:}
    # shellcheck disable=SC2086
    "$exe" --scenario "$paper" "${rt[@]}" --output "$tmp/bad_$name" $opt > "$tmp/bad.out" 2>&1
    rc=$?
    check "$name $opt: exit 2 (got $rc), one line naming $flag: $(head -c 160 "$tmp/bad.out")" \
      bash -c "[ $rc -eq 2 ] && [ \$(wc -l < '$tmp/bad.out') -eq 1 ] && grep -q -- '$flag' '$tmp/bad.out'"
  done
  # The thread-id cache's switch (common/dds/thread_id_cache.hpp) is read as the program
  # starts: that each executable refuses a bad value shows the cache is linked into it,
  # and its syscall() in the dynamic symbols, that Fast DDS gets that one.
  DDMR_THREAD_ID_CACHE=sometimes "$exe" --scenario "$paper" "${rt[@]}" --output "$tmp/bad_$name" > "$tmp/bad.out" 2>&1
  rc=$?
  check "$name DDMR_THREAD_ID_CACHE=sometimes: exit 2 (got $rc), one line naming it: $(head -c 160 "$tmp/bad.out")" \
    bash -c "[ $rc -eq 2 ] && [ \$(wc -l < '$tmp/bad.out') -eq 1 ] && grep -q DDMR_THREAD_ID_CACHE '$tmp/bad.out'"
  check "$name exports its own syscall()" bash -c "nm -D --defined-only '$exe' | grep -qw syscall"
done

# run_alone NAME EXE [prefix command...] :: [options...]: starts EXE in real time, reads
# its scheduler, affinity and locked memory from the kernel half a second in, waits for it.
run_alone() {
  local name="$1" exe="$2"
  shift 2
  local prefix=()
  while [ "$1" != "::" ]; do prefix+=("$1"); shift; done
  shift
  "${prefix[@]}" "$exe" --scenario "$paper" "${rt[@]}" --output "$tmp/alone_$name" "$@" > "$tmp/$name.out" 2>&1 &
  local pid=$!
  started_pids+=("$pid")
  sleep 0.5
  local main
  main=$(pgrep -n -P "$pid" 2>/dev/null || echo "$pid")  # the executable, not a capsh in front
  [ -d "/proc/$main" ] || main=$pid
  policy=$(chrt -p "$main" 2>/dev/null | tr '\n' ' ')
  threads_fifo=$(ps -L -o policy= -p "$main" 2>/dev/null | sort | uniq -c | tr '\n' ' ')
  cpus=$(sed -n 's/^Cpus_allowed_list:\t*//p' "/proc/$main/status" 2>/dev/null)
  locked=$(sed -n 's/^VmLck:[ \t]*//p' "/proc/$main/status" 2>/dev/null)
  wait "$pid"
  alone_rc=$?
}

# 2. Permitted (this test runs as root, or with CAP_SYS_NICE and CAP_IPC_LOCK): applied.
if [ "$(id -u)" -eq 0 ]; then
  for i in 0 1 2; do
    name=${names[$i]} exe=${exes[$i]}
    run_alone "$name" "$exe" :: --cpu 0
    echo "  $name: $(grep 'real time:' "$tmp/$name.out" | sed 's/^.*\] //'); kernel: $policy; threads: $threads_fifo; CPUs $cpus; VmLck $locked"
    check "$name: says SCHED_FIFO 20, CPU 0, memory locked, spin 50 us, loop boost 1" \
      grep -q "$name: real time: SCHED_FIFO 20, CPU 0, memory locked, spin 50 us, loop boost 1" "$tmp/$name.out"
    check "$name: the kernel has it on SCHED_FIFO priority 20" \
      bash -c "echo '$policy' | grep -q 'SCHED_FIFO' && echo '$policy' | grep -q 'priority: 20'"
    check "$name: every thread (Fast DDS's too) is on SCHED_FIFO ($threads_fifo)" \
      bash -c "echo '$threads_fifo' | grep -q 'FF' && ! echo '$threads_fifo' | grep -q 'TS'"
    check "$name: pinned to CPU 0 (allowed: $cpus)" test "$cpus" = "0"
    check "$name: memory locked (VmLck $locked)" bash -c "[ -n '$locked' ] && [ '${locked%% *}' -gt 0 ]"
    check "$name: no warning about the real-time setup" bash -c "! grep -q 'not permitted\|not locked\|not pinned' '$tmp/$name.out'"
    check "$name: still ran (exit 1 for want of peers, got $alone_rc)" test "$alone_rc" -eq 1
  done
fi

# 3. Not permitted: capabilities dropped, no real-time or locking limit. One warning
# line each; the process runs on, on the normal scheduler.
if command -v capsh > /dev/null && [ "$(id -u)" -eq 0 ]; then
  for i in 0 1 2; do
    name=${names[$i]} exe=${exes[$i]}
    run_alone "$name" "$exe" capsh --drop=cap_sys_nice,cap_ipc_lock -- -c 'ulimit -r 0; ulimit -l 64; exec "$0" "$@"' ::
    echo "  $name without CAP_SYS_NICE, CAP_IPC_LOCK: $(grep -c '\[warning\]' "$tmp/$name.out") warnings; kernel: $policy"
    check "$name: one line saying SCHED_FIFO is not permitted" \
      bash -c "[ \$(grep -c 'SCHED_FIFO priority 20 not permitted.*running on the normal scheduler' '$tmp/$name.out') -eq 1 ]"
    check "$name: one line saying memory is not locked" \
      bash -c "[ \$(grep -c 'memory not locked: needs CAP_IPC_LOCK' '$tmp/$name.out') -eq 1 ]"
    check "$name: the kernel has it on the normal scheduler ($policy)" bash -c "echo '$policy' | grep -q 'SCHED_OTHER'"
    check "$name: still ran (exit 1 for want of peers, got $alone_rc)" test "$alone_rc" -eq 1
  done
else
  echo "  (no capsh, or not root: the not-permitted case is not checked here)"
fi

# 4. --rt-priority 0 --no-mlock: nothing applied, nothing warned.
run_alone robot "$robot" :: --rt-priority 0 --no-mlock
check "robot --rt-priority 0 --no-mlock: normal scheduler, memory not locked, no warning" \
  bash -c "grep -q 'robot: real time: normal scheduler, any CPU, memory not locked' '$tmp/robot.out' &&
           ! grep -q 'not permitted' '$tmp/robot.out' && echo '$policy' | grep -q SCHED_OTHER"

finish
