#!/usr/bin/env bash
# Installs and builds what is missing, then runs every test (ctest, in parallel).
#   deploy/run-tests.sh [extra ctest options, e.g. -L unit]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${DDMR_BUILD_DIR:-$root/build}"

"$root/deploy/build.sh"
cd "$build"
ctest --output-on-failure -j"$(nproc)" "$@"
