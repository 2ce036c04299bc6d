#!/usr/bin/env bash
# Soak: the paper-network impairment (uniform jitter 20-250 ms, 1 % Bernoulli loss on the
# uplink and the loop-back, tau = 0.295 + 0.005 s) over 10 simulated minutes in lockstep
# (about a minute of wall time), then 45 s in real time, with the heading command stepping
# between 1.0 and 1.2 rad every 15 s and the linear velocity changing once a minute.
# Checked for each run:
#   memory     VmRSS of netem, operator and robot sampled every 2 s: the growth from 20 %
#              of the run (after warm-up) to its end stays below a bound;
#   drift      lockstep: max |y2 - y_m| of every minute below the paper's 1e-4 rad, the
#              last minute's at most 3x the second's; the same at rest (>= 8 s after a
#              step of r, below 1e-5 rad). Real time (15 s windows): the maxima are
#              printed and bounded (0.05 rad), the error at rest below 1e-5 rad: there a
#              stall of the machine during a step, not the loop, decides the maximum;
#   statistics per link received = delivered + lost + late (+ pending, 0), the loss rate
#              within 5 binomial sigmas of 1 %, netem_samples.csv and netem_stats.csv
#              agree with the netem's final statistics, the robot's heading samples are
#              what the uplink and the loop-back received, and the telemetry rows are
#              duration x record rate.
# Real-time deadlines are not asserted (a loaded 2-core machine misses some); the loop
# timing is printed. 2.5-3 min of wall time on 2 cores (lockstep 6-11x real time).
#   tests/integration/test_soak.sh BUILD_DIR DOMAIN_ID
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

loss=0.01             # the scenario's Bernoulli loss on the uplink and the loop-back
bound_lockstep=8      # [MiB] RSS growth allowed over the last 80 % of the lockstep soak
bound_realtime=2      # [MiB] the same over the last 80 % of the real-time soak
# (measured: at most +0.15 MiB; a leak of one 32-byte block per heading sample would add
# 14.5 MiB over the lockstep span and 1.1 MiB over the real-time one)
err_bound=1e-4        # [rad] the paper's bound on |y2 - y_m|
drift_ratio=3         # the last window's max at most this times the second window's
settle=8              # [s] after a step of r the loop is at rest ...
settled_bound=1e-5    # [rad] ... and |y2 - y_m| stays below this (measured ~5e-10)
rt_err_bound=0.05     # [rad] real time: the tracking error stays bounded (as in test_loss_rate)

# scenario DURATION CLOCK FILE: paper-network.yaml with the soak's command schedule.
scenario() {
  local duration="$1" clock="$2" file="$3"
  {
    sed -e '/^commands:/,$d' "$root/deploy/scenarios/paper-network.yaml"
    echo "commands:"
    echo "  linear_velocity:                  # the paper's +10 %, then 0.6 / 0.55 m/s once a minute"
    echo "    - {at: 0.0, value: 0.5}"
    echo "    - {at: 0.5, value: 0.55}"
    awk -v d="$duration" 'BEGIN { for (k = 0; 60 * k + 37.75 < d; k++)
      printf "    - {at: %.2f, value: %s}\n", 60 * k + 37.75, (k % 2 == 0) ? "0.6" : "0.55" }'
    echo "  heading:                          # 1.0 -> 1.2 -> 1.0 rad ... every 15 s"
    echo "    - {at: 0.0, value: 1.0}"
    awk -v d="$duration" 'BEGIN { for (k = 0; 15 * k + 0.5 < d; k++)
      printf "    - {at: %.2f, value: %s}\n", 15 * k + 0.5, (k % 2 == 0) ? "1.2" : "1.0" }'
    echo "run:"
    echo "  clock: $clock"
    echo "duration: $duration"
    echo "output: out/soak"
  } > "$file"
}

# alive PID: the process exists and is not a zombie.
alive() {
  local state
  state=$(awk '{ print $3 }' "/proc/$1/stat" 2>/dev/null) && [ "$state" != Z ]
}

