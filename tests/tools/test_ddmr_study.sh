#!/usr/bin/env bash
# ddmr-study end to end: a study is reproducible from its seed whatever the thread count,
# its files have the promised shape, bad --vary specs exit 2 with one line, and the
# sensitivity sweep has a row per parameter and sign. Prints "N passed, N failed".
#   tests/tools/test_ddmr_study.sh path/to/ddmr-study
set -u
study="$1"
source "$(dirname "${BASH_SOURCE[0]}")/harness.sh"
paper="$root/deploy/scenarios/paper.yaml"
# A short study: 2 s runs (the heading step is at 0.5 s), the fit from 1 s.
short=(--scenario "$paper" --set duration=2 --fit-start 1 --quiet)
mass=(--vary plant_error.chassis_mass=uniform:-0.05:0.05 --vary plant_error.chassis_inertia=normal:0:0.02)

# 1. Reproducible from the seed: 2 workers and 1 worker give the same files.
"$study" "${short[@]}" "${mass[@]}" --samples 6 --seed 7 --threads 2 --output "$tmp/two" > "$tmp/two.out" 2>&1
check "a study exits 0" test $? -eq 0
"$study" "${short[@]}" "${mass[@]}" --samples 6 --seed 7 --threads 1 --output "$tmp/one" > /dev/null 2>&1
check "2 and 1 worker threads give identical samples.csv" cmp -s "$tmp/two/samples.csv" "$tmp/one/samples.csv"
check "2 and 1 worker threads give identical summary.json" cmp -s "$tmp/two/summary.json" "$tmp/one/summary.json"
check "2 and 1 worker threads keep the same worst trace" cmp -s "$tmp/two/worst_1.csv" "$tmp/one/worst_1.csv"
"$study" "${short[@]}" "${mass[@]}" --samples 6 --seed 8 --threads 2 --output "$tmp/other" > /dev/null 2>&1
check "another seed draws other values" bash -c "! cmp -s '$tmp/two/samples.csv' '$tmp/other/samples.csv'"
"$study" "${short[@]}" "${mass[@]}" --samples 4 --seed 7 --threads 2 --output "$tmp/four" > /dev/null 2>&1
check "sample i draws the same values in a smaller study (its own stream)" \
  test "$(head -5 "$tmp/two/samples.csv")" = "$(cat "$tmp/four/samples.csv")"

# 2. The files: N rows, the drawn values within their bounds, the percentiles.
check "samples.csv has a header and 6 rows" test "$(wc -l < "$tmp/two/samples.csv")" -eq 7
check "samples.csv's header names the varied keys and the metrics" grep -qx \
  'sample,plant_error.chassis_mass,plant_error.chassis_inertia,valid,max_abs_err_y2,max_abs_err_y1,settling_time,overshoot,peak_voltage,peak_current,growth_rate,saturated_steps,stable' \
  <(head -1 "$tmp/two/samples.csv")
check "the uniform draws lie in [-0.05, 0.05) and differ" awk -F, 'NR > 1 { if ($2 < -0.05 || $2 >= 0.05) bad = 1; seen[$2] = 1; n++ }
  END { exit !(!bad && length(seen) == n) }' "$tmp/two/samples.csv"
check "every sample ran and is stable" awk -F, 'NR > 1 && ($4 != 1 || $13 != 1) { bad = 1 } END { exit bad }' "$tmp/two/samples.csv"
for m in max_abs_err_y2 max_abs_err_y1 peak_voltage growth_rate overshoot; do
  p5="$(json_value "$tmp/two/summary.json" metrics.$m.p5)"
  p50="$(json_value "$tmp/two/summary.json" metrics.$m.p50)"
  p95="$(json_value "$tmp/two/summary.json" metrics.$m.p95)"
  max="$(json_value "$tmp/two/summary.json" metrics.$m.max)"
  check "summary.json has ordered percentiles of $m (p5 $p5 <= p50 $p50 <= p95 $p95 <= max $max)" \
    bash -c "awk -v a='$p5' -v b='$p50' -v c='$p95' -v d='$max' 'BEGIN { exit !(a != \"\" && a <= b && b <= c && c <= d) }'"
done
check "summary.json's max of max_abs_err_y2 is the largest in samples.csv" test \
  "$(json_value "$tmp/two/summary.json" metrics.max_abs_err_y2.max)" = \
  "$(awk -F, 'NR > 1 && ($5 + 0 > m + 0) { m = $5 } END { print m }' "$tmp/two/samples.csv" | xargs /usr/bin/python3 -c 'import sys; print(float(sys.argv[1]))')"
check "summary.json counts 0 unstable" test "$(json_value "$tmp/two/summary.json" unstable)" = 0
check "the 3 worst traces are kept" test -s "$tmp/two/worst_1.csv" -a -s "$tmp/two/worst_2.csv" -a -s "$tmp/two/worst_3.csv"
check "worst_1.csv is the err_y2 trace at the record rate (2000 rows)" test "$(wc -l < "$tmp/two/worst_1.csv")" -eq 2001
check "the summary is printed" grep -q 'max_abs_err_y2  p5' "$tmp/two.out"

# Beyond tau_max (0.5 s for the paper's design) every sample grows: all counted unstable.
"$study" "${short[@]}" --vary links.tau_up=uniform:0.6:0.7 --samples 3 --output "$tmp/beyond" > /dev/null 2>&1
check "delays beyond tau_max are counted unstable (3 of 3)" test "$(json_value "$tmp/beyond/summary.json" unstable)" = 3
check "and marked stable = 0 with a growing fitted rate" awk -F, 'NR > 1 && !($NF == 0 && $(NF - 2) > 0) { bad = 1 } END { exit bad }' \
  "$tmp/beyond/samples.csv"

