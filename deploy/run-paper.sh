#!/usr/bin/env bash
# The main job: the paper scenario through the three processes (robot, netem, operator)
# over Fast DDS in real time, its figures and summary. Installs and builds what is
# missing first.
#   deploy/run-paper.sh [extra launch options, e.g. --set links.uplink.loss=0.05 or --clock lockstep]
# Results: out/paper-network/{run.csv, robot.csv, operator.csv, netem_*.csv, events.csv,
#          summary.json, scenario.yaml, logs/, *.png}
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

deploy/build.sh
out=out/paper-network
deploy/launch.sh --scenario deploy/scenarios/paper-network.yaml --output "$out" --domain "${DDMR_DOMAIN_ID:-7}" \
  --record-all "$@"
/usr/bin/python3 tools/plot_run.py "$out"
/usr/bin/python3 tools/plot_delays.py "$out"
