#!/usr/bin/env bash
# The netem held back, as a host stall would hold it: the main job's scenario
# (paper-network: tau 0.295 + 0.005 s, the three model-based holds) in real time for 5 s,
# with the netem stopped (SIGSTOP) for 20 ms twelve times from just before the step of r
# at 0.5 s on. Each stop delays the releases due meanwhile past their gate (stamp + hold;
# the lead is 2 ms). The netem must count them and keep them with their times
# (netem_summary.json: released_past_gate, past_gate), and keep each link's slowest
# releases with their instants (slowest_releases); the robot and the operator must bridge
# them with their model holds, so that the heading matches the model as in a run without
# stops (1.5e-6 rad), and the watchdog (overdue_after 50 ms) must stay in closed loop.
#
# What makes it fail, e.g.: a netem that does not count or keep a release after its gate
# (released_past_gate 0 although it was stopped), kept releases out of time order or
# without the run's epoch, slowest releases that miss the slowest one, polynomial heading
# holds (a netem stopped 30 ms 16 times gave 1.9e-5 rad with the model downlink alone,
# 1.476e-6 with all three), a watchdog that reacts to a 20 ms gap.
#   tests/integration/test_netem_stalls.sh BUILD_DIR DOMAIN_ID
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
source "$(dirname "${BASH_SOURCE[0]}")/faults.sh"

out="$tmp/run"
"$launch" --scenario "$root/deploy/scenarios/paper-network.yaml" --output "$out" --domain "$domain" --duration 5 \
  --timeout 60 > "$tmp/launch.log" 2>&1 &
launcher=$!
started_pids+=("$launcher")
netem_pid=""
for _ in $(seq 200); do
  netem_pid=$(pgrep -f "^$netem .*--domain $domain( |$)" | head -n 1)
  [ -n "$netem_pid" ] && grep -qs '\] engaged:' "$out/logs/robot.log" && break
  sleep 0.05
done
check "the netem is running (pid ${netem_pid:-none}) and the robot engaged" test -n "$netem_pid"
# The robot engages start_delay before t = 0; the stops begin shortly before the step of r.
sleep "$(awk -v d="$start_delay" 'BEGIN { printf "%.2f", d + 0.4 }')"
stops=12
for _ in $(seq "$stops"); do
  kill -STOP "$netem_pid" 2> /dev/null
  sleep 0.02
  kill -CONT "$netem_pid" 2> /dev/null
  sleep 0.25
done
wait "$launcher"
rc=$?
check "launch.sh: all three exit 0 (status $rc)" test "$rc" -eq 0
[ "$rc" -eq 0 ] || tail -n 20 "$tmp/launch.log" | sed 's/^/  /'

netem_summary="$out/netem_summary.json"
read -r up loop down <<< "$("$py" "$tools" json "$netem_summary" uplink.released_past_gate \
  loopback.released_past_gate downlink.released_past_gate)"
echo "  measured: released past their gate: uplink ${up:-?}, loop-back ${loop:-?}, downlink ${down:-?}"
check "the netem counted releases past their gate on the uplink and the loop-back after $stops stops (${up:-?}, ${loop:-?})" \
  test "${up:-0}" -gt 0 -a "${loop:-0}" -gt 0
check "netem_summary.json: the first of them kept in time order, with the run's epoch" tool past_gate "$netem_summary" 256
check "netem_summary.json: each link's 64 slowest releases kept in time order, the slowest of all among them" \
  tool slowest "$netem_summary" 64

# A host stall on top of a stop can make the gap longer than overdue_after (50 ms): then a
# grace period is the watchdog's right answer, not a fault, and the bound does not apply.
stall=$(largest_stall_ms "$out" || echo 0)
changes=$("$py" "$tools" json "$out/robot_summary.json" mode_changes)
err=$("$py" "$tools" json "$out/summary.json" max_abs_err_y2)
echo "  measured: longest hold-up of the netem or the operator $stall ms (a 20 ms stop included); robot mode changes $changes"
if [ "$changes" = 0 ]; then
  pass "the robot stayed in closed loop through every stop"
  check "max |y2 - y_m| = $err rad < 5e-6 (1.5e-6 without stops): the model holds bridged every stop" \
    awk -v e="$err" 'BEGIN { exit !(e != "" && e + 0 < 5e-6) }'
else
  check "the robot left closed loop only after a hold-up past overdue_after: the host's stall on top of a stop ($stall ms >= 45)" \
    awk -v s="$stall" 'BEGIN { exit !(s + 0 >= 45) }'
  check "the robot's record has no NaN or Inf" tool all_finite "$out/robot_log.csv" "$out/run.csv"
fi
finish
