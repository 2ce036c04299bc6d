#!/usr/bin/env bash
# ddmr-sim end to end: the paper run and its outputs, the sweep, and clear errors
# (exit 2, one line naming the problem) for bad input. Prints "N passed, N failed".
#   tests/tools/test_ddmr_sim.sh path/to/ddmr-sim
set -u
sim="$1"
source "$(dirname "${BASH_SOURCE[0]}")/harness.sh"

# 1. The paper scenario: exit 0, the CSV header, and tracking within the issue's bound.
"$sim" --scenario "$root/deploy/scenarios/paper.yaml" --output "$tmp/paper" --quiet > "$tmp/paper.out" 2>&1
check "paper run exits 0" test $? -eq 0
check "run.csv starts with the time column" grep -q '^time,w1,r,y1,y1_model,y2,y_m,err_y1,err_y2' "$tmp/paper/run.csv"
check "run.csv has one row per ms (4001 lines)" test "$(wc -l < "$tmp/paper/run.csv")" -eq 4001
check "max |y2 - y_m| <= 1e-4 rad" below "$(json_value "$tmp/paper/summary.json" max_abs_err_y2)" 1e-4
check "max |y1 - y1_model| <= 1e-4 m/s" below "$(json_value "$tmp/paper/summary.json" max_abs_err_y1)" 1e-4
check "summary reports tau_max = 0.5 s" awk -v t="$(json_value "$tmp/paper/summary.json" tau_max)" \
  'BEGIN { exit !(t > 0.499999 && t < 0.500001) }'
check "the summary is printed" grep -q 'max |y2 - y_m|' "$tmp/paper.out"
check "the resolved scenario is saved" grep -q 'tau_up: 0.3' "$tmp/paper/scenario.yaml"
check "summary.json reports the robot's command screen (4000 accepted, 0 rejected)" \
  test "$(json_value "$tmp/paper/summary.json" downlink_screen.accepted) $(json_value "$tmp/paper/summary.json" downlink_screen.rejected)" = "4000 0"
check "summary.json reports the three links (4000 headings received on the uplink)" \
  test "$(json_value "$tmp/paper/summary.json" uplink.received)" = 4000

# Long runs show their progress.
"$sim" --scenario "$root/deploy/scenarios/paper.yaml" --duration 25 --progress --output "$tmp/long" \
  > /dev/null 2> "$tmp/long.err"
check "a long run shows its progress up to 100 %" grep -q 'simulating 100 %' "$tmp/long.err"

# 2. Overrides and the resolved scenario.
"$sim" --scenario "$root/deploy/scenarios/paper.yaml" --set links.tau_up=0.45 --print-scenario > "$tmp/resolved.yaml"
check "--set overrides a value" grep -q 'tau_up: 0.45' "$tmp/resolved.yaml"
"$sim" --scenario "$tmp/resolved.yaml" --print-scenario > "$tmp/resolved2.yaml"
check "the printed scenario loads back unchanged" cmp -s "$tmp/resolved.yaml" "$tmp/resolved2.yaml"

# 3. Bad input: exit 2 and a message that names the problem.
expect_error() {  # expect_error NAME PATTERN ARGS...
  local name="$1" pattern="$2"
  shift 2
  "$sim" "$@" > "$tmp/err.out" 2>&1
  local rc=$?
  if [ $rc -eq 2 ] && grep -q -- "$pattern" "$tmp/err.out"; then
    passed=$((passed + 1)); echo "PASS: $name"
  else
    failed=$((failed + 1)); echo "FAIL: $name (exit $rc)"; cat "$tmp/err.out"
  fi
}
sed 's/tau_up:/tau_upp:/' "$root/deploy/scenarios/paper.yaml" > "$tmp/typo.yaml"
expect_error "unknown key suggests the nearest one" "did you mean 'tau_up'" --scenario "$tmp/typo.yaml"
expect_error "a missing file is named" "nonexistent.yaml" --scenario "$tmp/nonexistent.yaml"
expect_error "a bad override is named" "links.tau_up" --scenario "$root/deploy/scenarios/paper.yaml" --set links.tau_up=-1
expect_error "a bad sweep range is explained" "FIRST:LAST:STEP" --scenario "$root/deploy/scenarios/paper.yaml" --sweep-tau 0.1-0.2
printf 'design: [1, 2\n' > "$tmp/broken.yaml"
expect_error "malformed YAML is reported with its line" "line" --scenario "$tmp/broken.yaml"
expect_error "tau >= tau_max is refused without --force, naming both" \
  "tau = tau_up + tau_down = 0.55 s is not below tau_max = 0.4999999908642113 s.*--force" \
  --scenario "$root/deploy/scenarios/paper.yaml" --set links.tau_up=0.55 --output "$tmp/beyond"
check "... and nothing is written" test ! -e "$tmp/beyond"
expect_error "an empty --output is refused" "output: must not be empty" \
  --scenario "$root/deploy/scenarios/paper.yaml" --output ""
expect_error "a sweep's --fit-start beyond the run's end is refused" "--fit-start: must be a time in \[0, duration = 12 s)" \
  --scenario "$root/deploy/scenarios/stability.yaml" --set duration=12 --sweep-tau 0.45:0.55:0.1 --fit-start 12
