#!/usr/bin/env bash
# Exact matching against the network rate: max |y2 - y_m| of the paper scenario in
# process (ddmr-sim) with heading samples and commands at 50 ... 1000 Hz, for each hold
# scheme (the polynomial holds of second and fourth order, and the model-based holds on
# all three links), without loss and with Bernoulli loss on each of the three links.
# Prints a Markdown table (docs/holds.md shows one).
#   bench/accuracy_vs_rate.sh [LOSS ...]      (default: 0 0.1)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
sim="${DDMR_BUILD_DIR:-$root/build}/tools/sim/ddmr-sim"
[ -x "$sim" ] || { echo "accuracy_vs_rate.sh: no $sim (build first)" >&2; exit 2; }
losses=("$@")
[ ${#losses[@]} -gt 0 ] || losses=(0 0.1)
rates=(50 100 250 500 1000)
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

error_at() {  # RATE SCHEME LOSS -> max |y2 - y_m| [rad]; SCHEME: a polynomial order, or model
  local args=(--set "rates.sensor=$1" --set "rates.operator=$1" --set "rates.record=$1")
  if [ "$2" = model ]; then
    args+=(--set schemes.loopback_hold=model --set schemes.downlink_hold=model --set schemes.uplink_hold=model)
  else
    args+=(--set "schemes.heading_hold=$2" --set "schemes.command_hold=$2")
  fi
  if [ "$3" != 0 ]; then
    for link in uplink loopback downlink; do
      args+=(--set "links.$link.loss_model=bernoulli" --set "links.$link.loss=$3")
    done
  fi
  "$sim" --scenario "$root/deploy/scenarios/paper.yaml" --output "$tmp/run" --quiet "${args[@]}" > /dev/null
  /usr/bin/python3 -c 'import json, sys; print("%.2g" % json.load(open(sys.argv[1]))["max_abs_err_y2"])' \
    "$tmp/run/summary.json"
}

printf '| holds | loss per link |'
for r in "${rates[@]}"; do printf ' %s Hz |' "$r"; done
printf '\n|---|---|'
for r in "${rates[@]}"; do printf -- '---|'; done
printf '\n'
for loss in "${losses[@]}"; do
  for scheme in second_order fourth_order model; do
    printf '| %s | %s %% |' "$scheme" "$(/usr/bin/python3 -c "print('%g' % (100 * $loss))")"
    for r in "${rates[@]}"; do printf ' %s |' "$(error_at "$r" "$scheme" "$loss")"; done
    printf '\n'
  done
done
