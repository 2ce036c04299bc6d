#!/usr/bin/env bash
# Serves many robots with K netem processes that share them, started by one command:
# robot scenario i (counting from 0) goes to process i mod K, as its --scenario (the
# first of its share) or a --serve. One netem is single-threaded on its release path; K
# of them use K cores, and each robot's links, statistics and files stay its own (every
# robot has its own DDS partition, so the processes never see each other's samples).
#
#   deploy/netem-pool.sh [--cpus LIST] K SCENARIO [SCENARIO ...] [-- NETEM_OPTIONS ...]
#     e.g. deploy/netem-pool.sh --cpus 1 2 r1.yaml r2.yaml r3.yaml r4.yaml -- --domain 70 --quiet
#
# --cpus LIST (comma-separated CPU numbers): process p runs on CPU LIST[p mod length]
# (the netem's --cpu), e.g. away from the robots' and operators' processes: a netem that
# shares its core with them waits for them (docs/realtime.md).
#
# NETEM_OPTIONS go to every process (--domain, --duration, --clock, --set, --quiet, ...;
# not --output: each robot's scenario names its own). Logs: each process's output goes
# to stdout/stderr prefixed with "[netem k] ". SIGINT/SIGTERM stop all K cleanly.
# Exit status: 0 when all K exit 0; otherwise the first non-zero status.
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${DDMR_BUILD_DIR:-$root/build}"

usage() { sed -n '2,18p' "$0"; }
[ "${1:-}" = -h ] || [ "${1:-}" = --help ] && { usage; exit 0; }
cpus=()
if [ "${1:-}" = --cpus ]; then
  [[ "${2:-}" =~ ^[0-9]+(,[0-9]+)*$ ]] || { echo "netem-pool.sh: --cpus takes CPU numbers separated by commas, got '${2:-}'" >&2; exit 2; }
  IFS=, read -r -a cpus <<< "$2"
  shift 2
fi
k="${1:-}"
[[ "$k" =~ ^[1-9][0-9]*$ ]] || { echo "netem-pool.sh: K (the number of netem processes) must be a positive integer, got '${k}'" >&2; exit 2; }
shift
scenarios=() options=()
while [ $# -gt 0 ]; do
  if [ "$1" = -- ]; then shift; options=("$@"); break; fi
  scenarios+=("$1")
  shift
done
[ ${#scenarios[@]} -gt 0 ] || { echo "netem-pool.sh: give at least one robot scenario file" >&2; exit 2; }
for s in "${scenarios[@]}"; do
  [ -f "$s" ] || { echo "netem-pool.sh: no scenario file '$s'" >&2; exit 2; }
done
for o in "${options[@]}"; do
  [ "$o" != --output ] || { echo "netem-pool.sh: --output is per robot: set it in each scenario file" >&2; exit 2; }
done
[ "$k" -le ${#scenarios[@]} ] || k=${#scenarios[@]}  # no process without a robot
netem="$build/netem/ddmr-netem"
[ -x "$netem" ] || { echo "netem-pool.sh: no $netem (build first)" >&2; exit 2; }

pids=()
stop_all() { for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; done; }
trap 'stop_all' INT TERM
for ((p = 0; p < k; p++)); do
  args=()
  for ((i = p; i < ${#scenarios[@]}; i += k)); do
    if [ ${#args[@]} -eq 0 ]; then args+=(--scenario "${scenarios[$i]}"); else args+=(--serve "${scenarios[$i]}"); fi
  done
  [ ${#cpus[@]} -eq 0 ] || args+=(--cpu "${cpus[$((p % ${#cpus[@]}))]}")
  "$netem" "${args[@]}" "${options[@]}" > >(sed -u "s/^/[netem $p] /") 2> >(sed -u "s/^/[netem $p] /" >&2) &
  pids+=($!)
done
status=0
for pid in "${pids[@]}"; do
  wait "$pid"
  rc=$?
  [ "$status" -ne 0 ] || status=$rc
done
exit "$status"
