#!/usr/bin/env bash
# Bad credentials are refused at start, before any DDS entity is made: exit 2 with one
# line naming the file and the reason (each process checks its own; the robot stands for
# all three, which share the check). Also: a protection level without credentials, and
# a folder that does not exist.
#   tests/integration/test_security_refusals.sh BUILD_DIR DOMAIN_ID
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

make="$root/deploy/security/make-credentials.sh"
creds="$tmp/credentials"
other="$tmp/other-ca"
check "make-credentials.sh makes the credentials (robots 1, 2)" "$make" --out "$creds" --robots 1,2 --days 2
check "make-credentials.sh makes a second set with CAs of its own" "$make" --out "$other" --days 2
check "make-credentials.sh refuses to overwrite without --reissue or --force" bash -c "! '$make' --out '$creds' 2>/dev/null"

# refused NAME FILE_PATTERN REASON_PATTERN [robot options...]: the robot exits 2 with one
# line "robot: configuration error: --security: <file>: <reason>".
refused() {
  local name="$1" file="$2" reason="$3"
  shift 3
  timeout 20 "$robot" --scenario "$paper" --domain "$domain" --clock lockstep --duration 1 --quiet \
    --output "$tmp/out-$name" "$@" > "$tmp/$name.log" 2>&1
  local rc=$?
  echo "  $name: exit $rc: $(head -c 300 "$tmp/$name.log")"
  check "$name: exit 2 (got $rc)" test "$rc" -eq 2
  check "$name: one line" test "$(wc -l < "$tmp/$name.log")" -eq 1
  check "$name: names $file and says '$reason'" grep -qE "^robot: configuration error: --security: [^ ]*$file: .*$reason" \
    "$tmp/$name.log"
  check "$name: no DDS output (nothing was made)" bash -c "! grep -qiE 'RTPS|DOMAIN_PARTICIPANT|SECURITY Error' '$tmp/$name.log'"
}

# A copy of robot-1's folder with one file changed by the command that follows.
variant() {
  rm -rf "$tmp/v"
  cp -r "$creds/robot-1" "$tmp/v"
}

variant; rm "$tmp/v/key.pem"
refused missing_key "key.pem" "(no such file|cannot|missing|not found)" --security "$tmp/v"

variant; cp "$creds/robot-2/key.pem" "$tmp/v/key.pem"
refused foreign_key "key.pem" "(match|not the key)" --security "$tmp/v"

variant; sed -i 's|<topic>ddmr/heading/loopback</topic>|<topic>ddmr/*</topic>|' "$tmp/v/permissions.p7s"
refused tampered_permissions "permissions.p7s" "(signature|tamper|verif)" --security "$tmp/v"

variant; cp "$other/robot-1/permissions.p7s" "$tmp/v/permissions.p7s"
refused permissions_of_another_ca "permissions.p7s" "(signature|signed|verif|CA)" --security "$tmp/v"

variant; cp "$other/robot-1/cert.pem" "$tmp/v/cert.pem"
refused certificate_of_another_ca "cert.pem" "(issued|signed|CA|verif)" --security "$tmp/v"

variant; cp "$creds/robot-2/permissions.p7s" "$tmp/v/permissions.p7s"
refused permissions_of_another_identity "permissions.p7s" "(subject|grant)" --security "$tmp/v"

variant; echo "not a certificate" > "$tmp/v/identity_ca.pem"
refused garbage_ca "identity_ca.pem" "(PEM|certificate)" --security "$tmp/v"

# No credentials at all for a level; a folder that is not there.
timeout 20 "$robot" --scenario "$paper" --domain "$domain" --clock lockstep --security-level encrypt --duration 1 > "$tmp/level.log" 2>&1
rc=$?
echo "  level alone: exit $rc: $(cat "$tmp/level.log")"
check "--security-level without --security: exit 2 (got $rc)" test "$rc" -eq 2
check "--security-level without --security: says credentials are needed" grep -q "needs credentials" "$tmp/level.log"
timeout 20 "$robot" --scenario "$paper" --domain "$domain" --clock lockstep --security "$tmp/nowhere" --duration 1 > "$tmp/dir.log" 2>&1
rc=$?
echo "  no folder: exit $rc: $(cat "$tmp/dir.log")"
check "--security NOWHERE: exit 2 (got $rc)" test "$rc" -eq 2
check "--security NOWHERE: names the folder" grep -q "nowhere' is not a folder" "$tmp/dir.log"
timeout 20 "$robot" --scenario "$paper" --domain "$domain" --clock lockstep --security "$creds/robot-1" --security-level everything \
  --duration 1 > "$tmp/badlevel.log" 2>&1
rc=$?
check "--security-level everything: exit 2 (got $rc)" test "$rc" -eq 2
check "--security-level everything: lists the levels" grep -q "must be auth, sign or encrypt" "$tmp/badlevel.log"
finish
