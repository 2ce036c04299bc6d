#!/usr/bin/env bash
# Each executable on its own: --help, bad scenarios (exit 2, one line naming the key and
# the suggestion), a missing --scenario; and shutdown on SIGTERM / SIGINT, both while
# running (real time) and while still waiting for peers.
#   tests/integration/test_processes_alone.sh BUILD_DIR DOMAIN_ID
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

names=(robot netem operator)
exes=("$robot" "$netem" "$operator")

# 1. Command line and configuration errors (nothing joins a DDS domain before these).
sed 's/tau_up:/tau_upp:/' "$paper" > "$tmp/typo.yaml"
for i in 0 1 2; do
  name=${names[$i]} exe=${exes[$i]}
  "$exe" --help > "$tmp/help.out" 2>&1
  rc=$?
  check "$name --help exits 0 (got $rc) and names --scenario" bash -c "[ $rc -eq 0 ] && grep -q -- --scenario '$tmp/help.out'"

  "$exe" --scenario "$tmp/typo.yaml" --domain "$domain" --output "$tmp/typo_$name" > "$tmp/typo.out" 2>&1
  rc=$?
  echo "  $name: $(cat "$tmp/typo.out")"
  check "$name: unknown key tau_upp exits 2 (got $rc)" test "$rc" -eq 2
  check "$name: ... with one line naming links.tau_upp and suggesting tau_up" \
    bash -c "[ \$(wc -l < '$tmp/typo.out') -eq 1 ] && grep -q \"links.tau_upp.*did you mean 'tau_up'\" '$tmp/typo.out'"

  "$exe" --scenario "$paper" --set links.tau_upp=0.3 --domain "$domain" > "$tmp/set.out" 2>&1
  rc=$?
  check "$name: an unknown --set key exits 2 naming it (got $rc: $(head -c 120 "$tmp/set.out"))" \
    bash -c "[ $rc -eq 2 ] && grep -q 'tau_upp' '$tmp/set.out'"

  "$exe" --domain "$domain" > "$tmp/missing.out" 2>&1
  rc=$?
  check "$name: a missing --scenario exits 2 (got $rc) saying so" \
    bash -c "[ $rc -eq 2 ] && grep -q -- '--scenario is required' '$tmp/missing.out'"
done

# wait_all SECONDS PID...: waits up to SECONDS for every PID to end; sets exit_codes
# (name order) and exit_after (s); a PID still alive then is killed and reported as "alive".
wait_all() {
  local limit="$1" start now p i
  shift
  local pids=("$@")
  start=$(date +%s.%N)
  while :; do
    local alive=0
    for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
    now=$(date +%s.%N)
    [ $alive -eq 0 ] && break
    awk -v a="$start" -v b="$now" -v l="$limit" 'BEGIN { exit !(b - a > l) }' && break
    sleep 0.1
  done
  exit_after=$(awk -v a="$start" -v b="$now" 'BEGIN { printf "%.2f", b - a }')
  exit_codes=()
  for i in "${!pids[@]}"; do
    p=${pids[$i]}
    if kill -0 "$p" 2>/dev/null; then
      kill -KILL "$p" 2>/dev/null
      wait "$p" 2>/dev/null
      exit_codes[$i]=alive
    else
      wait "$p"
      exit_codes[$i]=$?
    fi
  done
}

# A clean stop: 0 or 130; not a crash (SIGABRT 134, SIGSEGV 139, ...), no C++ terminate.
clean_exit() {  # clean_exit STATUS LOG
  { [ "$1" = 0 ] || [ "$1" = 130 ]; } && ! grep -qE 'terminate called|Segmentation fault|Aborted|core dumped' "$2"
}

rt=(--scenario "$paper" --domain "$domain" --clock realtime --duration 60
  --set links.tau_up=0.295 --set links.tau_down=0.005)

# 2. SIGTERM, then SIGINT, to each of the three running in real time.
for sig in TERM INT; do
  out="$tmp/sig$sig"
  mkdir -p "$out"
  pids=()
  for i in 0 1 2; do
    "${exes[$i]}" "${rt[@]}" --output "$out" > "$out/${names[$i]}.log" 2>&1 &
    pids+=($!)
    started_pids+=($!)
  done
  sleep 2.5
  running=1
  for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null || running=0; done
  check "SIG$sig: all three are still running after 2.5 s of a 60 s run" test $running -eq 1
  kill -"$sig" "${pids[@]}" 2>/dev/null
  wait_all 5 "${pids[@]}"
  for i in 0 1 2; do
    check "SIG$sig: ${names[$i]} ends within 5 s, cleanly (status ${exit_codes[$i]}, all ended after ${exit_after} s)" \
      clean_exit "${exit_codes[$i]}" "$out/${names[$i]}.log"
  done
  for f in run.csv operator.csv robot.csv netem_stats.csv netem_samples.csv; do
    check "SIG$sig: $f is closed (complete last line)" tool complete "$out/$f"
  done
  check "SIG$sig: the operator wrote summary.json" "$py" -c "import json,sys; json.load(open(sys.argv[1]))" "$out/summary.json"
  rows=$(($(wc -l < "$out/run.csv") - 1))
  check "SIG$sig: run.csv recorded the run until the signal ($rows rows, > 500)" test "$rows" -gt 500
done

# 3. SIGTERM while waiting for peers: the robot and the operator without a netem wait
#    for its link configuration; the netem alone waits for them to match. Each must stop
#    within 5 s on the signal (their discovery timeout is 10 s), with status 130.
out="$tmp/waiting"
mkdir -p "$out"
pids=()
for i in 0 2; do
  "${exes[$i]}" "${rt[@]}" --output "$out" > "$out/${names[$i]}.log" 2>&1 &
  pids+=($!)
  started_pids+=($!)
done
sleep 1
kill -TERM "${pids[@]}" 2>/dev/null
wait_all 5 "${pids[@]}"
for k in 0 1; do
  i=$((k * 2))
  check "waiting for the netem: ${names[$i]} stops on SIGTERM within 5 s with status 130 (got ${exit_codes[$k]} after ${exit_after} s; $(head -c 100 "$out/${names[$i]}.log"))" \
    test "${exit_codes[$k]}" = 130
done
"$netem" "${rt[@]}" --output "$out" > "$out/netem.log" 2>&1 &
pid=$!
started_pids+=($pid)
sleep 1
kill -TERM "$pid"
wait_all 5 "$pid"
check "waiting for robot and operator: the netem stops on SIGTERM within 5 s with status 130 (got ${exit_codes[0]} after ${exit_after} s; $(head -c 100 "$out/netem.log"))" \
  test "${exit_codes[0]}" = 130

finish
