#!/usr/bin/env bash
# Timestamp-and-hold under a jittery uplink (lockstep): raw network delays uniform in
# [20, 250] ms. With tau_up = 0.3 s above the largest delay, nothing is late though
# samples overtake each other, and the operator uses every sample exactly at
# stamp + tau_up. With tau_up = 0.2 s the samples slower than 0.2 s are late, exactly
# as many as the simulator's seeded model predicts.
#   tests/integration/test_latency_under_jitter.sh BUILD_DIR DOMAIN_ID
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

jitter=(--set links.seed=3 --set links.uplink.delay=0.135 --set links.uplink.jitter=0.115
  --set links.uplink.distribution=uniform)

# 1. tau_up = 0.3 s > max delay.
launch "$tmp/hold" "$paper" lockstep "${jitter[@]}" --set links.tau_up=0.3
check "tau_up 0.3: exit 0 (${launch_wall} s)" test "$launch_rc" -eq 0
netem="$tmp/hold/netem_summary.json"
late=$("$py" "$tools" netem_stat "$netem" uplink late)
reordered=$("$py" "$tools" netem_stat "$netem" uplink reordered)
delivered=$("$py" "$tools" netem_stat "$netem" uplink delivered)
check "tau_up 0.3: no uplink sample late (late $late)" test "${late:-x}" = 0
check "tau_up 0.3: samples overtook each other (reordered $reordered of $delivered)" test "${reordered:-0}" -gt 0
check "tau_up 0.3: every sample delivered ($delivered)" test "${delivered:-0}" -eq 4000
check "tau_up 0.3: the raw uplink delays span [20, 250] ms" tool delay_range "$tmp/hold/netem_samples.csv" 0 0.020 0.250
check "tau_up 0.3: operator psi5, psi6 at tick t are exactly the robot's phi, phi' at t - tau_up" \
  tool heading_delay "$tmp/hold/operator.csv" "$tmp/hold/robot.csv" 0.3
err=$("$py" "$tools" json "$tmp/hold/summary.json" max_abs_err_y2)
check "tau_up 0.3: tracking unaffected by the jitter (max |err_y2| = $err rad <= 1e-4)" \
  le "$err" 1e-4

# 2. tau_up = 0.2 s < max delay: the slow samples are late.
launch "$tmp/short" "$paper" lockstep "${jitter[@]}" --set links.tau_up=0.2
check "tau_up 0.2: exit 0 (${launch_wall} s)" test "$launch_rc" -eq 0
simulate "$tmp/sim" "$paper" "${jitter[@]}" --set links.tau_up=0.2
check "tau_up 0.2: ddmr-sim exits 0" test "$sim_rc" -eq 0
late=$("$py" "$tools" netem_stat "$tmp/short/netem_summary.json" uplink late)
read -r over fated < <("$py" "$tools" late_rows "$tmp/short/netem_samples.csv" 0 0.2)
predicted=$("$py" "$tools" sim_stat "$tmp/sim/summary.json" uplink late)
echo "  uplink late: netem $late, netem_samples.csv rows with delay > 0.2 s: $over (fate late: $fated), ddmr-sim $predicted"
check "tau_up 0.2: some samples are late ($late)" test "${late:-0}" -gt 0
check "tau_up 0.2: late == offers with network delay > tau_up in netem_samples.csv" test "${late:-x}" = "${over:-y}"
check "tau_up 0.2: late == offers logged with fate late" test "${late:-x}" = "${fated:-y}"
check "tau_up 0.2: late == the simulator's prediction" test "${late:-x}" = "${predicted:-y}"

finish
