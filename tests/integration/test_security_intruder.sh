#!/usr/bin/env bash
# An outsider tries to steer the robot. ddmr-intruder (tests/intruder) forges commands
# and headings, each a genuine sample's copy stamped 1 us after it with a wrong value, on
# every command and heading topic of robot 1 (raw and delayed), during a real-time paper
# run (3 s, tau split 0.295 / 0.005):
#   1. plain DDS (the control: the test can fail): the forged samples reach the robot,
#      which reports them (unexpected_writer events) and is steered off the model;
#   2. secure (default level), the same intruder without credentials: no process ever
#      matches it, nothing reaches the loop, the run holds the plain bounds; beside it an
#      intruder with the observer's credentials (authenticated, read-only) is refused
#      every writer by DDS-Security;
#   3. robot 1's operator credentials cannot write robot 2's commands, and each identity
#      may make exactly the command and heading writers its grant names;
#   4. plain DDS, same-stamp copies of the operator's raw commands with wrong values: the
#      netem counts each as a duplicate offer and relays the operator's own command (a
#      second sample with a held stamp never replaces the first), so the loop tracks.
#   tests/integration/test_security_intruder.sh BUILD_DIR DOMAIN_ID
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

intruder="$build/tests/intruder/ddmr-intruder"
[ -x "$intruder" ] || { echo "missing executable $intruder (build first)"; echo "0 passed, 1 failed"; exit 1; }
creds="$tmp/credentials"
check "make-credentials.sh makes the credentials for robots 1 and 2" \
  "$root/deploy/security/make-credentials.sh" --out "$creds" --robots 1,2 --days 2
tau=(--set links.tau_up=0.295 --set links.tau_down=0.005)
rt=(--duration 3 "${tau[@]}" "${model_holds[@]}")
topics=(ddmr/command/raw ddmr/command/downlink ddmr/heading/raw ddmr/heading/loopback ddmr/heading/uplink)

# intrude LOG [options...]: ddmr-intruder in the background, started just before the
# processes; it forges until shortly before the run's end (6 s at most: start-up and the
# 3 s run), then waits for them to leave.
intrude() {
  local log="$1"
  shift
  timeout --kill-after=5 60 "$intruder" --scenario "$paper" --domain "$domain" --clock realtime "${tau[@]}" \
    --duration 6 --quiet "$@" > "$log" 2>&1 &
  started_pids+=("$!")
  intruder_pids+=("$!")
}

# 1. Plain DDS: the intruder steers the robot.
intruder_pids=()
intrude "$tmp/plain-intruder.log"
launch "$tmp/plain" "$paper" realtime "${rt[@]}" --timeout 60
wait "${intruder_pids[@]}"
sed 's/^/  plain: /' "$tmp/plain-intruder.log"
# unexpected FOLDER: what each process counted from unexpected writers (its summary file),
# "SAMPLES REFUSED" per stream: robot loop-back, robot commands, netem raw headings, netem
# raw commands, operator uplink.
unexpected() {
  local s
  for s in robot_summary.json:unexpected_loopback_headings robot_summary.json:unexpected_commands \
    netem_summary.json:unexpected_raw_headings netem_summary.json:unexpected_raw_commands \
    summary.json:operator.unexpected_uplink_headings; do
    "$py" "$tools" json "$1/${s%%:*}" "${s#*:}.samples" "${s#*:}.refused" 2> /dev/null || echo "none"
  done | paste -sd' ' -
}
echo "  plain: from unexpected writers (samples refused: robot loop-back, commands; netem headings, commands; operator): $(unexpected "$tmp/plain")"
forged=$("$py" "$tools" json "$tmp/plain/robot_summary.json" unexpected_commands.samples)
for t in "${topics[@]}"; do
  check "plain: the intruder's writer on $t matched a reader" \
    grep -qE "^intruder: $t: [1-9][0-9]* forged, at most [1-9][0-9]* reader\(s\) matched" "$tmp/plain-intruder.log"
done
check "plain: the robot got forged commands from the intruder ($forged)" test "${forged:-0}" -gt 100
check "plain: the robot reported them as unexpected_writer events" grep -q unexpected_writer "$tmp/plain/events.csv"
err=$("$py" "$tools" json "$tmp/plain/summary.json" max_abs_err_y2)
echo "  plain: max |y2 - y_m| = $err rad"
check "plain: the intruder steered the robot off the model (max |y2 - y_m| = $err rad >= 0.01)" le 0.01 "$err"

# 2. Secure: neither intruder gets anything in.
intruder_pids=()
intrude "$tmp/outsider.log"
intrude "$tmp/observer.log" --security "$creds/observer"
launch "$tmp/secure" "$paper" realtime "${rt[@]}" --timeout 60 --security "$creds"
wait "${intruder_pids[@]}"
check "secure: all three exit 0 (${launch_wall} s wall for 3 s)" test "$launch_rc" -eq 0
grep '^intruder:' "$tmp/outsider.log" | sed 's/^/  outsider: /'
grep '^intruder:' "$tmp/observer.log" | sed 's/^/  observer: /' 
for t in "${topics[@]}"; do
  check "secure: the outsider's writer on $t matched no reader" \
    grep -qE "^intruder: $t: [0-9]+ forged, at most 0 reader\(s\) matched" "$tmp/outsider.log"
  check "secure: the observer (read-only) was refused a writer on $t" \
    grep -qxF "intruder: $t: refused by DDS" "$tmp/observer.log"
