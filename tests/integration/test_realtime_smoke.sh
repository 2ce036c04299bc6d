#!/usr/bin/env bash
# The paper scenario in real time, 3 s, tau split 0.295 up / 0.005 down (real time
# cannot run tau_down = 0: a sample cannot arrive before it is sent), with the model-based
# holds of the main job: a burst of commands late at the netem (a stall of the host's
# timer) then costs nothing, where the polynomial holds can miss the step of r by 0.1 rad.
# Tolerances are those of a loaded 2-core machine; the measured values are printed.
#   tests/integration/test_realtime_smoke.sh BUILD_DIR DOMAIN_ID
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

# Each process's threads as the kernel has them, every 0.2 s during the run: how many at
# each SCHED_FIFO priority ("-": the normal scheduler), e.g. "ddmr-netem 1x- 7x20 1x21".
sample_priorities() {
  while :; do
    for exe in "$robot" "$netem" "$operator"; do
      for pid in $(pgrep -f "^$exe .*--domain $domain( |\$)"); do
        echo "${exe##*/} $(ps -L -o rtprio= -p "$pid" | tr -d ' ' | sort | uniq -c | awk '{ printf "%sx%s ", $1, $2 }')"
      done
    done
    sleep 0.2
  done > "$tmp/priorities"
}
sample_priorities &
sampler=$!
started_pids+=("$sampler")
launch "$tmp/rt" "$paper" realtime --duration 3 --set links.tau_up=0.295 --set links.tau_down=0.005 --timeout 60 \
  "${model_holds[@]}" --record-all
out="$tmp/rt"
kill "$sampler" 2> /dev/null
wait "$sampler" 2> /dev/null
check "real time: all three exit 0 (${launch_wall} s wall for 3 s)" test "$launch_rc" -eq 0
# The loop's thread one SCHED_FIFO priority above its process's Fast DDS threads
# (--loop-boost 1) while it runs: seen in each process, with threads at 20 beside it.
# As root only, where SCHED_FIFO is permitted (test_realtime_options.sh checks the warning
# where it is not).
if [ "$(id -u)" -eq 0 ]; then
  for exe in ddmr-robot ddmr-netem ddmr-operator; do
    seen=$(grep "^$exe " "$tmp/priorities" | sort | uniq -c | sort -rn | head -n 3 | tr -s ' \n' ' ')
    check "real time: $exe ran its loop on SCHED_FIFO 21, one thread, above its threads at 20 (seen: $seen)" \
      awk -v exe="$exe" '$1 == exe { one = at20 = 0; for (i = 2; i <= NF; ++i) { one += ($i == "1x21"); at20 += ($i ~ /x20$/) }
        if (one && at20) found = 1 } END { exit !found }' "$tmp/priorities"
  done
fi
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

# The netem's release error per link (netem_summary.json): one per delivered sample,
# min <= mean <= max and min <= p99 <= max.
netem="$out/netem_summary.json"
for link in uplink loopback downlink; do
  read -r delivered errors <<< "$("$py" "$tools" json "$netem" "$link.delivered" "$link.release_errors")"
  check "netem_summary.json: $link has a release error per delivered sample ($errors of $delivered)" \
    test "${errors:-0}" -gt 0 -a "${errors:-0}" = "${delivered:-x}"
  check "netem_summary.json: $link release error min <= mean <= max" \
    tool ordered "$netem" "$link.release_error_min_ns" "$link.release_error_mean_ns" "$link.release_error_max_ns"
  check "netem_summary.json: $link release error min <= p99 <= max" \
    tool ordered "$netem" "$link.release_error_min_ns" "$link.release_error_p99_ns" "$link.release_error_max_ns"
done
check "netem_summary.json: the releases past their gate are counted and the first ones kept, with the run's epoch" \
  tool past_gate "$netem" 256
received=$("$py" "$tools" json "$netem" uplink.received loopback.received downlink.received)
check "netem: every heading and command received (uplink, loop-back, downlink: $received)" \
  test "$received" = "3000 3000 3000"

# Loop timing of the robot (robot_summary.json, and as the operator recorded it) and of
# the operator (summary.json): min <= mean <= p99 <= max, every period measured.
for where in "$out/robot_summary.json:loop_timing" "$out/summary.json:loop_timing.robot" \
  "$out/summary.json:loop_timing.operator" "$out/summary.json:operator.loop_timing"; do
  file=${where%%:*} key=${where#*:}
  samples=$("$py" "$tools" json "$file" "$key.samples")
  check "${file##*/} $key: ~3000 periods measured ($samples)" test "${samples:-0}" -ge 2970 -a "${samples:-0}" -le 3000
  check "${file##*/} $key: min <= mean <= p99 <= max" \
    tool ordered "$file" "$key.min_ns" "$key.mean_ns" "$key.p99_ns" "$key.max_ns"
done
check "summary.json: the robot's loop timing is the robot's own report" \
  test "$("$py" "$tools" json "$out/summary.json" loop_timing.robot)" = "$("$py" "$tools" json "$out/robot_summary.json" loop_timing)"

# What the recorder stored of the netem's statistics (netem_stats.csv, the operator's
# summary) ends with the netem's final statistics, not a snapshot taken before the end.
check "netem_stats.csv: the last row of each link is the netem's final statistics" \
  tool recorded_stats "$out/netem_stats.csv" "$netem"

finish