# soak OUT SCENARIO CLOCK TIMEOUT: deploy/launch.sh in the background on this test's
# domain; while it runs, every 2 s, one line per process to OUT.rss:
# "wall_s name pid VmRSS_KiB RssAnon_KiB" (the processes are launch.sh's grandchildren,
# under timeout(1)). Sets launch_rc and launch_wall.
soak() {
  local out="$1" file="$2" clock="$3" timeout="$4"
  local t0 pid now tp p name mem
  t0=$(date +%s.%N)
  "$launch" --scenario "$file" --output "$out" --domain "$domain" --clock "$clock" --timeout "$timeout" --quiet \
    > "$out.launch" 2>&1 &
  pid=$!
  started_pids+=("$pid")
  : > "$out.rss"
  while alive "$pid"; do
    now=$(date +%s.%N)
    for tp in $(pgrep -P "$pid"); do
      for p in $(pgrep -P "$tp"); do
        name=$(cat "/proc/$p/comm" 2>/dev/null) || continue
        case "$name" in
          ddmr-netem|ddmr-operator|ddmr-robot) ;;
          *) continue ;;
        esac
        mem=$(awk '/^VmRSS:/ { r = $2 } /^RssAnon:/ { a = $2 } END { if (r != "") print r, a }' \
          "/proc/$p/status" 2>/dev/null)
        [ -n "$mem" ] && echo "$(awk -v a="$t0" -v b="$now" 'BEGIN { printf "%.2f", b - a }') $name $p $mem" \
          >> "$out.rss"
      done
    done
    sleep 2
  done
  wait "$pid"
  launch_rc=$?
  launch_wall=$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.2f", b - a }')
  if [ "$launch_rc" -ne 0 ]; then
    echo "  launch.sh exited with $launch_rc after $launch_wall s; its output:"
    sed 's/^/    /' "$out.launch" | tail -n 20
  fi
}

# field FILE.json KEY: the value at the dotted KEY (empty if there is none).
field() { "$py" "$tools" json "$1" "$2" 2> /dev/null; }

