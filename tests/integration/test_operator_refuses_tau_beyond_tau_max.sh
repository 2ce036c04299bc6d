#!/usr/bin/env bash
# The operator refuses a delay it cannot stabilise (tau = 0.55 s >= tau_max = 0.5 s):
# it exits 2 naming tau_max, the launch fails, and no process outlives the launch's
# timeout. It checks its own scenario at once, and the netem's delay again when it
# answers. With --force it engages and the run completes.
#   tests/integration/test_operator_refuses_tau_beyond_tau_max.sh BUILD_DIR DOMAIN_ID
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

timeout_s=40  # launch.sh --timeout: each process is killed after this long
launch "$tmp/refused" "$paper" lockstep --set links.tau_up=0.55 --timeout $timeout_s
out="$tmp/refused"
check "tau 0.55: the launch fails (status $launch_rc)" test "$launch_rc" -ne 0
operator_status=$(sed -n 's/^launch.sh: operator exited with status \([0-9]*\);.*/\1/p' "$out.launch")
check "tau 0.55: the operator exits with status 2 (got ${operator_status:-0})" test "${operator_status:-0}" = 2
check "tau 0.55: the operator's message names tau_max" grep -q 'tau_max' "$out/logs/operator.log"
check "tau 0.55: ... on one line that also names the delay and --force" \
  grep -q "configuration error: links: the scenario's delay .*0\.55 s is not below tau_max = 0\.4999999908642113 s.*--force" \
  "$out/logs/operator.log"
sed 's/^/  operator.log: /' "$out/logs/operator.log"
check "tau 0.55: the operator never engaged (no run.csv, no summary.json)" \
  test ! -e "$out/run.csv" -a ! -e "$out/summary.json"
# launch.sh waits for all three; each runs under `timeout $timeout_s`. Ending well
# before it means the robot and the netem gave up by themselves (discovery timeout).
check "tau 0.55: all three ended within the timeout (${launch_wall} s < $timeout_s s)" \
  awk -v w="$launch_wall" -v t="$timeout_s" 'BEGIN { exit !(w + 0 < t - 5) }'
check "tau 0.55: no process was stopped by the launch's timeout (no status 124 or 137)" \
  bash -c "! grep -qE 'exited with status (124|137)' '$out.launch'"
no_process_left() { ! pgrep -f -- "--output $1( |\$)" > /dev/null; }  # pgrep never lists itself
check "tau 0.55: no process of this run is left" no_process_left "$out"

# Its own tau is fine, the netem's is not: refused once the netem answers, naming the netem.
"$netem" --scenario "$paper" --domain "$domain" --clock lockstep --output "$tmp/netem_only" --quiet \
  --set links.tau_up=0.55 --set run.discovery_timeout=5 > "$tmp/netem_only.log" 2>&1 &
netem_pid=$!
started_pids+=("$netem_pid")
"$operator" --scenario "$paper" --domain "$domain" --clock lockstep --output "$tmp/netem_only" --quiet \
  --set run.discovery_timeout=20 > "$tmp/operator_only.log" 2>&1
operator_rc=$?
check "netem tau 0.55, operator tau 0.3: the operator exits 2 (got $operator_rc)" test "$operator_rc" -eq 2
check "... naming the netem's delay and tau_max on one line" \
  grep -q "configuration error: links: the netem's delay tau = tau_up + tau_down = 0\.55 s is not below tau_max" \
  "$tmp/operator_only.log"
sed 's/^/  operator: /' "$tmp/operator_only.log"
kill -TERM "$netem_pid" 2>/dev/null
wait "$netem_pid"

# --force: engage anyway; the unstable mode is hidden from r, so the 4 s run completes.
launch "$tmp/forced" "$paper" lockstep --set links.tau_up=0.55 --force --timeout 60
check "tau 0.55 --force: the run completes, all three exit 0 (${launch_wall} s)" test "$launch_rc" -eq 0
check "tau 0.55 --force: run.csv has 4000 rows" test "$(($(wc -l < "$tmp/forced/run.csv") - 1))" -eq 4000
tau=$("$py" "$tools" json "$tmp/forced/summary.json" tau)
check "tau 0.55 --force: the summary records tau = $tau s" \
  awk -v t="$tau" 'BEGIN { exit !(t != "" && t > 0.549999 && t < 0.550001) }'

finish
