#!/usr/bin/env bash
# Installs what is missing, then configures and builds ddmr-remote (Release) in
# ${DDMR_BUILD_DIR:-build}. Incremental: a second call only rebuilds what changed.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${DDMR_BUILD_DIR:-$root/build}"

"$root/deploy/install-deps.sh" "$@"   # --build: see install-deps.sh
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release
fi
cmake --build "$build" -j"$(nproc)"
