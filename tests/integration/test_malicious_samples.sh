#!/usr/bin/env bash
# Broken samples on the consumer topics, in real time (the future and stale rules need a
# clock): the paper scenario for 4 s with tau split 0.295 up / 0.005 down, while
# ddmr-inject (tests/inject) writes, at run times 1.5 s and 2.5 s, NaN, +-Inf and 1e308
# values, stamps 1000 s ahead and 100 s behind, exact duplicates of a legit sample and
# samples of another robot id onto ddmr/heading/loopback and ddmr/command/downlink (the
# robot) and ddmr/heading/uplink (the operator); tests/inject/main.cpp says how each stamp
# is chosen so that it meets exactly its rule. Each screen must count exactly what was
# injected, by reason; the other robot's samples must be ignored and counted; the loop
# must track as in a clean run; the rejections must be in events.csv. A control run
# without injection rejects nothing.
#   tests/integration/test_malicious_samples.sh BUILD_DIR DOMAIN_ID
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

inject="$build/tests/inject/ddmr-inject"
[ -x "$inject" ] || { echo "missing executable $inject (build first)"; echo "0 passed, 1 failed"; exit 1; }

# The three model-based holds (docs/holds.md), as the main job: on this kind of host the
# operator or the netem stalls past tau_down = 5 ms in most runs (2-72 commands late at the
# netem), and with the polynomial command hold a stall across the step of r at 0.5 s cost
# up to 0.04 rad, which has nothing to do with the screens. The model downlink bridges
# such a burst exactly (ddmr-sim: a 30 ms downlink outage at the step, 0.093 rad
# polynomial, 2.7e-6 model). A stall of the netem also releases loop-back and uplink
# headings after their gate, which the polynomial heading holds extrapolate over: with
# the model downlink alone, one run with a 29 ms stall gave 2.2e-3 rad; a netem stopped
# for 30 ms 16 times in a run (SIGSTOP) gives 1.9e-5 rad with it and 1.476e-6 (a run
# without stalls) with all three. So the bound below measures what the injection does.
rt=(--duration 4 --set links.tau_up=0.295 --set links.tau_down=0.005 "${model_holds[@]}")
rounds=(1.5 2.5)
# Per round and topic.
declare -A per_round=([nan]=3 [inf]=4 [huge]=2 [future]=2 [past]=3 [duplicate]=3 [wrong-id]=2)
kinds=(nan inf huge future past duplicate wrong-id)
topics=(loopback downlink uplink)
num='[0-9]+'
fields="rejected, non-finite, out of range, future, stale, duplicate"

# screen FILE.json KEY: "REJECTED NON_FINITE OUT_OF_RANGE FUTURE STALE DUPLICATE" of the
# screen at KEY (empty if there is none).
screen() {
  "$py" "$tools" json "$1" "$2.rejected" "$2.non_finite" "$2.out_of_range" "$2.future" "$2.stale" "$2.duplicate" \
    2> /dev/null
}
# The three screens: FILE (in a run's folder) and KEY.
robot_loopback=(robot_summary.json loopback_screen)
robot_commands=(robot_summary.json downlink_screen)
operator_uplink=(summary.json operator.uplink_screen)

# conditions NAME OUT: how loaded the machine was during a run (a loaded machine delays
# commands past their hold, and the robot then extrapolates over them), to read a failure by.
conditions() {
  local l late=() who missed=()
  for l in uplink loopback downlink; do late+=("$("$py" "$tools" netem_stat "$2/netem_summary.json" "$l" late 2>/dev/null)"); done
  for who in operator robot; do
    missed+=("$who missed $("$py" "$tools" json "$2/summary.json" "loop_timing.$who.missed" 2>/dev/null) of $("$py" "$tools" json "$2/summary.json" "loop_timing.$who.samples" 2>/dev/null)")
  done
  echo "  $1: netem late uplink/loopback/downlink ${late[0]:-?}/${late[1]:-?}/${late[2]:-?}; ${missed[0]}, ${missed[1]} deadlines"
}

# 1. Control: the same run without injection rejects and ignores nothing.
clean="$tmp/clean"
launch "$clean" "$paper" realtime "${rt[@]}" --timeout 40
check "control: all three exit 0 (${launch_wall} s wall for 4 s)" test "$launch_rc" -eq 0
for where in "${robot_loopback[*]}" "${robot_commands[*]}" "${operator_uplink[*]}"; do
  read -r file key <<< "$where"
  got=$(screen "$clean/$file" "$key")
  check "control: $file $key: $fields = ${got:-none}: rejects 0" test "${got:-x}" = "0 0 0 0 0 0"
done
check "control: no sample_rejected event in events.csv" bash -c "! grep -q sample_rejected '$clean/events.csv'"
err_clean=$("$py" "$tools" json "$clean/summary.json" max_abs_err_y2)
echo "  control: max |y2 - y_m| = $err_clean rad (summary.json)"
conditions control "$clean"

