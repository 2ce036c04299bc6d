#!/usr/bin/env bash
# The container's entry point: `robot|netem|operator|sim ARGS...` runs that executable of
# the build with ARGS, as the tests and deploy/launch.sh do. exec: the process gets the
# container's SIGTERM itself (docker compose down), and stops cleanly.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${DDMR_BUILD_DIR:-$root/build}"
case "${1:-}" in
  robot | netem | operator) node="$1"; shift; exec "$build/$node/ddmr-$node" "$@" ;;
  sim) shift; exec "$build/tools/sim/ddmr-sim" "$@" ;;
  *)
    echo "usage: container-entry.sh robot|netem|operator|sim [ARGS...] (got '${1:-}')" >&2
    exit 2
    ;;
esac
