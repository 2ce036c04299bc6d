#!/usr/bin/env bash
# The sampled-data schemes compared on the paper scenario (issue: "make the hold and the
# inner-loop scheme selectable so the naive variant can be compared"). Prints a table of
# max |y2 - y_m| and max |y1 - y1_model|.
#   bench/schemes.sh [path/to/ddmr-sim]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
sim="${1:-$root/build/tools/sim/ddmr-sim}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

row() {  # row LABEL OVERRIDES...
  local label="$1"
  shift
  local args=()
  for kv in "$@"; do args+=(--set "$kv"); done
  "$sim" --scenario "$root/deploy/scenarios/paper.yaml" --output "$tmp/run" --quiet "${args[@]}" > /dev/null
  local e2 e1
  e2=$(sed -n 's/^ *"max_abs_err_y2": \(.*\),$/\1/p' "$tmp/run/summary.json")
  e1=$(sed -n 's/^ *"max_abs_err_y1": \(.*\),$/\1/p' "$tmp/run/summary.json")
  printf '| %-62s | %9.2e | %9.2e |\n' "$label" "$e2" "$e1"
}

printf '| %-62s | %-9s | %-9s |\n' "variant (paper scenario, tau = 0.3 s)" "y2 [rad]" "y1 [m/s]"
printf '|%s|%s|%s|\n' "$(printf -- '-%.0s' {1..64})" "-----------" "-----------"
row "default: midpoint inner, 2nd-order command and heading holds"
row "inner loop evaluated at the sample instant" schemes.inner_loop=sample_instant
row "inner loop at the sample instant, 1 kHz inner rate" schemes.inner_loop=sample_instant rates.inner=1000
row "command w~2 held constant (zero order)" schemes.command_hold=zero_order
row "command w~2 first-order hold" schemes.command_hold=first_order
row "delayed heading held constant (zero order)" schemes.heading_hold=zero_order
row "delayed heading first order (value + rate age)" schemes.heading_hold=first_order
row "default schemes, network rates 500 Hz" rates.sensor=500 rates.operator=500 rates.record=500
row "default schemes, tau = 0.1 s" links.tau_up=0.1
row "default schemes, tau = 0.45 s" links.tau_up=0.45
row "default schemes, 16 plant substeps" rates.plant_substeps=16
