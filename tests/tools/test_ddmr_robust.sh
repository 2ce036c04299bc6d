#!/usr/bin/env bash
# ddmr-robust end to end: the nominal loop is the design's, a perturbed plant's root is
# confirmed by --simulate, the per-parameter table and the joint bound are consistent,
# and bad input exits 2 with one line. Prints "N passed, N failed".
#   tests/tools/test_ddmr_robust.sh path/to/ddmr-robust
set -u
robust="$1"
source "$(dirname "${BASH_SOURCE[0]}")/harness.sh"
stability="$root/deploy/scenarios/stability.yaml"

# 1. No model error: the heading channel's root is the design's p_a root.
"$robust" --scenario "$stability" --tau 0.3 --parameters chassis_inertia,back_emf_constant \
  --output "$tmp/table.csv" > "$tmp/nominal.txt" 2>&1
check "a nominal analysis runs (exit 0)" test $? -eq 0
heading=$(sed -n 's/^    equilibrium speed .*; heading channel \([-0-9.]*\)[-+].*/\1/p' "$tmp/nominal.txt")
design=$(sed -n "s/^    the design's p_a at tau (exact model): \([-0-9.]*\)[-+].*/\1/p" "$tmp/nominal.txt")
check "with no model error the heading channel's root is p_a's ($heading = $design)" test -n "$heading" -a "$heading" = "$design"
check "the table has a row per parameter" test "$(wc -l < "$tmp/table.csv")" -eq 3
emf_below=$(awk -F, '$1 == "back_emf_constant" { print $2 }' "$tmp/table.csv")
check "the back-EMF constant tolerates a few per cent less ($emf_below)" below "${emf_below:-1}" 0.05
joint=$(sed -n 's/^  all 2 at once: .* stable up to e = \([0-9.]*\) %$/\1/p' "$tmp/nominal.txt")
check "the joint bound is no larger than the tightest single one (${joint:-?} %)" \
  awk -v j="${joint:-100}" -v s="${emf_below:-0}" 'BEGIN { exit !(j / 100 <= s + 1e-4) }'

# 2. A plant that grows: predicted unstable, and the simulation's fitted rate within 5 %.
"$robust" --scenario "$stability" --tau 0.3 --set plant_error.chassis_inertia=-0.8 --simulate \
  --parameters chassis_mass --no-uniform > "$tmp/grow.txt" 2>&1
check "chassis_inertia -80 % is predicted unstable" grep -q ': UNSTABLE$' "$tmp/grow.txt"
apart=$(sed -n 's/^    simulated: .* \([0-9.]*\) % apart$/\1/p' "$tmp/grow.txt")
check "the fitted rate is within 5 % of the predicted root (${apart:-?} %)" below "${apart:-100}" 5

# 3. Bad input: exit 2 and one line.
expect_config_error "an unknown parameter is named" "--parameters: no robot parameter 'mass'" \
  "$robust" --scenario "$stability" --parameters mass
expect_config_error "a parameter named twice is refused" "named twice" \
  "$robust" --scenario "$stability" --parameters chassis_mass,chassis_mass
expect_config_error "a cap of 0 is refused" "--cap: must lie in (0, 10]" "$robust" --scenario "$stability" --cap 0
expect_config_error "a delay below tau_down is refused" "--tau" "$robust" --scenario "$stability" --tau -1
expect_config_error "a bad override is named" "plant_error.chassis_mass" \
  "$robust" --scenario "$stability" --set plant_error.chassis_mass=-2

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
