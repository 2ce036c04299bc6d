#!/usr/bin/env bash
# The benchmark, side by side on this host in one run (issue: "real-time quality against
# the host's own floor"). Measures, in this order:
#   1. the floors: cyclictest at 1 kHz (SCHED_OTHER, and SCHED_FIFO 80 where permitted),
#      and one raw Fast DDS hop between two processes for our sample types
#      (bench_dds_probe --layer raw);
#   2. one hop through our DDS layer (bench_dds_probe --layer ddmr);
#   3. the netem's release error per link for 1, 4 and 16 robots, with one netem and with
#      a pool of netem processes sharing the robots (bench/netem_robots.sh); for 1, 4, 16
#      robots on 100 Hz links too, their phases aligned and spread; and the
#      fraction of samples late at the default release lead, with the timer probe
#      (bench_timer_floor) beside each N of the 1 kHz runs: the host's timer meanwhile;
#   4. the main job in real time (paper-network): the robot's and operator's loop timing,
#      the netem's release error, late commands, accuracy; the timer probe beside it too,
#      against which each release past its gate is judged (in 3 and 4);
#   5. lockstep speed (bench/lockstep_speed.sh) and in-process speed (bench_sim_speed);
#   6. peak RSS per process (every process runs under /usr/bin/time);
#   7. accuracy against the network rate (bench/accuracy_vs_rate.sh) and against tau.
# Then writes OUT/results.json, the plots (OUT/*.png, copied to docs/img/bench_*.png) and
# the generated block of docs/performance.md (between <!-- bench:begin --> and
# <!-- bench:end -->; the rest of the file is left as it is). Every figure is also given
# as a ratio to its floor, and every target is checked in the same run.
#   bench/run.sh [--quick] [--out DIR] [--no-docs] [--netem-processes K]
#     --quick: about 2 minutes instead of about 4 (shorter runs, fewer repetitions)
#     --no-docs: leave docs/ alone (results and plots in OUT only)
# Exit status: 0 when every measurement ran (missed targets are reported, not failed);
# 1 when one could not run; 2 on a bad option.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${DDMR_BUILD_DIR:-$root/build}"
out="$root/out/bench" quick=0 docs=1 pool=2
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) quick=1; shift ;;
    --out) out="$2"; shift 2 ;;
    --no-docs) docs=0; shift ;;
    --netem-processes) pool="$2"; shift 2 ;;
    -h|--help) sed -n '2,27p' "$0"; exit 0 ;;
    *) echo "run.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[[ "$pool" =~ ^[1-9][0-9]*$ ]] || { echo "run.sh: --netem-processes must be a positive integer" >&2; exit 2; }
for exe in bench/bench_dds_probe bench/bench_sim_speed bench/bench_netem_load bench/bench_timer_floor \
  netem/ddmr-netem robot/ddmr-robot operator/ddmr-operator tools/sim/ddmr-sim; do
  [ -x "$build/$exe" ] || { echo "run.sh: no $build/$exe (build first: deploy/build.sh)" >&2; exit 1; }
done
command -v cyclictest > /dev/null || { echo "run.sh: cyclictest is missing (deploy/install-deps.sh installs rt-tests)" >&2; exit 1; }
[ -x /usr/bin/time ] || { echo "run.sh: /usr/bin/time is missing (apt-get install time)" >&2; exit 1; }

if [ "$quick" -eq 1 ]; then
  cyclic_s=5 probe_n=1500 netem_s=3 low_rate_s=5 rt_s=4 lock_runs=1 lock_s=4 sim_reps=3 losses=(0)
else
  cyclic_s=15 probe_n=5000 netem_s=5 low_rate_s=15 rt_s=4 lock_runs=3 lock_s=12 sim_reps=5 losses=(0 0.1)
fi
domain="${DDMR_BENCH_DOMAIN:-121}"
rm -rf "$out"
mkdir -p "$out/rss"
log() { printf '[bench %s] %s (load %s)\n' "$(date +%H:%M:%S)" "$1" "$(cut -d' ' -f1-3 /proc/loadavg)"; }

