#!/usr/bin/env bash
# How many robots one netem serves at 1 kHz (or DDMR_BENCH_RATE) before its release error p99 exceeds 100 us.
# For N = 1, 2, 4, ...: one netem serving robots 1..N (--serve), each on the paper-network
# links (20-250 ms jitter, 1 % loss), fed by bench_netem_load (N synthetic robots and
# operators in one process, so that the robots' own simulation does not compete for the
# cores). Prints, per N, the worst and the median p99 over every robot and link, and the
# largest N whose worst p99 stays within the bound. With K processes, K netem processes
# share the robots (deploy/netem-pool.sh). ROBOTS: the largest N (then N = 1, 2, 4, ...
# up to it), or the list of N to try, comma-separated (e.g. 1,4,16).
# On a host of two CPUs or more the load runs on CPU 0 and the netem processes on the
# others (as a deployment would keep the netem off the robots' cores); DDMR_BENCH_PIN=0
# leaves all on any CPU. DDMR_BENCH_KEEP=DIR keeps each robot's netem_summary.json of
# each N as DIR/n<N>/r<k>.json (bench/run.sh judges the releases past their gate).
# DDMR_BENCH_RATE=HZ runs the links at HZ instead of 1 kHz (rates.sensor and .operator),
# with the low-rate split of tests/integration/test_low_rate_realtime.sh: release lead and
# tau_down one period, tau_up 0.3 s less one period. DDMR_BENCH_PHASES=spread starts robot k
# of N k/N of a period after the first (independent robots), instead of all at one
# instant (aligned, the default: every release instant holds one write per robot and link).
# DDMR_BENCH_NETEM_ARGS: further options for every netem process (e.g. "--loop-boost 0").
# DDMR_BENCH_PROBE=DIR runs the timer probe (bench_timer_floor: SCHED_FIFO 80, a thread
# per CPU) beside each N, into DIR/n<N>.json (log DIR/n<N>.log): what the host's timer did
# on the netem's CPU while that N ran, the floor measured at the same time.
#   bench/netem_robots.sh [ROBOTS] [duration_s] [bound_us] [K]     (defaults 32 5 100 1)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${DDMR_BUILD_DIR:-$root/build}"
robots="${1:-32}" duration="${2:-5}" bound="${3:-100}" processes="${4:-1}"
if [[ "$robots" == *,* ]]; then
  IFS=, read -r -a counts <<< "$robots"
else
  counts=()
  for ((n = 1; n <= robots; n *= 2)); do counts+=("$n"); done
fi
domain=70
rate_set=()
if [ -n "${DDMR_BENCH_RATE:-}" ]; then
  [[ "$DDMR_BENCH_RATE" =~ ^[1-9][0-9]*$ ]] && [ "$DDMR_BENCH_RATE" -le 1000 ] ||
    { echo "netem_robots.sh: DDMR_BENCH_RATE must be a rate in Hz, 1-1000, got '$DDMR_BENCH_RATE'" >&2; exit 2; }
  period=$(awk -v r="$DDMR_BENCH_RATE" 'BEGIN { printf "%.9g", 1 / r }')
  up=$(awk -v r="$DDMR_BENCH_RATE" 'BEGIN { printf "%.9g", 0.3 - 1 / r }')
  rate_set=(--set "rates.sensor=$DDMR_BENCH_RATE" --set "rates.operator=$DDMR_BENCH_RATE"
    --set "run.release_lead=$period" --set "links.tau_down=$period" --set "links.tau_up=$up")
fi
read -r -a netem_args <<< "${DDMR_BENCH_NETEM_ARGS:-}"
phases="${DDMR_BENCH_PHASES:-aligned}"
[ "$phases" = aligned ] || [ "$phases" = spread ] ||
  { echo "netem_robots.sh: DDMR_BENCH_PHASES must be aligned or spread, got '$phases'" >&2; exit 2; }
load_pin=() pool_pin=()
if [ "${DDMR_BENCH_PIN:-1}" != 0 ] && [ "$(nproc)" -ge 2 ]; then
  load_pin=(--cpu 0)
  pool_pin=(--cpus "$(seq -s, 1 $(($(nproc) - 1)))")
fi
tmp="$(mktemp -d)"

