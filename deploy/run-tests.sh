#!/usr/bin/env bash
# Installs and builds what is missing, then runs every test in two passes:
#  1. everything but the engine test and the benchmark, in parallel (ctest -LE 'engine|bench');
#  2. the engine test (label engine: the compose demo on a Docker engine) alone: its docker
#     build takes both cores for minutes and would upset the real-time tests' timing.
# Both passes run; the status is the first failure's. The benchmark (label bench,
# bench/run.sh) is no test: run it alone, bench/run.sh or ctest -L bench.
#   deploy/run-tests.sh [extra ctest options, e.g. -L unit]   (given to both passes)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${DDMR_BUILD_DIR:-$root/build}"

"$root/deploy/build.sh"
cd "$build"
status=0
ctest --output-on-failure -j"$(nproc)" -LE 'engine|bench' "$@" || status=$?
ctest --output-on-failure --no-tests=ignore -L engine "$@" || { rc=$?; [ "$status" -ne 0 ] || status=$rc; }
exit "$status"
