#!/usr/bin/env bash
# bench_timer_floor's output, which bench/report.py reads: a thread per CPU, every wake-up
# measured, each kept stall at least the threshold late and in deadline order per thread,
# and a clean stop with its result on SIGTERM.
#   tests/tools/test_timer_floor.sh BENCH_TIMER_FLOOR
source "$(dirname "${BASH_SOURCE[0]}")/harness.sh"
probe="$1"
check_json() {  # FILE MIN_WAKEUPS THRESHOLD_US: prints what it found, fails on the first broken rule
  /usr/bin/python3 - "$@" <<'PY'
import json, os, sys
path, min_wakeups, threshold = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
r = json.load(open(path))
threads = r["threads"]
print("  %d threads, wake-ups %s, %d stalls kept" % (len(threads), [t["wakeups"] for t in threads], len(r["stalls"])))
assert r["threshold_us"] == threshold, r["threshold_us"]
assert sorted(t["cpu"] for t in threads) == list(range(os.cpu_count())), "one thread per CPU"
assert all(t["wakeups"] >= min_wakeups for t in threads), "every thread woke"
assert all(0 <= t["p99_us"] <= t["max_us"] for t in threads), "p99 <= max"
for cpu in range(len(threads)):
    mine = [s for s in r["stalls"] if s[0] == cpu]
    assert all(s[2] >= threshold * 1000 for s in mine), "a kept stall below the threshold"
    assert [s[1] for s in mine] == sorted(s[1] for s in mine), "stalls out of deadline order"
PY
}
# A 1 us threshold keeps nearly every wake-up: the stalls list is exercised.
"$probe" --duration 0.5 --threshold-us 1 --priority 0 > "$tmp/short.json" 2> "$tmp/short.err"
rc=$?
check "a 0.5 s run exits 0 (status $rc)" test "$rc" -eq 0
check "its JSON: a thread per CPU, ~500 wake-ups each, stalls >= 1 us in order" check_json "$tmp/short.json" 400 1
check "the kept stalls are there (threshold 1 us)" /usr/bin/python3 -c \
  "import json,sys; sys.exit(0 if len(json.load(open('$tmp/short.json'))['stalls']) > 100 else 1)"
"$probe" --duration 600 --threshold-us 500 --priority 0 > "$tmp/long.json" 2> "$tmp/long.err" &
pid=$!
sleep 1
kill -TERM "$pid"
wait "$pid"
rc=$?
check "SIGTERM ends a 600 s run at once, exit 0 (status $rc)" test "$rc" -eq 0
check "its JSON is complete" check_json "$tmp/long.json" 500 500
check "a bad option exits non-zero" bash -c "! '$probe' --threshold-us 0 > /dev/null 2>&1"
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
