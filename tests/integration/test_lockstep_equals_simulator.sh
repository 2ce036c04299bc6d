#!/usr/bin/env bash
# The three processes in lockstep compute what the in-process simulator computes (both
# run the same node cores): run.csv byte-identical to ddmr-sim's, deterministic across runs, and
# under an impairment that loses, jitters and reorders the netem's statistics equal the
# simulator's prediction exactly; also when the run ends inside a batch of the robot's
# telemetry.
#   tests/integration/test_lockstep_equals_simulator.sh BUILD_DIR DOMAIN_ID
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

# 1. The paper scenario as it is.
launch "$tmp/a" "$paper" lockstep
check "paper, lockstep: the three processes exit 0 (${launch_wall} s)" test "$launch_rc" -eq 0
simulate "$tmp/sim" "$paper"
check "paper: ddmr-sim exits 0" test "$sim_rc" -eq 0
check "paper: run.csv is byte-identical to ddmr-sim's" cmp "$tmp/a/run.csv" "$tmp/sim/run.csv"
check "paper: netem statistics equal the simulator's" tool stats_vs_sim "$tmp/a/netem_summary.json" "$tmp/sim/summary.json"
check "paper: the recorder's netem_stats.csv ends with the netem's final statistics" \
  tool recorded_stats "$tmp/a/netem_stats.csv" "$tmp/a/netem_summary.json"

# 2. Determinism: a second run gives the same bytes.
launch "$tmp/b" "$paper" lockstep
check "paper, second lockstep run exits 0 (${launch_wall} s)" test "$launch_rc" -eq 0
for f in run.csv robot.csv operator.csv; do
  check "paper: the second run's $f is byte-identical" cmp "$tmp/a/$f" "$tmp/b/$f"
done
# The netem logs offers in arrival order, and headings and commands interleave freely.
check "paper: the second run's netem_samples.csv has the same rows" \
  tool same_rows "$tmp/a/netem_samples.csv" "$tmp/b/netem_samples.csv"

# 3. An impairment on the heading links: normal jitter (some draws truncated at 0),
#    Bernoulli loss, reordering; the seed fixed.
impaired=(--set links.seed=7
  --set links.uplink.delay=0.1 --set links.uplink.jitter=0.05 --set links.uplink.distribution=normal
  --set links.uplink.loss_model=bernoulli --set links.uplink.loss=0.05
  --set links.loopback.delay=0.08 --set links.loopback.jitter=0.04 --set links.loopback.distribution=normal
  --set links.loopback.loss_model=bernoulli --set links.loopback.loss=0.05 --set links.loopback.reorder=0.1)
launch "$tmp/imp" "$paper" lockstep "${impaired[@]}"
check "impaired heading links, lockstep: exit 0 (${launch_wall} s)" test "$launch_rc" -eq 0
simulate "$tmp/simimp" "$paper" "${impaired[@]}"
check "impaired heading links: ddmr-sim exits 0" test "$sim_rc" -eq 0
check "impaired heading links: run.csv is byte-identical to ddmr-sim's" cmp "$tmp/imp/run.csv" "$tmp/simimp/run.csv"
check "impaired heading links: the netem's final stats equal the simulator's exactly" \
  tool stats_vs_sim "$tmp/imp/netem_summary.json" "$tmp/simimp/summary.json"
check "impaired heading links: netem_stats.csv ends with the netem's final statistics" \
  tool recorded_stats "$tmp/imp/netem_stats.csv" "$tmp/imp/netem_summary.json"
lost=$("$py" "$tools" netem_stat "$tmp/imp/netem_summary.json" uplink lost)
check "impaired heading links: samples were lost (uplink lost $lost)" test "${lost:-0}" -gt 0

# 4. The commands delayed too (tau_down > 0), with jitter, loss and duplicates on the
#    downlink: the robot runs up to tau_down ahead of the operator.
delayed=(--set links.seed=11 --set links.tau_up=0.1 --set links.tau_down=0.2
  --set links.uplink.delay=0.05 --set links.uplink.jitter=0.02
  --set links.downlink.delay=0.1 --set links.downlink.jitter=0.05
  --set links.downlink.loss_model=bernoulli --set links.downlink.loss=0.05 --set links.downlink.duplicate=0.05)
launch "$tmp/down" "$paper" lockstep "${delayed[@]}"
check "delayed commands (tau 0.1 + 0.2), lockstep: exit 0 (${launch_wall} s)" test "$launch_rc" -eq 0
simulate "$tmp/simdown" "$paper" "${delayed[@]}"
check "delayed commands: ddmr-sim exits 0" test "$sim_rc" -eq 0
check "delayed commands: run.csv is byte-identical to ddmr-sim's" cmp "$tmp/down/run.csv" "$tmp/simdown/run.csv"
check "delayed commands: the netem's final stats equal the simulator's exactly" \
  tool stats_vs_sim "$tmp/down/netem_summary.json" "$tmp/simdown/summary.json"
# run.csv's r and g at t are the operator's tick at t (as in ddmr-sim's run.csv), whatever
# order the robot's and the operator's telemetry reach the recorder in.
check "delayed commands: ddmr-sim's run.csv r, g are the operator's values at the same tick" \
  tool same_tick_values "$tmp/simdown/run.csv" "$tmp/down/operator.csv" r g