done
check "secure: the outsider did forge (it was not idle)" \
  grep -qE '^intruder: ddmr/command/downlink: [1-9][0-9]* forged' "$tmp/outsider.log"
got=$(unexpected "$tmp/secure")
check "secure: robot, netem and operator got 0 samples from unexpected writers, and refuse them (got: $got)" \
  test "$got" = "0 true 0 true 0 true 0 true 0 true"
for key in loopback_screen downlink_screen; do
  got=$("$py" "$tools" json "$tmp/secure/robot_summary.json" "$key.accepted" "$key.rejected")
  check "secure: robot_summary.json $key: accepted, rejected = $got: rejects 0" \
    bash -c "[[ '$got' =~ ^[1-9][0-9]*\ 0$ ]]"
done
err=$("$py" "$tools" json "$tmp/secure/summary.json" max_abs_err_y2)
check "secure: the loop tracks its model (max |y2 - y_m| = $err rad < 1e-3)" le "$err" 1e-3

# 3. Robot 1's operator may not command robot 2: DDS-Security refuses its writers there.
"$intruder" --scenario "$paper" --domain "$domain" --clock realtime "${tau[@]}" --robot-id 2 --duration 0.2 --quiet \
  --security "$creds/operator-1" > "$tmp/cross.log" 2>&1
grep '^intruder:' "$tmp/cross.log" | sed 's/^/  operator-1 as robot 2: /' 
for t in ddmr/command/raw ddmr/command/downlink; do
  check "operator-1's credentials are refused a writer on robot 2's $t" \
    grep -qxF "intruder: $t: refused by DDS" "$tmp/cross.log"
done
# The grants, topic by topic: which of the five command and heading writers each identity
# may make in its own robot's partition (and robot 1's identity none in robot 2's).
# grants IDENTITY ROBOT_ID TOPIC...: exactly these TOPICs get a writer, the others are refused.
grants() {
  local who="$1" id="$2" t
  shift 2
  "$intruder" --scenario "$paper" --domain "$domain" --clock realtime "${tau[@]}" --robot-id "$id" --duration 0.2 \
    --quiet --security "$creds/$who" > "$tmp/grants-$who-$id.log" 2>&1
  for t in "${topics[@]}"; do
    if [[ " $* " == *" $t "* ]]; then
      check "grants: $who may write $t of robot $id" grep -qE "^intruder: $t: [0-9]+ forged" "$tmp/grants-$who-$id.log"
    else
      check "grants: $who may not write $t of robot $id" grep -qxF "intruder: $t: refused by DDS" "$tmp/grants-$who-$id.log"
    fi
  done
}
grants robot-1 1 ddmr/heading/raw
grants operator-1 1 ddmr/command/raw
grants netem 1 ddmr/command/downlink ddmr/heading/loopback ddmr/heading/uplink
grants robot-1 2
"$operator" --scenario "$paper" --domain "$domain" --clock realtime "${tau[@]}" --robot-id 2 --security "$creds/operator-1" \
  --output "$tmp/cross-operator" --quiet > "$tmp/cross-operator.log" 2>&1
rc=$?
sed 's/^/  ddmr-operator --robot-id 2 with operator-1: /' "$tmp/cross-operator.log" | tail -n 2
check "ddmr-operator with operator-1's credentials for robot 2 exits 1 (got $rc)" test "$rc" -eq 1
check "... saying DDS-Security did not grant it" grep -q "DDS-Security" "$tmp/cross-operator.log"

# 4. Same-stamp copies on the raw command topic (plain DDS): duplicates, not replacements.
intruder_pids=()
intrude "$tmp/dup-intruder.log" --duplicate-raw-commands
launch "$tmp/dup" "$paper" realtime "${rt[@]}" --timeout 60
wait "${intruder_pids[@]}"
check "duplicates: all three exit 0" test "$launch_rc" -eq 0
copies=$(sed -nE 's/^intruder: ddmr\/command\/raw: ([0-9]+) forged.*/\1/p' "$tmp/dup-intruder.log")
dups=$("$py" -c "
import csv, sys
rows = csv.DictReader(open(sys.argv[1]))
print(sum(1 for r in rows if float(r['link']) == 2 and float(r['fate']) == 3))" "$tmp/dup/netem_samples.csv")
echo "  duplicates: the intruder wrote ${copies:-?} same-stamp raw commands; the netem counted $dups duplicate offers"
check "duplicates: the intruder wrote same-stamp copies (${copies:-0})" test "${copies:-0}" -gt 100
check "duplicates: the netem counted (nearly) each as a duplicate offer ($dups >= 90 % of ${copies:-0})" \
  test "$((dups * 10))" -ge "$((${copies:-0} * 9))"
err=$("$py" "$tools" json "$tmp/dup/summary.json" max_abs_err_y2)
check "duplicates: the robot got the operator's commands, not the copies (max |y2 - y_m| = $err rad < 1e-3)" \
  le "$err" 1e-3
finish