# A draw that breaks its key's rule is not run, and said so (half of N(0, 1e-4) is < 0).
"$study" "${short[@]}" --vary noise.heading_std=normal:0:1e-4 --samples 6 --output "$tmp/noise" > "$tmp/noise.out" 2>&1
check "a study with invalid draws still exits 0" test $? -eq 0
check "the invalid draws are rows with valid = 0 and counted" test \
  "$(awk -F, 'NR > 1 && $3 == 0' "$tmp/noise/samples.csv" | wc -l)" = "$(json_value "$tmp/noise/summary.json" invalid)"
check "and each is warned of with the rule" grep -q 'not run: noise.heading_std: must be a finite number >= 0' "$tmp/noise.out"

# 3. Bad input: exit 2, one line naming the problem.
expect_config_error() {  # NAME PATTERN ARGS...
  local name="$1" pattern="$2"
  shift 2
  "$study" "${short[@]}" --samples 2 --output "$tmp/bad" "$@" > "$tmp/bad.out" 2> "$tmp/bad.err"
  local rc=$?
  check "$name exits 2 with one line" test "$rc" -eq 2 -a "$(wc -l < "$tmp/bad.err")" -eq 1
  check "$name names the problem" grep -q -- "$pattern" "$tmp/bad.err"
}
expect_config_error "an unknown key" "plant_error.chasis_mass: unknown key; did you mean 'chassis_mass'" \
  --vary plant_error.chasis_mass=uniform:0:1
expect_config_error "an unknown distribution" "--vary: unknown distribution 'gauss'" \
  --vary plant_error.chassis_mass=gauss:0:1
expect_config_error "uniform with LO >= HI" "--vary: uniform needs LO < HI" --vary links.tau_up=uniform:0.4:0.2
expect_config_error "normal with SD <= 0" "--vary: normal needs SD > 0" --vary links.tau_up=normal:0.3:-1
expect_config_error "a bound that is not a number" "--vary: HI must be a finite number (got 'x'" \
  --vary links.tau_up=uniform:0.2:x
expect_config_error "a spec without a distribution" "--vary: expected KEY=uniform:LO:HI" --vary links.tau_up
expect_config_error "a key given twice" "--vary: key links.tau_up given twice" \
  --vary links.tau_up=uniform:0.2:0.3 --vary links.tau_up=uniform:0.2:0.4
expect_config_error "a text key" "--vary: name is not a numeric key" --vary name=uniform:0:1
expect_config_error "a distribution centred outside the key's rule" "noise.heading_std: must be a finite number >= 0" \
  --vary noise.heading_std=uniform:-2:-1
expect_config_error "a study without --vary" "--vary: a study needs at least one --vary"
expect_config_error "--threads 0" "--threads: must be in" --vary links.tau_up=uniform:0.2:0.3 --threads 0
expect_config_error "a sensitivity of 0 %" "--sensitivity: must be a percentage" \
  --vary links.tau_up=uniform:0.2:0.3 --sensitivity 0

# 4. The sensitivity sweep: the nominal row, then +x % and -x % per parameter.
"$study" "${short[@]}" --sensitivity 5 --vary plant_error.chassis_mass=uniform:-0.1:0.1 \
  --vary links.tau_up=uniform:0.2:0.3 --output "$tmp/sens" > "$tmp/sens.out" 2>&1
check "a sensitivity sweep alone exits 0" test $? -eq 0
check "sensitivity.csv: nominal, then +-5 % of the --vary plant_error key" test "$(cut -d, -f1,2 "$tmp/sens/sensitivity.csv" | tr '\n' ' ')" = \
  "parameter,error nominal,0 plant_error.chassis_mass,0.05 plant_error.chassis_mass,-0.05 "
check "the key that is no plant_error key is skipped, with a note" grep -q 'skips links.tau_up' "$tmp/sens.out"
check "+5 % chassis mass costs matching against the nominal run" awk -F, \
  'NR == 2 { n = $3 } NR == 3 { p = $3 } END { exit !(p > 100 * n) }' "$tmp/sens/sensitivity.csv"
"$study" "${short[@]}" --sensitivity 2 --threads 2 --output "$tmp/sens_all" > /dev/null 2>&1
check "without --vary every robot parameter is swept (1 + 2 x 13 rows)" test "$(wc -l < "$tmp/sens_all/sensitivity.csv")" -eq 28

# 5. --plot, when matplotlib is there.
if /usr/bin/python3 -c 'import matplotlib, numpy' 2> /dev/null; then
  "$study" "${short[@]}" --vary plant_error.chassis_mass=uniform:-0.05:0.05 --samples 4 --sensitivity 5 --plot \
    --output "$tmp/plot" > "$tmp/plot.out" 2>&1
  check "--plot exits 0" test $? -eq 0
  for f in study_histograms study_scatter study_worst study_sensitivity; do
    check "--plot writes $f.png" test -s "$tmp/plot/$f.png"
  done
else
  echo "SKIP: --plot (no matplotlib for /usr/bin/python3)"
fi

# The progress bar: on stderr, forced with --progress when stderr is not a terminal.
"$study" --scenario "$paper" --set duration=2 --fit-start 1 "${mass[@]}" --samples 3 --seed 7 --threads 2 \
  --progress --output "$tmp/bar" > /dev/null 2> "$tmp/bar.err"
check "--progress draws the bar on stderr up to 3/3" grep -q 'samples \[#*\] 3/3' "$tmp/bar.err"

echo "$passed passed, $failed failed"
test "$failed" -eq 0
