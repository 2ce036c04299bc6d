#!/usr/bin/env bash
# ddmr-design end to end: a design that meets its constraints, the snippet through the
# scenario loader and ddmr-sim, exit 3 for an impossible requirement and exit 2 with one
# line for bad input. Prints "N passed, N failed".
#   tests/tools/test_ddmr_design.sh path/to/ddmr-design path/to/ddmr-sim
set -u
design="$1"
sim="$2"
source "$(dirname "${BASH_SOURCE[0]}")/harness.sh"
paper="$root/deploy/scenarios/paper.yaml"
small=(--chi1 0.5:20:7 --chi2 50:217.2061:6 --chi3 50:2000:7 --k2 0:0.3:4)

# 1. A design at tau 0.3 s: tau_max (closed form) equals the exact delay margin, both >= 0.33 s.
"$design" --scenario "$paper" --tau 0.3 "${small[@]}" --output "$tmp/design.yaml" > "$tmp/out.txt" 2>&1
check "a design is found (exit 0)" test $? -eq 0
read -r tmax margin <<< "$(sed -n 's/^  tau_max = \([0-9.]*\) s (closed form)   exact delay margin \([0-9.]*\) s.*/\1 \2/p' "$tmp/out.txt" | head -n 1)"
check "tau_max equals the exact delay margin and is >= 0.33 s" \
  awk -v a="${tmax:-0}" -v b="${margin:-1}" 'BEGIN { exit !(a == b && a >= 0.33) }'
check "the design section is written" grep -q '^design:' "$tmp/design.yaml"

# 2. The snippet in place of the paper's design section: loads, and ddmr-sim runs it.
awk 'BEGIN { skip = 0 } /^design:/ { skip = 1; next } skip && /^$/ { skip = 0 } !skip' "$paper" > "$tmp/spliced.yaml"
cat "$tmp/design.yaml" >> "$tmp/spliced.yaml"
chi3=$(awk '/^  chi3:/ { print $2 }' "$tmp/design.yaml")
"$sim" --scenario "$tmp/spliced.yaml" --print-scenario > "$tmp/resolved.yaml" 2>&1
check "the scenario loader reads the design back" grep -q "chi3: $chi3" "$tmp/resolved.yaml"
"$sim" --scenario "$tmp/spliced.yaml" --output "$tmp/run" --quiet > "$tmp/sim.txt" 2>&1
check "ddmr-sim runs the synthesised design (exit 0)" test $? -eq 0

# 3. An impossible requirement: exit 3, one line naming the delay margin.
"$design" --scenario "$paper" --tau 500 > /dev/null 2> "$tmp/none.err"
rc=$?
check "tau 500 s in the default region exits 3" test $rc -eq 3
check "... with one line naming tau_max >= tau_req (1 + margin)" \
  test "$(wc -l < "$tmp/none.err")" -eq 1 -a -n "$(grep 'no design in the searched region: tau_max >= tau_req (1 + margin)' "$tmp/none.err")"

# 4. Bad input: exit 2 and one line naming the problem.
printf 'time,link,fate,network_delay\n0.001,0,0,abc\n' > "$tmp/garbage.csv"
printf 'time,link,fate,network_delay\n0.001,0,0,0.1\n0.002,0,0,0.2\n0.001,2,0,0.05\n0.001,2,1,0\n' > "$tmp/good.csv"
expect_config_error "an unknown option" "--frobnicate" "$design" --scenario "$paper" --tau 0.3 --frobnicate
expect_config_error "tau 0 is refused" "--tau" "$design" --scenario "$paper" --tau 0
expect_config_error "a negative tau is refused" "--tau" "$design" --scenario "$paper" --tau -0.1
expect_config_error "a quantile of 1 is refused" "--tau-quantile: must lie in (0, 1)" "$design" --scenario "$paper" --tau-quantile 1 --netem-samples "$tmp/good.csv"
expect_config_error "a quantile of 0 is refused" "--tau-quantile: must lie in (0, 1)" "$design" --scenario "$paper" --tau-quantile 0 --netem-samples "$tmp/good.csv"
expect_config_error "a missing samples file is named" "missing.csv" "$design" --scenario "$paper" --tau-quantile 0.99 --netem-samples "$tmp/missing.csv"
expect_config_error "a garbage samples row is named by its line" "garbage.csv line 2" "$design" --scenario "$paper" --tau-quantile 0.99 --netem-samples "$tmp/garbage.csv"
expect_config_error "an unknown gain is named" "unknown gain 'lambda99'" "$design" --scenario "$paper" --tau 0.3 --max-gain lambda99=3
expect_config_error "a bad range is explained" "--chi2: expected LO:HI" "$design" --scenario "$paper" --tau 0.3 --chi2 10-20

# 5. The quantile route: 0.99 quantiles 0.2 s (uplink) + 0.05 s (downlink) = 0.25 s.
"$design" --scenario "$paper" --tau-quantile 0.99 --netem-samples "$tmp/good.csv" "${small[@]}" > "$tmp/q.txt" 2>&1
check "tau_req from netem samples is uplink + downlink quantiles (0.25 s)" grep -q '^ddmr-design: tau_req = 0.25 s (uplink + downlink' "$tmp/q.txt"

# 6. --simulate runs the design and reports the fitted decay next to the root (their
#    agreement is checked in Robustness.the_synthesised_design_decays_at_its_predicted_rate).
"$design" --scenario "$root/deploy/scenarios/stability.yaml" --tau 0.3 "${small[@]}" --simulate > "$tmp/simulate.txt" 2>&1
check "--simulate reports the fitted decay next to the predicted root" \
  grep -q '^  simulated: fitted decay of y2 - y_m -[0-9.]* 1/s over .* predicted (rightmost root) -[0-9.]* 1/s$' "$tmp/simulate.txt"

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
