#!/usr/bin/env bash
# The main job: the paper scenario (control-spec §8) through the closed loop, its figures
# and summary. Installs and builds what is missing first.
#   deploy/run-paper.sh [extra ddmr-sim options, e.g. --set links.tau_up=0.45]
# Results: out/paper/{run.csv, summary.json, scenario.yaml, *.png}
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${DDMR_BUILD_DIR:-$root/build}"
cd "$root"

deploy/build.sh
"$build/tools/sim/ddmr-sim" --scenario deploy/scenarios/paper.yaml --output out/paper "$@"
/usr/bin/python3 tools/plot_run.py out/paper