scenario() {  # K FILE
  sed -e "s|^output: .*|output: $tmp/r$1|" -e "s|^run:|run:\n  robot_id: $1|" \
    "$root/deploy/scenarios/paper-network.yaml" > "$2"
}

source "$root/bench/timer_probe.sh"
start_probe() {  # N
  [ -n "${DDMR_BENCH_PROBE:-}" ] || return 0
  mkdir -p "$DDMR_BENCH_PROBE"
  timer_probe_start "$DDMR_BENCH_PROBE/n$1"
}
trap 'rm -rf "$tmp"; timer_probe_kill' EXIT

# The CPUs the netem processes run on ("any" when not pinned), for the report.
echo "netem cpus: ${pool_pin[1]:-any}"
echo "links: ${DDMR_BENCH_RATE:-1000} Hz, robots' phases $phases"
printf "%8s %14s %15s %10s %10s %10s\n" robots "worst p99 [us]" "median p99 [us]" "late" "received" "past gate"
best=0
previous_ok=1
# best: the largest N of an unbroken run of N within the bound from the first N on.
for n in "${counts[@]}"; do
  files=()
  for k in $(seq 1 "$n"); do
    scenario "$k" "$tmp/r$k.yaml"
    files+=("$tmp/r$k.yaml")
  done
  start_probe "$n"
  "$root/deploy/netem-pool.sh" "${pool_pin[@]}" "$processes" "${files[@]}" -- --domain "$domain" --duration "$duration" \
    "${rate_set[@]}" "${netem_args[@]}" --quiet > "$tmp/netem.log" 2>&1 &
  netem=$!
  "$build/bench/bench_netem_load" --scenario "$tmp/r1.yaml" --robots "$n" --domain "$domain" --duration "$duration" \
    "${load_pin[@]}" "${rate_set[@]}" --phases "$phases" --quiet > "$tmp/load.log" 2>&1 || {
    printf "%8d  failed: %s\n" "$n" "$(tail -n 1 "$tmp/load.log")"
    kill "$netem" 2> /dev/null
    wait "$netem" 2> /dev/null
    timer_probe_stop
    break
  }
  wait "$netem" || { printf "%8d  netem failed: %s\n" "$n" "$(tail -n 1 "$tmp/netem.log")"; timer_probe_stop; break; }
  timer_probe_stop || { printf "%8d  timer probe failed: %s\n" "$n" "$(tail -n 1 "$DDMR_BENCH_PROBE/n$n.log")"; break; }
  if [ -n "${DDMR_BENCH_KEEP:-}" ]; then
    mkdir -p "$DDMR_BENCH_KEEP/n$n"
    for k in $(seq 1 "$n"); do cp "$tmp/r$k/netem_summary.json" "$DDMR_BENCH_KEEP/n$n/r$k.json"; done
  fi
  # Every link's release-error p99 [us], late count (arrived after stamp + hold), samples
  # received, and releases past their gate that came in in time for their release (the
  # netem's own lateness; each robot's netem_summary.json).
  for k in $(seq 1 "$n"); do
    for link in uplink loopback downlink; do
      /usr/bin/python3 "$root/tests/integration/csvtools.py" json "$tmp/r$k/netem_summary.json" \
        "$link.release_error_p99_ns" "$link.late" "$link.received" "$link.released_past_gate" \
        "$link.past_gate_came_in_late"
    done
  done > "$tmp/links"
  awk '{ printf "%.1f\n", $1 / 1e3 }' "$tmp/links" | sort -g > "$tmp/p99"
  worst=$(tail -n 1 "$tmp/p99")
  median=$(awk '{ v[NR] = $1 } END { print (NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2) }' "$tmp/p99")
  late=$(awk '{ s += $2 } END { print s + 0 }' "$tmp/links")
  received=$(awk '{ s += $3 } END { print s + 0 }' "$tmp/links")
  past_gate=$(awk '{ s += $4 - $5 } END { print s + 0 }' "$tmp/links")
  printf "%8d %14s %15s %10s %10s %10s\n" "$n" "$worst" "$median" "$late" "$received" "$past_gate"
  if awk -v w="$worst" -v b="$bound" 'BEGIN { exit !(w <= b) }'; then
    [ "$previous_ok" -eq 1 ] && best=$n
  else
    previous_ok=0
  fi
done
echo "largest N (of ${counts[*]}) up to which every worst release-error p99 <= $bound us ($processes netem processes): $best"
