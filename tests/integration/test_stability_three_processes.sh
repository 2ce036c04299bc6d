#!/usr/bin/env bash
# Delay-dependent stability through the three processes (lockstep): the paper's
# tracking bounds for tau below tau_max, and, with the heading history perturbed,
# err_y2 decaying (tau 0.45) or growing (tau 0.55, --force) at the rate of the rightmost
# root of p_a (the root from ddmr-sim's own report).
#   tests/integration/test_stability_three_processes.sh BUILD_DIR DOMAIN_ID
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

# 1. The paper's bounds at three delays below tau_max = 0.5 s.
for tau in 0.1 0.3 0.45; do
  launch "$tmp/paper_$tau" "$paper" lockstep --set links.tau_up=$tau
  check "paper, tau_up $tau: exit 0 (${launch_wall} s)" test "$launch_rc" -eq 0
  e2=$("$py" "$tools" json "$tmp/paper_$tau/summary.json" max_abs_err_y2)
  e1=$("$py" "$tools" json "$tmp/paper_$tau/summary.json" max_abs_err_y1)
  check "paper, tau_up $tau: max |err_y2| = $e2 rad <= 1e-4" le "$e2" 1e-4
  check "paper, tau_up $tau: max |err_y1| = $e1 m/s <= 1e-4" le "$e1" 1e-4
done

# 2. The perturbed loop at rest, 30 s: fitted rate vs the rightmost root, within 10 %.
for case in 0.45:-0.1630 0.55:0.1215; do  # tau_up : the rightmost root (docs/performance.md, "The τ sweep")
  tau=${case%%:*} spec_root=${case#*:}
  force=()
  [ "$tau" = 0.55 ] && force=(--force)  # beyond tau_max ddmr-sim runs and the operator engages only when forced
  "$sim" --scenario "$stability" --set links.tau_up=$tau --set duration=0.01 --output "$tmp/root_$tau" --quiet \
    "${force[@]}" > /dev/null
  root=$("$py" "$tools" json "$tmp/root_$tau/summary.json" rightmost_root_real)
  echo "  tau $tau: rightmost root of p_a (ddmr-sim): ${root:-?} 1/s"
  check "stability, tau_up $tau: ddmr-sim's rightmost root ${root:-?} is the spec's $spec_root (within 1e-3)" \
    awk -v a="$root" -v b="$spec_root" 'BEGIN { d = a - b; exit !(a != "" && d < 1e-3 && d > -1e-3) }'
  launch "$tmp/stab_$tau" "$stability" lockstep --set links.tau_up=$tau "${force[@]}"
  check "stability, tau_up $tau: exit 0 (${launch_wall} s)" test "$launch_rc" -eq 0
  check "stability, tau_up $tau: fitted rate of err_y2 within 10 % of the root" \
    tool growth "$tmp/stab_$tau/run.csv" "${root:-nan}" 0.10
done

finish
