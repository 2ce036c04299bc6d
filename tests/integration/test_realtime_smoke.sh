#!/usr/bin/env bash
# The paper scenario in real time, 3 s, tau split 0.295 up / 0.005 down (real time
# cannot run tau_down = 0: a sample cannot arrive before it is sent). Tolerances are
# those of a loaded 2-core machine; the measured values are printed.
#   tests/integration/test_realtime_smoke.sh BUILD_DIR DOMAIN_ID
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

launch "$tmp/rt" "$paper" realtime --duration 3 --set links.tau_up=0.295 --set links.tau_down=0.005 --timeout 60 \
  --record-all
out="$tmp/rt"
check "real time: all three exit 0 (${launch_wall} s wall for 3 s)" test "$launch_rc" -eq 0
rows=$(($(wc -l < "$out/run.csv") - 1))
check "real time: run.csv has ~3000 rows ($rows)" test "$rows" -ge 2970 -a "$rows" -le 3000
check "real time: run.csv is complete" tool complete "$out/run.csv"
err=$("$py" "$tools" json "$out/summary.json" max_abs_err_y2)
err1=$("$py" "$tools" json "$out/summary.json" max_abs_err_y1)
echo "  measured: max |err_y2| = $err rad, max |err_y1| = $err1 m/s"
check "real time: max |err_y2| = $err rad < 1e-3 rad" le "$err" 1e-3

# The consumer is never early: the operator never used a heading sample before stamp + tau_up
# (and, with the 2 ms release lead, nearly always had it exactly in time).
check "real time: the operator never used a sample before stamp + tau_up" \
  tool never_early "$out/operator.csv" "$out/robot.csv" 0.295 0.9
# --record-all: every topic is in the run's folder.
for f in heading_raw heading_uplink heading_loopback command_raw command_downlink link_config design run_start \
  markers robot operator netem_stats netem_samples events; do
  check "real time --record-all: $f.csv recorded" test -s "$out/$f.csv"
done

# The netem's release error per link: min / mean / p99 / max.
num='[0-9.]+'
for link in uplink loopback downlink; do
  line=$(grep -E "^netem: $link +received" "$out/logs/netem.log")
  echo "  $line"
  check "netem.log: $link release error min/mean/p99/max" \
    grep -qE "^netem: $link +received .*release error min $num us, mean $num us, p99 $num us, max $num us" \
    "$out/logs/netem.log"
done
check "netem: every heading and command delivered or accounted for" \
  bash -c "grep -E '^netem: (uplink|loopback|downlink) ' '$out/logs/netem.log' | grep -c 'received 3000,' | grep -qx 3"

# Loop timing of the robot and the operator: min / mean / sd / p99 / max, missed deadlines.
timing="loop timing \\(period [0-9]+ [nu]s\\): min $num us, mean $num us, sd $num us, p99 $num us, max $num us, missed [0-9]+ of [0-9]+"
grep -hE 'loop timing' "$out/logs/robot.log" "$out/logs/operator.log" | sed 's/^ */  /'
check "robot.log: loop timing min/mean/sd/p99/max and missed deadlines" grep -qE "^robot: $timing" "$out/logs/robot.log"
check "operator.log: its own loop timing min/mean/sd/p99/max and missed deadlines" \
  grep -qE "^ *operator +$timing" "$out/logs/operator.log"

# What the recorder stored of the netem's statistics (netem_stats.csv, the operator's
# summary) ends with the netem's final statistics, not a snapshot taken before the end.
check "netem_stats.csv: the last row of each link is the netem's final statistics" \
  tool recorded_stats "$out/netem_stats.csv" "$out/logs/netem.log"

finish