# 2. The same run with ddmr-inject alongside. It waits for the netem's link configuration
# and the robot's run start (transient-local) before it opens the data topics, so it never
# stands in for a peer the processes wait for; the short delay only lets them start first.
out="$tmp/inject"
mkdir -p "$out"
args=(--scenario "$paper" --domain "$domain" "${rt[@]}" --topic all --at "$(IFS=,; echo "${rounds[*]}")")
for k in "${kinds[@]}"; do args+=("--$k" "${per_round[$k]}"); done
(sleep 0.3; exec timeout --signal=TERM 40 "$inject" "${args[@]}") > "$out/inject.log" 2>&1 &
inject_pid=$!
started_pids+=("$inject_pid")
launch "$out" "$paper" realtime "${rt[@]}" --timeout 40
wait "$inject_pid"
inject_rc=$?
sed 's/^/  inject.log: /' "$out/inject.log"
check "injection: all three exit 0 (${launch_wall} s wall for 4 s)" test "$launch_rc" -eq 0
check "injection: ddmr-inject exits 0 (got $inject_rc)" test "$inject_rc" -eq 0

# What ddmr-inject says it wrote must be what was asked, on every topic.
declare -A injected
for t in "${topics[@]}"; do
  for k in "${kinds[@]}"; do
    injected[$t.$k]=$(sed -nE "s/^inject: $t $k ($num)\$/\1/p" "$out/inject.log")
    want=$((per_round[$k] * ${#rounds[@]}))
    check "ddmr-inject: $t $k ${injected[$t.$k]:-none} (asked $want)" test "${injected[$t.$k]:-x}" = "$want"
  done
done

# expected TOPIC: "REJECTED NON_FINITE OUT_OF_RANGE FUTURE STALE DUPLICATE" from what was injected.
expected() {
  local t="$1" nf range fut stale dup
  nf=$((${injected[$t.nan]:-0} + ${injected[$t.inf]:-0}))
  range=${injected[$t.huge]:-0} fut=${injected[$t.future]:-0} stale=${injected[$t.past]:-0}
  dup=${injected[$t.duplicate]:-0}
  echo "$((nf + range + fut + stale + dup)) $nf $range $fut $stale $dup"
}
got=$(screen "$out/${robot_loopback[0]}" "${robot_loopback[1]}")
check "robot loop-back headings: $fields = ${got:-none} (injected $(expected loopback))" \
  test "$got" = "$(expected loopback)"
got=$(screen "$out/${robot_commands[0]}" "${robot_commands[1]}")
check "robot commands: $fields = ${got:-none} (injected $(expected downlink))" test "$got" = "$(expected downlink)"
got=$(screen "$out/${operator_uplink[0]}" "${operator_uplink[1]}")
check "operator uplink headings: $fields = ${got:-none} (injected $(expected uplink))" \
  test "$got" = "$(expected uplink)"

# The other robot's samples: ignored, and counted.
got=$("$py" "$tools" json "$out/robot_summary.json" foreign_loopback_headings foreign_commands 2> /dev/null)
want="${injected[loopback.wrong-id]:-0} ${injected[downlink.wrong-id]:-0}"
check "robot: ignored loop-back headings and commands for other robot ids = ${got:-none} (injected $want)" \
  test "$got" = "$want"
got=$("$py" "$tools" json "$out/summary.json" operator.foreign_uplink_headings 2> /dev/null)
want="${injected[uplink.wrong-id]:-0}"
check "operator: ignored uplink headings for other robot ids = ${got:-none} (injected $want)" \
  test "$got" = "$want"

# The closed loop is unaffected.
err=$("$py" "$tools" json "$out/summary.json" max_abs_err_y2)
err_csv=$("$py" "$tools" max_abs "$out/run.csv" err_y2)  # err_y2 = y2 - y_m
echo "  measured: max |y2 - y_m| = $err rad (summary.json), $err_csv rad (run.csv); control $err_clean rad"
conditions injection "$out"
check "injection: max |y2 - y_m| = $err rad < 1e-4 rad (summary.json)" le "$err" 1e-4
check "injection: max |y2 - y_m| = $err_csv rad < 1e-4 rad (run.csv)" le "$err_csv" 1e-4
check "injection: no NaN or Inf anywhere in run.csv, robot.csv, operator.csv" \
  tool all_finite "$out/run.csv" "$out/robot.csv" "$out/operator.csv"
rows=$(($(wc -l < "$out/run.csv") - 1))
check "injection: run.csv has ~4000 rows ($rows)" test "$rows" -ge 3960 -a "$rows" -le 4000

# The rejections are reported as events (the first of each screen, then every 1000th).
grep sample_rejected "$out/events.csv" | sed 's/^/  events.csv: /'
check "events.csv: the robot's loop-back screen reported a rejected sample" \
  grep -qE '"robot",1,"sample_rejected","loop-back heading stamped' "$out/events.csv"
check "events.csv: the robot's command screen reported a rejected sample" \
  grep -qE '"robot",1,"sample_rejected","command stamped' "$out/events.csv"
check "events.csv: the operator's uplink screen reported a rejected sample" \
  grep -qE '"operator",1,"sample_rejected","uplink heading stamped' "$out/events.csv"

finish