"$sim" --scenario "$root/deploy/scenarios/paper.yaml" --set links.tau_up=0.55 --force --output "$tmp/forced" \
  > "$tmp/forced.out" 2>&1
check "--force runs tau >= tau_max (exit 0)" test $? -eq 0
check "... and says the loop is unstable" grep -q 'tau >= tau_max: unstable' "$tmp/forced.out"

# 4. A short sweep writes the chart's data, and the fitted rate has the root's sign.
"$sim" --scenario "$root/deploy/scenarios/stability.yaml" --set duration=12 --output "$tmp/stab" \
  --sweep-tau 0.45:0.55:0.1 --quiet > "$tmp/sweep.out" 2>&1
check "a sweep across tau_max exits 0 without --force" test $? -eq 0
check "sweep.csv has two delays" test "$(wc -l < "$tmp/stab/sweep/sweep.csv")" -eq 3
check "roots.csv is written" test -s "$tmp/stab/sweep/roots.csv"
check "tau 0.45 decays, tau 0.55 grows" awk -F, 'NR==2 { d = ($2 < 0) } NR==3 { g = ($2 > 0) } END { exit !(d && g) }' \
  "$tmp/stab/sweep/sweep.csv"
check "sweep.csv has the trust flags' columns" grep -q \
  '^tau,fitted_rate,rightmost_root_real,rightmost_root_imag,tau_max,second_root_real,second_root_imag,saturated_steps,flag_saturated,flag_roots_close,safe_mode_rows,flag_safe_mode,velocity_root_real,flag_velocity_unstable$' \
  "$tmp/stab/sweep/sweep.csv"
check "the paper design's fits at 0.45 and 0.55 s are not flagged" \
  awk -F, 'NR > 1 && ($9 != 0 || $10 != 0 || $12 != 0 || $14 != 0) { bad = 1 } END { exit bad }' "$tmp/stab/sweep/sweep.csv"
# With model error the roots are the linearised true loop's; a velocity loop that runs
# away (back-EMF constant 3 % below the nominal) is flagged with a warning.
"$sim" --scenario "$root/deploy/scenarios/stability.yaml" --set plant_error.back_emf_constant=-0.03 \
  --output "$tmp/emf" --sweep-tau 0.3:0.3:0.1 --quiet > "$tmp/emf.out" 2>&1
check "a model-error sweep says whose roots it reports" grep -q "linearised true loop" "$tmp/emf.out"
check "a runaway velocity loop is flagged" awk -F, 'NR == 2 { exit !($14 == 1 && $13 > 0) }' "$tmp/emf/sweep/sweep.csv"
check "... with a warning" grep -q "warning: tau 0.3000 s: the velocity loop is unstable" "$tmp/emf.out"
check "... and no warning is printed" bash -c "! grep -q '^warning' '$tmp/sweep.out'"

# 5. Fits that cannot be trusted are flagged (docs/robustness.md): a design that grows
# faster than the paper's saturates at 24 V within the window; without the limit it does not.
"$sim" --scenario "$root/deploy/scenarios/stability.yaml" --set design.chi3=1000 --output "$tmp/fast" \
  --sweep-tau 0.4:0.4:0.1 --quiet > "$tmp/fast.out" 2>&1
check "a saturated fit is flagged in sweep.csv" awk -F, 'NR == 2 { ok = ($8 > 0 && $9 == 1 && $10 == 0) } END { exit !ok }' \
  "$tmp/fast/sweep/sweep.csv"
check "... with a warning naming the delay and the limit" grep -q '^warning: tau 0.4000 s: the drives saturated at 24 V' \
  "$tmp/fast.out"
"$sim" --scenario "$root/deploy/scenarios/stability.yaml" --set design.chi3=1000 --output "$tmp/fast_free" \
  --sweep-tau 0.4:0.4:0.1 --no-voltage-limit --quiet > "$tmp/fast_free.out" 2>&1
check "--no-voltage-limit: nothing saturates, nothing is flagged" \
  awk -F, 'NR == 2 { ok = ($8 == 0 && $9 == 0 && $10 == 0) } END { exit !ok }' "$tmp/fast_free/sweep/sweep.csv"
expect_error "--no-voltage-limit excludes a --set of the limit" "--no-voltage-limit: cannot be combined with --set safety.voltage_limit" \
  --scenario "$root/deploy/scenarios/stability.yaml" --no-voltage-limit --set safety.voltage_limit=30 --sweep-tau 0.4:0.4:0.1
# chi1 next to the quadratic factor's real rightmost root: two modes of nearly equal rate.
"$sim" --scenario "$root/deploy/scenarios/stability.yaml" --set design.chi1=1.6 --set design.chi3=217.2061 \
  --output "$tmp/close" --sweep-tau 0.3:0.3:0.1 --quiet > "$tmp/close.out" 2>&1
check "two rightmost roots too close to separate are flagged" \
  awk -F, 'NR == 2 { ok = ($9 == 0 && $10 == 1) } END { exit !ok }' "$tmp/close/sweep/sweep.csv"
check "... with a warning naming both roots" grep -q '^warning: tau 0.3000 s: the two rightmost roots -1.60000+0.00000i and -1.65616' \
  "$tmp/close.out"

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
