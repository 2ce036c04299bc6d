#!/usr/bin/env bash
# Several robots in one domain (issue: deployment): one netem serves four robots, each
# with its own tau, impairment seed and command schedule, and each robot has its own
# operator. In lockstep every robot's run.csv must equal ddmr-sim's for that robot's
# scenario alone (byte for byte): any cross-talk between robots (a sample, a marker, a command or
# a link configuration of another robot) would show there. Every topic is keyed by
# robot_id, and each robot's traffic has its own DDS partition: no robot, operator or
# netem link may even see a sample of another robot. (Real time with four robots needs
# more than this machine's 2 cores: nine processes at ~0.25 core each;
# bench/netem_robots.sh measures the netem.)
#   tests/integration/test_four_robots.sh BUILD_DIR DOMAIN_ID
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

# scenario K CLOCK FILE: paper.yaml as robot K, tau = 0.1 K (0.005 s of it down in real time),
# r stepping to 1 + 0.1 K at 0.25 K s, w1 to 0.5 + 0.05 K, jitter on the uplink.
scenario() {
  local k="$1" clock="$2" file="$3" down=0.0 up
  [ "$clock" = realtime ] && down=0.005
  up=$(awk -v k="$k" -v d="$down" 'BEGIN { printf "%.3f", 0.1 * k - d }')
  {
    sed -e '/^links:/,/^rates:/{/^rates:/!d}' -e '/^commands:/,/^disturbance:/{/^disturbance:/!d}' \
        -e '/^duration:/d' -e '/^output:/d' -e '/^name:/d' "$paper"
    echo "name: robot$k"
    echo "links:"
    echo "  tau_up: $up"
    echo "  tau_down: $down"
    echo "  seed: $((10 + k))"
    echo "  uplink: {delay: 0.03, jitter: 0.02, loss_model: bernoulli, loss: 0.01}"
    echo "commands:"
    echo "  linear_velocity: [{at: 0.0, value: 0.5}, {at: $(awk -v k="$k" 'BEGIN { print 0.25 * k }'), value: $(awk -v k="$k" 'BEGIN { print 0.5 + 0.05 * k }')}]"
    echo "  heading: [{at: 0.0, value: 1.0}, {at: $(awk -v k="$k" 'BEGIN { print 0.25 * k }'), value: $(awk -v k="$k" 'BEGIN { print 1 + 0.1 * k }')}]"
    echo "run: {clock: $clock, robot_id: $k, domain_id: $domain}"
    echo "duration: 3.0"
    echo "output: $tmp/$clock/robot$k"
  } > "$file"
}

for clock in lockstep; do
  mkdir -p "$tmp/$clock"
  serve=()
  for k in 1 2 3 4; do
    scenario "$k" "$clock" "$tmp/$clock/robot$k.yaml"
    [ "$k" -gt 1 ] && serve+=(--serve "$tmp/$clock/robot$k.yaml")
  done
  t0=$(date +%s.%N)
  "$netem" --scenario "$tmp/$clock/robot1.yaml" "${serve[@]}" --quiet > "$tmp/$clock/netem.log" 2>&1 &
  netem_pid=$!
  started_pids+=("$netem_pid")
  pids=()
  for k in 1 2 3 4; do
    "$operator" --scenario "$tmp/$clock/robot$k.yaml" --quiet > "$tmp/$clock/operator$k.log" 2>&1 &
    pids+=($!)
    "$robot" --scenario "$tmp/$clock/robot$k.yaml" --quiet > "$tmp/$clock/robot$k.log" 2>&1 &
    pids+=($!)
  done
  started_pids+=("${pids[@]}")
  rcs=""
  for p in "$netem_pid" "${pids[@]}"; do
    wait "$p"
    rcs="$rcs $?"
  done
  wall=$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }')
  check "$clock: the netem, 4 operators and 4 robots exit 0 (got$rcs; ${wall} s)" test "$(echo $rcs | tr -d ' 0')" = ""
  [ "$(echo $rcs | tr -d ' 0')" = "" ] || tail -n 3 "$tmp/$clock"/*.log
  for k in 1 2 3 4; do
    out="$tmp/$clock/robot$k"
    netem_json() { "$py" "$tools" json "$out/netem_summary.json" "$@"; }
    robot_json() { "$py" "$tools" json "$out/robot_summary.json" "$@"; }
    echo "  robot $k's netem_summary.json: uplink received $(netem_json uplink.received), delivered $(netem_json uplink.delivered), lost $(netem_json uplink.lost)"
    simulate "$tmp/$clock/sim$k" "$tmp/$clock/robot$k.yaml"
    check "lockstep robot $k: run.csv is byte-identical to ddmr-sim's for its own scenario" \
      cmp "$out/run.csv" "$tmp/$clock/sim$k/run.csv"
    check "$clock robot $k: its netem statistics (in its folder) are its own: robot_id $(netem_json robot_id), 3000 headings" \
      test "$(netem_json robot_id uplink.received)" = "$k 3000"
    check "$clock robot $k: DDS lost none of its loop-back headings and commands ($(robot_json dds.samples_lost))" \
      test "$(robot_json dds.samples_lost)" = 0
    check "$clock robot $k: saw no loop-back heading or command of another robot (its partition)" \
      test "$(robot_json foreign_loopback_headings foreign_commands)" = "0 0"
    check "$clock operator $k: saw no uplink heading of another robot (its partition)" \
      test "$("$py" "$tools" json "$out/summary.json" operator.foreign_uplink_headings)" = 0
    check "$clock robot $k: the netem saw no sample in a robot's partition that names another robot" \
      test "$(netem_json foreign_samples)" = 0
  done
done

finish