check "delayed commands: run.csv r, g are the operator's values at the same tick (exact)" \
  tool same_tick_values "$tmp/down/run.csv" "$tmp/down/operator.csv" r g

# 5. A 100 Hz link with the model-based holds on all three links and 10 % loss on each:
#    what the samples carry for them (a heading's phi'', a command's reference-model points
#    and announced steps of r) crosses DDS and the netem as it crosses the simulator's
#    in-memory transport, and the loss costs nothing.
low=(--set rates.sensor=100 --set rates.operator=100 --set rates.record=100
  --set schemes.loopback_hold=model --set schemes.downlink_hold=model --set schemes.uplink_hold=model
  --set links.uplink.loss_model=bernoulli --set links.uplink.loss=0.1
  --set links.loopback.loss_model=bernoulli --set links.loopback.loss=0.1
  --set links.downlink.loss_model=bernoulli --set links.downlink.loss=0.1)
# NAME DIR BOUND ARGS...: ARGS in lockstep and in ddmr-sim; exit 0, run.csv byte-identical,
# max |y2 - y_m| <= BOUND.
model_holds_equal_the_simulator() {
  local name=$1 dir=$2 bound=$3
  shift 3
  launch "$tmp/$dir" "$paper" lockstep "$@"
  check "$name, lockstep: exit 0 (${launch_wall} s)" test "$launch_rc" -eq 0
  simulate "$tmp/sim$dir" "$paper" "$@"
  check "$name: run.csv is byte-identical to ddmr-sim's" cmp "$tmp/$dir/run.csv" "$tmp/sim$dir/run.csv"
  local err
  err=$("$py" "$tools" json "$tmp/$dir/summary.json" max_abs_err_y2)
  check "$name: max |y2 - y_m| = $err rad <= $bound" awk -v e="$err" -v b="$bound" 'BEGIN { exit !(e <= b) }'
}
model_holds_equal_the_simulator "100 Hz, model holds, 10 % loss" low 1e-5 "${low[@]}"
lost=$("$py" "$tools" netem_stat "$tmp/low/netem_summary.json" downlink lost)
check "100 Hz, model holds, 10 % loss: commands were lost (downlink lost $lost)" test "${lost:-0}" -gt 0
# And the other cases of the two rates: 100 Hz without loss, 250 Hz without and with it.
holds=(--set schemes.loopback_hold=model --set schemes.downlink_hold=model --set schemes.uplink_hold=model)
at250=(--set rates.sensor=250 --set rates.operator=250 --set rates.record=250)
model_holds_equal_the_simulator "100 Hz, model holds" exact100 1e-5 \
  --set rates.sensor=100 --set rates.operator=100 --set rates.record=100 "${holds[@]}"
model_holds_equal_the_simulator "250 Hz, model holds" mid 1e-5 "${at250[@]}" "${holds[@]}"
model_holds_equal_the_simulator "250 Hz, model holds, 10 % loss" mid_lossy 1e-5 "${low[@]}" "${at250[@]}"

# 6. Model and sensor error: the robot process's plant is the true robot and its sensor
#    quantizes and biases the heading, exactly as in the simulator.
robust=(--set plant_error.chassis_mass=0.05 --set plant_error.torque_constant=-0.01
  --set heading_sensor.resolution=0.001 --set heading_sensor.bias=0.002)
launch "$tmp/err" "$paper" lockstep "${robust[@]}"
check "model and sensor error, lockstep: exit 0 (${launch_wall} s)" test "$launch_rc" -eq 0
simulate "$tmp/simerr" "$paper" "${robust[@]}"
check "model and sensor error: run.csv is byte-identical to ddmr-sim's" cmp "$tmp/err/run.csv" "$tmp/simerr/run.csv"
check "model and sensor error: it differs from the exact run's" bash -c "! cmp -s '$tmp/err/run.csv' '$tmp/a/run.csv'"

# 7. A run that ends inside a batch of the robot's telemetry (10 rows a DDS sample at
#    1 kHz): 1.235 s is 123 full batches and one of 5 rows, which the robot sends at the
#    end. Without it, run.csv would stop at 1.229 s and robot.csv miss its last 5 rows.
launch "$tmp/part" "$paper" lockstep --set duration=1.235
check "a partial last telemetry batch, lockstep: exit 0 (${launch_wall} s)" test "$launch_rc" -eq 0
simulate "$tmp/simpart" "$paper" --set duration=1.235
check "a partial last telemetry batch: run.csv is byte-identical to ddmr-sim's" \
  cmp "$tmp/part/run.csv" "$tmp/simpart/run.csv"
rows=$("$py" "$tools" json "$tmp/part/summary.json" robot_rows)
check "a partial last telemetry batch: the recorder got all 1235 robot rows (robot_rows $rows)" test "$rows" = 1235
batches=$("$py" "$tools" json "$tmp/part/robot_summary.json" telemetry_samples)
check "a partial last telemetry batch: 124 telemetry samples sent, 123 of 10 rows and the last of 5 ($batches)" \
  test "$batches" = 124

finish
