#!/usr/bin/env bash
# DDS-Security end to end: the paper scenario in real time, 3 s, tau split 0.295 up /
# 0.005 down, with credentials made by deploy/security/make-credentials.sh, at each
# protection level (auth, sign, encrypt). Each run must hold the plain real-time bounds
# (test_realtime_smoke.sh: all three exit 0, max |y2 - y_m| < 1e-3 rad) and see no
# writer other than the expected one on any command or heading stream; an intruder without
# credentials (tests/intruder) forging on every command and heading topic meanwhile must
# match no reader at any level.
#   tests/integration/test_security_levels.sh BUILD_DIR DOMAIN_ID
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

creds="$tmp/credentials"
check "make-credentials.sh makes the credentials" "$root/deploy/security/make-credentials.sh" --out "$creds" --days 2
intruder="$build/tests/intruder/ddmr-intruder"
tau=(--set links.tau_up=0.295 --set links.tau_down=0.005)
rt=(--duration 3 "${tau[@]}" "${model_holds[@]}" --timeout 60)
for level in auth sign encrypt; do
  out="$tmp/$level"
  timeout --kill-after=5 60 "$intruder" --scenario "$paper" --domain "$domain" --clock realtime "${tau[@]}" \
    --duration 6 --quiet > "$tmp/$level-intruder.log" 2>&1 &
  outsider=$!
  started_pids+=("$outsider")
  launch "$out" "$paper" realtime "${rt[@]}" --security "$creds" --security-level "$level"
  wait "$outsider"
  check "$level: the outsider forged on all five topics and matched no reader" \
    test "$(grep -cE '^intruder: [a-z/_]+: [1-9][0-9]* forged, at most 0 reader' "$tmp/$level-intruder.log")" -eq 5
  check "$level: all three exit 0 (${launch_wall} s wall for 3 s)" test "$launch_rc" -eq 0
  err=$("$py" "$tools" json "$out/summary.json" max_abs_err_y2)
  echo "  $level: max |y2 - y_m| = $err rad; netem downlink received, delivered, lost, late:" \
    "$("$py" "$tools" json "$out/netem_summary.json" downlink.received downlink.delivered downlink.lost downlink.late)"
  check "$level: max |y2 - y_m| = $err rad < 1e-3 rad" le "$err" 1e-3
  got=$("$py" "$tools" json "$out/robot_summary.json" unexpected_loopback_headings.samples unexpected_commands.samples \
    unexpected_commands.refused)
  check "$level: the robot got no sample from an unexpected writer, and refuses them (samples, samples, refused: $got)" \
    test "$got" = "0 0 true"
  got=$("$py" "$tools" json "$out/netem_summary.json" unexpected_raw_headings.samples unexpected_raw_commands.samples \
    unexpected_raw_commands.refused)
  check "$level: the netem got no sample from an unexpected writer, and refuses them (samples, samples, refused: $got)" \
    test "$got" = "0 0 true"
done
finish
