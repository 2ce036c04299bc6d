#!/usr/bin/env bash
# Benchmark: the paper scenario through the three processes in lockstep, N times; prints
# each run's ratio to real time (the operator's, excluding discovery) and the median.
# Target: >= 10x. Needs a quiet machine: the three processes share its cores.
# DDMR_BENCH_OUTPUT=DIR keeps each run's files in DIR/run<i> (bench/run.sh reads them).
#   bench/lockstep_speed.sh [runs] [duration_s]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
runs="${1:-5}"
duration="${2:-12}"
if [ -n "${DDMR_BENCH_OUTPUT:-}" ]; then
  tmp="$DDMR_BENCH_OUTPUT"
  mkdir -p "$tmp"
else
  tmp="$(mktemp -d)"
  trap 'rm -rf "$tmp"' EXIT
fi
ratios=()
for i in $(seq "$runs"); do
  line=$("$root/deploy/launch.sh" --scenario "$root/deploy/scenarios/paper.yaml" --clock lockstep \
    --domain "${DDMR_BENCH_DOMAIN:-120}" --output "$tmp/run$i" --set "duration=$duration" | grep 'real time)')
  ratio=$(echo "$line" | sed -n 's/.*(\([0-9.]*\)x real time).*/\1/p')
  echo "run $i: $line"
  ratios+=("$ratio")
done
printf '%s\n' "${ratios[@]}" | sort -n | awk '{a[NR]=$1} END {printf "median: %.1fx real time (target >= 10x)\n", a[int((NR+1)/2)]}'