# checks NAME OUT DURATION WINDOW RSS_BOUND MAX_PENDING CLOCK: the soak's checks on one run.
checks() {
  local name="$1" out="$2" duration="$3" window="$4" bound="$5" max_pending="$6" clock="$7"
  local netem_report="$out/netem_summary.json" robot_report="$out/robot_summary.json" summary="$out/summary.json"
  local rows expected sent tel up lo acc rej upd
  expected=$(awk -v d="$duration" 'BEGIN { printf "%d", d * 1000 }')  # record and sensor rates 1 kHz
  echo "  --- $name: what the processes printed"
  grep -vE '^\s*$' "$out.launch" | sed 's/^/  /'

  # Memory.
  sent=$(field "$robot_report" heading_samples_sent)
  echo "  --- $name: memory (VmRSS every 2 s, $(wc -l < "$out.rss") samples)"
  check "$name: no memory growth after warm-up (VmRSS at the end - at 20 % < $bound MiB, each process)" \
    tool rss_growth "$out.rss" 0.2 "$bound" "${sent:-$expected}"

  # Tracking error, window by window.
  echo "  --- $name: tracking error per ${window} s"
  rows=$(($(wc -l < "$out/run.csv") - 1))
  if [ "$clock" = lockstep ]; then
    check "$name: run.csv has duration x 1 kHz rows ($rows of $expected)" test "$rows" -eq "$expected"
  else
    check "$name: run.csv has ~duration x 1 kHz rows ($rows of $expected, >= 99 %)" \
      test "$rows" -ge $((expected * 99 / 100)) -a "$rows" -le "$expected"
  fi
  check "$name: run.csv is complete" tool complete "$out/run.csv"
  if [ "$clock" = lockstep ]; then
    check "$name: max |y2 - y_m| < $err_bound rad in every ${window} s, last window <= ${drift_ratio}x the second (no drift)" \
      tool window_max "$out/run.csv" "$window" "$err_bound" "$drift_ratio"
    check "$name: at rest (>= ${settle} s after a step of r) max |y2 - y_m| < $settled_bound rad in every ${window} s, last <= ${drift_ratio}x the second" \
      tool settled_max "$out/run.csv" "$window" "$settle" "$settled_bound" "$drift_ratio"
  else
    # In real time a stall of the loaded machine right after a step of r makes commands
    # late for tens of ms, and the robot extrapolates over them: measured here 2e-6 to
    # 7e-5 rad with 5-12 ms hiccups, 2.5e-2 rad after one 120 ms stall, which the loop
    # then takes ~7 s to forget. So the per-window maxima (and their ratio) are printed
    # and only bounded; the drift is judged at rest, where a late command, constant by
    # then, is extrapolated exactly.
    check "$name: max |y2 - y_m| < $rt_err_bound rad in every ${window} s (bounded; $err_bound and ${drift_ratio}x are timing-dependent here, printed only)" \
      tool window_max "$out/run.csv" "$window" "$rt_err_bound" inf
    check "$name: at rest (>= ${settle} s after a step of r) max |y2 - y_m| < $settled_bound rad in every ${window} s (no drift)" \
      tool settled_max "$out/run.csv" "$window" "$settle" "$settled_bound"
  fi

  # Statistics.
  echo "  --- $name: statistics"
  check "$name: per link received = delivered + lost + late (+ pending, at most $max_pending)" \
    tool link_accounting "$netem_report" "$max_pending"
  for link in uplink loopback; do
    check "$name: $link loss rate within 5 binomial sigmas of $loss" tool binomial "$netem_report" "$link" "$loss" 5
  done
  check "$name: downlink (no loss configured) lost 0" test "$("$py" "$tools" netem_stat "$netem_report" downlink lost)" = 0
  check "$name: netem_samples.csv has one row per offer and the lost / late counts of the statistics" \
    tool fates "$out/netem_samples.csv" "$netem_report"
  check "$name: netem_stats.csv (the recorder) ends with the netem's final statistics" \
    tool recorded_stats "$out/netem_stats.csv" "$netem_report"
  up=$("$py" "$tools" netem_stat "$netem_report" uplink received)
  lo=$("$py" "$tools" netem_stat "$netem_report" loopback received)
  echo "  robot sent $sent heading samples; uplink received $up, loop-back received $lo"
  check "$name: the robot's heading samples sent = uplink received = loop-back received = $expected" \
    test "${sent:-x}" = "${up:-y}" -a "${sent:-x}" = "${lo:-z}" -a "${sent:-x}" = "$expected"
  upd=$("$py" "$tools" netem_stat "$netem_report" uplink delivered)
  acc=$(field "$summary" operator.uplink_screen.accepted)
  rej=$(field "$summary" operator.uplink_screen.rejected)
  echo "  operator: uplink headings accepted $acc, rejected $rej; uplink delivered $upd"
  check "$name: the operator took every heading the uplink delivered ($acc accepted + $rej rejected = $upd)" \
    test "$((${acc:-0} + ${rej:-0}))" = "${upd:-x}"
  check "$name: the operator rejected no uplink heading" test "${rej:-x}" = 0
  tel=$(field "$robot_report" telemetry_rows)
  local recorded csvrows
  recorded=$(field "$summary" robot_rows)
  csvrows=$(($(wc -l < "$out/robot.csv") - 1))
  echo "  robot telemetry: $tel sent, $recorded recorded (summary.json), $csvrows rows in robot.csv; expected $expected"
  check "$name: robot telemetry rows = duration x record rate (sent, summary.json, robot.csv)" \
    test "${tel:-x}" = "$expected" -a "${recorded:-x}" = "$expected" -a "$csvrows" = "$expected"
  local nonfinite
  nonfinite=$(field "$robot_report" non_finite_steps)
  check "$name: the robot had no non-finite step ($nonfinite)" test "${nonfinite:-x}" = 0
}

# 1. Lockstep: 600 s simulated.
scenario 600 lockstep "$tmp/soak-lockstep.yaml"
soak "$tmp/lockstep" "$tmp/soak-lockstep.yaml" lockstep 300
check "lockstep soak (600 s simulated): all three exit 0 (${launch_wall} s wall)" test "$launch_rc" -eq 0
[ "$launch_rc" -eq 0 ] && checks "lockstep" "$tmp/lockstep" 600 60 "$bound_lockstep" 0 lockstep

# 2. Real time: 45 s.
scenario 45 realtime "$tmp/soak-realtime.yaml"
soak "$tmp/realtime" "$tmp/soak-realtime.yaml" realtime 120
check "real-time soak (45 s): all three exit 0 (${launch_wall} s wall)" test "$launch_rc" -eq 0
[ "$launch_rc" -eq 0 ] && checks "real time" "$tmp/realtime" 45 15 "$bound_realtime" 0 realtime

finish