# A build folder whose processes run under /usr/bin/time: user and system CPU [s] and peak
# RSS [kB] of each process, one file per process in $DDMR_BENCH_RSS (robot.<pid>, ...).
fake="$out/build"
mkdir -p "$fake"
for entry in "$build"/*; do
  case "$(basename "$entry")" in
    robot|netem|operator|tools) ;;
    *) ln -s "$entry" "$fake/$(basename "$entry")" ;;
  esac
done
mkdir -p "$fake/tools"
for entry in "$build"/tools/*; do [ "$(basename "$entry")" = sim ] || ln -s "$entry" "$fake/tools/"; done
for exe in robot/ddmr-robot netem/ddmr-netem operator/ddmr-operator tools/sim/ddmr-sim; do
  mkdir -p "$fake/$(dirname "$exe")"
  printf '#!/bin/sh\n[ -n "${DDMR_BENCH_RSS:-}" ] || exec %s "$@"\nexec /usr/bin/time -f "%%U %%S %%M" -o "$DDMR_BENCH_RSS/%s.$$" %s "$@"\n' \
    "$build/$exe" "$(basename "$exe" | sed 's/^ddmr-//')" "$build/$exe" > "$fake/$exe"
  chmod +x "$fake/$exe"
done
export DDMR_BUILD_DIR="$fake"

{
  echo "date: $(date -u '+%Y-%m-%d %H:%M UTC')"
  echo "commit: $(git -C "$root" rev-parse --short HEAD 2> /dev/null || echo unknown)$(git -C "$root" diff --quiet HEAD 2> /dev/null || echo ' (with local changes)')"
  echo "cpus: $(nproc)"
  echo "cpu: $(sed -n 's/^model name\s*: //p' /proc/cpuinfo | head -n 1)"
  echo "kernel: $(uname -r)"
  echo "fastdds: $(dpkg-query -W -f='${Version}' libfastrtps2.9 2> /dev/null || echo unknown)"
  echo "mode: $([ "$quick" -eq 1 ] && echo quick || echo full)"
  echo "uptime_start: $(uptime)"
} > "$out/host.txt"
start=$(date +%s)

# 1. cyclictest: -m locks memory; -h gives the histogram (1 us bins) for the p99.
log "cyclictest ${cyclic_s} s at 1 kHz"
cyclictest -D "$cyclic_s" -i 1000 -t 1 -m -q -h 20000 > "$out/cyclictest_other.txt" 2>&1 ||
  { echo "run.sh: cyclictest failed: $(tail -n 1 "$out/cyclictest_other.txt")" >&2; exit 1; }
if cyclictest -D "$cyclic_s" -i 1000 -t 1 -m -q -p 80 -h 20000 > "$out/cyclictest_fifo.txt" 2>&1; then
  :
else
  echo "run.sh: SCHED_FIFO not permitted here: only the SCHED_OTHER floor" >&2
  rm -f "$out/cyclictest_fifo.txt"
fi

# The timer probe (bench/timer_probe.sh) beside the main job; bench/netem_robots.sh
# starts it beside each netem run.
source "$root/bench/timer_probe.sh"

# 2. One DDS hop, raw and through common/dds, for both sample types; the lockstep
# transport (shared memory) for the heading. Each prints its CPU over the
# samples (writer: the writing; reader: first sample to last).
probe() {  # LAYER TYPE TRANSPORT
  local name="probe_$1_$2_$3"
  /usr/bin/time -f "%U %S %M" -o "$out/rss/probe_reader.$1.$2.$3" "$build/bench/bench_dds_probe" --layer "$1" \
    --role reader --type "$2" --transport "$3" --domain "$domain" --samples "$probe_n" > "$out/$name.json" \
    2> "$out/$name.log" &
  local reader=$!
  /usr/bin/time -f "%U %S %M" -o "$out/rss/probe_writer.$1.$2.$3" "$build/bench/bench_dds_probe" --layer "$1" \
    --role writer --type "$2" --transport "$3" --domain "$domain" --samples "$probe_n" > "$out/$name.writer.json" \
    2>> "$out/$name.log" ||
    { echo "run.sh: probe writer $1 $2 $3 failed: $(tail -n 1 "$out/$name.log")" >&2; exit 1; }
  wait "$reader" || { echo "run.sh: probe reader $1 $2 $3 failed: $(tail -n 1 "$out/$name.log")" >&2; exit 1; }
}
log "DDS hop: raw Fast DDS and common/dds, $probe_n samples at 1 kHz each"
for transport in udp shm; do
  for type in heading command; do
    [ "$transport" = shm ] && [ "$type" = command ] && continue
    probe raw "$type" "$transport"
    probe ddmr "$type" "$transport"
  done
done

# 3. The netem alone: 1, 4 and 16 robots, one netem, then a pool sharing them, with the
# timer probe beside each N (OUT/timer_floor_netem_k<K>/n<N>.json). The bound: 1.2x the
# host's cyclictest p99 (the target), in us.
cyclic_p99=$(/usr/bin/python3 "$root/bench/report.py" cyclictest-p99 "$out/cyclictest_other.txt")
bound=$(awk -v p="$cyclic_p99" 'BEGIN { printf "%d", 1.2 * p }')
for k in 1 "$pool"; do
  log "netem release error, 1, 4, 16 robots, $k netem process(es), ${netem_s} s each, bound $bound us"
  DDMR_BENCH_RSS="$out/rss" DDMR_BENCH_KEEP="$out/netem_k$k" DDMR_BENCH_PROBE="$out/timer_floor_netem_k$k" \
    bash "$root/bench/netem_robots.sh" 1,4,16 "$netem_s" "$bound" "$k" > "$out/netem_robots_k$k.txt" 2>&1 ||
    { echo "run.sh: netem_robots.sh failed: $(tail -n 1 "$out/netem_robots_k$k.txt")" >&2; exit 1; }
  mkdir -p "$out/rss/netem_k$k"
  mv "$out"/rss/netem.* "$out/rss/netem_k$k/" 2> /dev/null || true
done
# 1, 4 and 16 robots with 100 Hz links (as exact as 1 kHz with the model-based holds), one netem:
# all robots sampling at one instant, and their phases spread as independent robots' are.
# As long as cyclictest runs (low_rate_s), so that each link's p99 is over 1500 samples rather
# than 500 (the 5th-worst sample), and the runs see the host for as long as the floor did.
# No timer probe beside them: at 16 robots its wake-ups on the netem's CPU raised the worst
# p99 from 117-139 us to 479-893 us (three alternated pairs), far more than at 1 kHz.
for phases in aligned spread; do
  log "netem release error, 1, 4, 16 robots at 100 Hz, phases $phases, one netem, ${low_rate_s} s, bound $bound us"
  DDMR_BENCH_RATE=100 DDMR_BENCH_PHASES="$phases" DDMR_BENCH_KEEP="$out/netem_100hz_$phases" \
    bash "$root/bench/netem_robots.sh" 1,4,16 "$low_rate_s" "$bound" 1 \
    > "$out/netem_robots_100hz_$phases.txt" 2>&1 ||
    { echo "run.sh: netem_robots.sh (100 Hz, $phases) failed: $(tail -n 1 "$out/netem_robots_100hz_$phases.txt")" >&2; exit 1; }
done

# 4. The main job in real time, with the timer probe beside it.
log "main job (paper-network), real time, ${rt_s} s, timer probe beside it"
timer_probe_start "$out/timer_floor"
DDMR_BENCH_RSS="$out/rss" "$root/deploy/launch.sh" --scenario "$root/deploy/scenarios/paper-network.yaml" \
  --domain "$domain" --duration "$rt_s" --output "$out/realtime" --timeout 120 > "$out/realtime.log" 2>&1 ||
  { timer_probe_kill; echo "run.sh: the main job failed: $(tail -n 3 "$out/realtime.log")" >&2; exit 1; }
timer_probe_stop || { echo "run.sh: bench_timer_floor failed: $(tail -n 1 "$out/timer_floor.log")" >&2; exit 1; }
mkdir -p "$out/rss/realtime"
mv "$out"/rss/{robot,netem,operator,sim}.* "$out/rss/realtime/" 2> /dev/null || true

# 5. Lockstep and in-process speed.
log "lockstep speed, $lock_runs run(s) of $lock_s s"
DDMR_BENCH_RSS="$out/rss" DDMR_BENCH_OUTPUT="$out/lockstep" DDMR_BENCH_DOMAIN="$domain" \
  bash "$root/bench/lockstep_speed.sh" "$lock_runs" "$lock_s" > "$out/lockstep_speed.txt" 2>&1 ||
  { echo "run.sh: lockstep_speed.sh failed: $(tail -n 2 "$out/lockstep_speed.txt")" >&2; exit 1; }
mkdir -p "$out/rss/lockstep"
mv "$out"/rss/{robot,netem,operator,sim}.* "$out/rss/lockstep/" 2> /dev/null || true
log "in-process speed, $sim_reps repetitions"
/usr/bin/time -f "%U %S %M" -o "$out/rss/bench_sim_speed" "$build/bench/bench_sim_speed" \
  "$root/deploy/scenarios/paper.yaml" "$sim_reps" > "$out/sim_speed.txt" 2>&1 ||
  { echo "run.sh: bench_sim_speed failed: $(tail -n 1 "$out/sim_speed.txt")" >&2; exit 1; }

# 7. Accuracy: against the network rate, and against tau (in process, 1 kHz).
log "accuracy against the network rate and tau"
bash "$root/bench/accuracy_vs_rate.sh" "${losses[@]}" > "$out/accuracy_vs_rate.md" 2>&1 ||
  { echo "run.sh: accuracy_vs_rate.sh failed: $(tail -n 1 "$out/accuracy_vs_rate.md")" >&2; exit 1; }
for tau in 0.05 0.1 0.2 0.3 0.4 0.45; do
  "$build/tools/sim/ddmr-sim" --scenario "$root/deploy/scenarios/paper.yaml" --output "$out/tau/$tau" --quiet \
    --set "links.tau_up=$tau" > "$out/tau_$tau.log" 2>&1 ||
    { echo "run.sh: ddmr-sim at tau_up = $tau failed: $(tail -n 1 "$out/tau_$tau.log")" >&2; exit 1; }
done
# The main job's scenario in process: what real time adds to the error.
"$build/tools/sim/ddmr-sim" --scenario "$root/deploy/scenarios/paper-network.yaml" --output "$out/tau/paper-inprocess" \
  --quiet --duration "$rt_s" > "$out/tau_split.log" 2>&1 ||
  { echo "run.sh: ddmr-sim on the main job's scenario failed: $(tail -n 1 "$out/tau_split.log")" >&2; exit 1; }

echo "uptime_end: $(uptime)" >> "$out/host.txt"
echo "wall_s: $(($(date +%s) - start))" >> "$out/host.txt"
log "report"
args=("$out")
[ "$docs" -eq 1 ] && args+=(--docs "$root/docs")
/usr/bin/python3 "$root/bench/report.py" report "${args[@]}"
