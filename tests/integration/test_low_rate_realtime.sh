#!/usr/bin/env bash
# 100 and 250 Hz links in real time with the model-based holds on all three links: the
# paper scenario through the three processes, without loss and with 10 % Bernoulli loss on
# each link, holds the bounds of those rates (1e-4 and 1e-5 rad) (in process and in lockstep the model
# holds reach 1.5e-6 rad; real time adds the host's timing). The split: tau_down = one
# operator period, since the netem releases a period ahead (run.release_lead) and the
# robot runs a period's inner steps as one burst.
#   tests/integration/test_low_rate_realtime.sh BUILD_DIR DOMAIN_ID
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

low=(--duration 3 --timeout 60
  --set rates.sensor=100 --set rates.operator=100 --set rates.record=100
  --set links.tau_up=0.29 --set links.tau_down=0.01 --set run.release_lead=0.01
  --set schemes.loopback_hold=model --set schemes.downlink_hold=model --set schemes.uplink_hold=model)
loss=(--set links.seed=5)
for link in uplink loopback downlink; do
  loss+=(--set "links.$link.loss_model=bernoulli" --set "links.$link.loss=0.1")
done

# What a large error would come from: commands late at the netem (dropped), the robot's
# mode changes, and what the rebuilds could not use.
explain() {
  echo "  late commands $("$py" "$tools" netem_stat "$1/netem_summary.json" downlink late)," \
    "robot mode changes $("$py" "$tools" json "$1/robot_summary.json" mode_changes)," \
    "robot rebuilds $("$py" "$tools" json "$1/robot_summary.json" rebuilds.late_samples rebuilds.late_commands)," \
    "operator rebuild late $("$py" "$tools" json "$1/summary.json" operator.rebuilds.late_samples)"
}

for case in exact lossy; do
  extra=()
  [ "$case" = lossy ] && extra=("${loss[@]}")
  launch "$tmp/$case" "$paper" realtime "${low[@]}" "${extra[@]}"
  check "100 Hz, model holds, $case: all three exit 0 (${launch_wall} s)" test "$launch_rc" -eq 0
  err=$("$py" "$tools" json "$tmp/$case/summary.json" max_abs_err_y2)
  echo "  measured: max |err_y2| = $err rad ($case)"
  explain "$tmp/$case"
  check "100 Hz, model holds, $case: max |err_y2| = $err rad <= 1e-4 rad" le "$err" 1e-4
done
# 250 Hz: its bound is 1e-5 rad (tau_down and the lead: one 4 ms period).
at250=(--set rates.sensor=250 --set rates.operator=250 --set rates.record=250
  --set links.tau_up=0.296 --set links.tau_down=0.004 --set run.release_lead=0.004)
for case in exact lossy; do
  extra=()
  [ "$case" = lossy ] && extra=("${loss[@]}")
  launch "$tmp/250$case" "$paper" realtime "${low[@]}" "${extra[@]}" "${at250[@]}"
  check "250 Hz, model holds, $case: all three exit 0 (${launch_wall} s)" test "$launch_rc" -eq 0
  err=$("$py" "$tools" json "$tmp/250$case/summary.json" max_abs_err_y2)
  echo "  measured: max |err_y2| = $err rad (250 Hz, $case)"
  explain "$tmp/250$case"
  check "250 Hz, model holds, $case: max |err_y2| = $err rad <= 1e-5 rad" le "$err" 1e-5
done

lost=$("$py" "$tools" netem_stat "$tmp/lossy/netem_summary.json" downlink lost)
check "lossy: commands were lost (downlink lost $lost)" test "${lost:-0}" -gt 0
lost=$("$py" "$tools" netem_stat "$tmp/lossy/netem_summary.json" uplink lost)
check "lossy: uplink headings were lost (uplink lost $lost)" test "${lost:-0}" -gt 0

finish
