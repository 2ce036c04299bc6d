#!/usr/bin/env bash
# What an eavesdropper on the network sees. The three processes run in a network
# namespace of this test's own (its loopback carries all their traffic and nothing
# else), tcpdump captures every UDP datagram there, and the test looks in the capture
# for the exact bytes (IEEE-754 double, little-endian as CDR puts it on the wire) of
# heading values the robot measured (heading_raw.csv, --record-all):
#   plain DDS: they are there;   --security-level encrypt: none of them is.
# Exits 77 (skipped) where it cannot make a namespace or has no tcpdump.
#   tests/integration/test_security_capture.sh BUILD_DIR DOMAIN_ID
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

if ! why=$(netns_possible); then echo "SKIP: $why"; exit 77; fi
command -v tcpdump > /dev/null || { echo "SKIP: needs tcpdump (deploy/install-deps.sh installs it)"; exit 77; }

creds="$tmp/credentials"
check "make-credentials.sh makes the credentials" "$root/deploy/security/make-credentials.sh" --out "$creds" --days 2
ns="ddmr$$-cap"
ip netns add "$ns"
made_netns+=("$ns")
ip -n "$ns" link set lo up

# capture NAME [launch.sh options...]: a 2 s real-time paper run inside the namespace,
# recorded in full, with tcpdump on its loopback; the capture is $tmp/NAME.pcap.
capture() {
  local name="$1"
  shift
  ip netns exec "$ns" tcpdump -i lo -U -w "$tmp/$name.pcap" udp > "$tmp/$name.tcpdump" 2>&1 &
  local dump=$!
  started_pids+=("$dump")
  sleep 1  # tcpdump is listening
  ip netns exec "$ns" "$launch" --scenario "$paper" --output "$tmp/$name" --domain "$domain" --clock realtime \
    --duration 2 --set links.tau_up=0.295 --set links.tau_down=0.005 --timeout 60 --quiet --record-all "$@" \
    > "$tmp/$name.launch" 2>&1
  launch_rc=$?
  kill -INT "$dump"
  wait "$dump"
  echo "  $name: launch.sh exit $launch_rc; $(tail -n 1 "$tmp/$name.tcpdump")"
}

# found NAME: how many of 50 heading values from the run's heading_raw.csv (t >= 1 s,
# where the heading moves, so each value is distinctive) appear byte for byte in NAME.pcap.
found() {
  "$py" - "$tmp/$1/heading_raw.csv" "$tmp/$1.pcap" <<'PY'
import csv, struct, sys
rows = list(csv.DictReader(open(sys.argv[1])))
phis = [float(r["phi"]) for r in rows if float(r["time"]) >= 1.0][:50]
blob = open(sys.argv[2], "rb").read()
print(sum(struct.pack("<d", p) in blob for p in phis), "of", len(phis))
PY
}

capture plain
check "plain: the run exits 0" test "$launch_rc" -eq 0
plain=$(found plain)
echo "  plain: heading values found in the capture: $plain"
check "plain: the capture holds the heading values in clear ($plain)" bash -c "[[ '$plain' =~ ^[1-9][0-9]*\ of\ 50$ ]]"

capture encrypt --security "$creds" --security-level encrypt
check "encrypt: the run exits 0" test "$launch_rc" -eq 0
check "encrypt: the capture is not empty" test "$(stat -c %s "$tmp/encrypt.pcap")" -gt 100000
enc=$(found encrypt)
echo "  encrypt: heading values found in the capture: $enc"
check "encrypt: none of the heading values is in the capture ($enc)" test "$enc" = "0 of 50"
finish
