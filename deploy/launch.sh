#!/usr/bin/env bash
# Launches the three processes locally on one scenario and waits for them:
#   netem (the emulated network), operator (outer layer + recorder), robot (plant + on-board layers)
#
#   deploy/launch.sh --scenario FILE [--output DIR] [--domain N] [--clock realtime|lockstep]
#                    [--set KEY=VALUE ...] [--force] [--record-all] [--timeout SECONDS]
#                    [--security CREDENTIALS_DIR [--security-level auth|sign|encrypt]]
#                    [--rt-priority N] [--spin-us US] [--loop-boost N] [--no-mlock]   (docs/realtime.md)
#
# Every option but --timeout goes to all three processes (--force and --record-all to the
# operator only). --security: DDS-Security with the credentials that
# deploy/security/make-credentials.sh wrote into CREDENTIALS_DIR; each process gets its
# own folder of it (netem, operator-K, robot-K for the scenario's robot_id K).
# Logs: OUTPUT/logs/{netem,operator,robot}.log. SIGINT/SIGTERM stop all three cleanly.
# --timeout bounds each process: SIGTERM at the bound, SIGKILL 10 s later if it is still there.
# Exit status: 0 when all three exit 0; otherwise the first non-zero status.
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${DDMR_BUILD_DIR:-$root/build}"

scenario="" output="" timeout=600 credentials="" robot_id=""
common=() operator_only=()
while [ $# -gt 0 ]; do
  case "$1" in
    --scenario) scenario="$2"; common+=("$1" "$2"); shift 2 ;;
    --output) output="$2"; common+=("$1" "$2"); shift 2 ;;
    --domain|--clock|--set|--duration|--dds-profiles|--security-level|--rt-priority|--spin-us|--loop-boost) common+=("$1" "$2"); shift 2 ;;
    --robot-id) robot_id="$2"; common+=("$1" "$2"); shift 2 ;;
    --security) credentials="$2"; shift 2 ;;
    --quiet|--no-mlock) common+=("$1"); shift ;;
    --force|--record-all) operator_only+=("$1"); shift ;;
    --timeout) timeout="$2"; shift 2 ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    *) echo "launch.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[ -n "$scenario" ] || { echo "launch.sh: --scenario is required" >&2; exit 2; }
if [ -z "$output" ]; then
  output="$("$build/tools/sim/ddmr-sim" --scenario "$scenario" --print-scenario 2>/dev/null | sed -n 's/^output: //p')"
  [ -n "$output" ] || output="out/run"
  common+=(--output "$output")
fi
mkdir -p "$output/logs"

# Each process's own credentials folder (secure mode), or nothing.
netem_security=() operator_security=() robot_security=()
if [ -n "$credentials" ]; then
  if [ -z "$robot_id" ]; then
    robot_id="$("$build/tools/sim/ddmr-sim" --scenario "$scenario" --print-scenario 2>/dev/null |
      sed -n 's/^ *robot_id: //p' | head -n 1)"
  fi
  [ -n "$robot_id" ] || { echo "launch.sh: cannot tell the scenario's robot_id (give --robot-id)" >&2; exit 2; }
  netem_security=(--security "$credentials/netem")
  operator_security=(--security "$credentials/operator-$robot_id")
  robot_security=(--security "$credentials/robot-$robot_id")
fi

pids=()
stop_all() { for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; done; }
trap 'stop_all' INT TERM

# The netem first: it publishes the link configuration the others adopt.
timeout --signal=TERM --kill-after=10 "$timeout" "$build/netem/ddmr-netem" "${common[@]}" "${netem_security[@]}" > "$output/logs/netem.log" 2>&1 &
pids+=($!)
timeout --signal=TERM --kill-after=10 "$timeout" "$build/operator/ddmr-operator" "${common[@]}" "${operator_only[@]}" "${operator_security[@]}" \
  > "$output/logs/operator.log" 2>&1 &
pids+=($!)
timeout --signal=TERM --kill-after=10 "$timeout" "$build/robot/ddmr-robot" "${common[@]}" "${robot_security[@]}" > "$output/logs/robot.log" 2>&1 &
pids+=($!)

# The first process to fail decides the status; the others are stopped then, rather
# than left to wait out their discovery timeout.
status=0
names=(netem operator robot)
declare -A live=([${pids[0]}]=0 [${pids[1]}]=1 [${pids[2]}]=2)
while [ ${#live[@]} -gt 0 ]; do
  wait -n -p done_pid "${!live[@]}"
  rc=$?
  i=${live[$done_pid]}
  unset "live[$done_pid]"
  if [ $rc -ne 0 ] && [ $status -eq 0 ]; then
    status=$rc
    echo "launch.sh: ${names[$i]} exited with status $rc; its log ($output/logs/${names[$i]}.log) ends with:" >&2
    tail -n 5 "$output/logs/${names[$i]}.log" >&2
    stop_all
  fi
done
cat "$output/logs/operator.log" "$output/logs/netem.log" | grep -v '^\[' || true
grep -h '^robot:' "$output/logs/robot.log" || true
exit $status
