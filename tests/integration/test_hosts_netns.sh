#!/usr/bin/env bash
# Several hosts (issue: deployment): robot, netem and operator each in its own network
# namespace, joined by veth pairs on a bridge (in a namespace of its own), so that each
# sees only its eth0 and lo: traffic goes over UDP between addresses the test created,
# as between hosts. Shared memory cannot be used (profile ddmr_udp_only).
#  1. multicast discovery (the SPDP default) on the bridge;
#  2. the same with DDS-Security (the default level), each host holding only its own
#     credentials folder;
#  3. a Fast DDS Discovery Server (fast-discovery-server, in the netem's namespace) with
#     multicast off, the processes its clients (ROS_DISCOVERY_SERVER).
# Each must pass the paper scenario in real time with the bounds of the loopback runs.
# Needs root and `ip netns`; exits 77 (skipped) with the reason where it cannot create them.
#   tests/integration/test_hosts_netns.sh BUILD_DIR DOMAIN_ID
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

why=$(netns_possible) || skip "$why"
prefix="ddmr$$"
hosts=(robot netem operator)
declare -A addr=([robot]=10.231.0.1 [netem]=10.231.0.2 [operator]=10.231.0.3)
bridged_namespaces "$prefix" "v$$" 10.231.0 "${hosts[@]}"

# rx_bytes HOST: bytes received on its eth0 so far.
rx_bytes() { ip netns exec "$prefix-$1" cat /sys/class/net/eth0/statistics/rx_bytes; }
extra=()  # more options for every process of the next run
secure="" # a credentials folder (make-credentials.sh): each host gets its own part of it
declare -A identity=([robot]=robot-1 [netem]=netem [operator]=operator-1)

# run NAME [env...]: the three processes, one per namespace, real time; sets rcs, wall.
run() {
  local name="$1" out="$tmp/$1" h pids=() t0
  shift
  mkdir -p "$out"
  t0=$(date +%s.%N)
  for h in netem operator robot; do
    local own=()
    [ -z "$secure" ] || own=(--security "$secure/${identity[$h]}")
    ip netns exec "$prefix-$h" env "$@" "$(eval echo "\$$h")" --scenario "$root/deploy/scenarios/paper-network.yaml" \
      --domain "$domain" --dds-participant ddmr_udp_only --output "$out" --quiet "${extra[@]}" "${own[@]}" > "$out/$h.log" 2>&1 &
    pids+=($!)
  done
  started_pids+=("${pids[@]}")
  rcs=""
  for p in "${pids[@]}"; do
    wait "$p"
    rcs="$rcs $?"
  done
  wall=$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }')
}

# results NAME: the checks of one run.
results() {
  local out="$tmp/$1" err
  check "$1: netem, operator and robot exit 0 (got$rcs; $wall s)" test "$(echo $rcs | tr -d ' 0')" = ""
  [ "$(echo $rcs | tr -d ' 0')" = "" ] || tail -n 3 "$out"/*.log
  err=$("$py" -c "import json; print(json.load(open('$out/summary.json'))['max_abs_err_y2'])" 2> /dev/null)
  check "$1: max |y2 - y_m| = $err rad <= 1e-3 (the loopback runs' bound)" le "$err" 1e-3
  offset=$("$py" "$tools" json "$out/netem_summary.json" clock_offset 2> /dev/null)
  echo "  netem_summary.json: clock offset + transport (heading arrival - stamp): $offset"
  check "$1: the netem reports the clock offset it sees (clock_offset.n > 0)" \
    test "$("$py" "$tools" json "$out/netem_summary.json" clock_offset.n 2> /dev/null)" -gt 0
}

# 1. Multicast discovery: each namespace routes multicast out of its eth0.
for h in "${hosts[@]}"; do ip -n "$prefix-$h" route add 224.0.0.0/4 dev eth0; done
before=$(rx_bytes operator)
run multicast
results multicast
received=$(( $(rx_bytes operator) - before ))
check "multicast: the operator's eth0 received the run's traffic ($received bytes; >= 1 MB)" test "$received" -ge 1000000

# 2. The same with DDS-Security: each host holds only its own credentials.
check "make-credentials.sh makes the credentials" "$root/deploy/security/make-credentials.sh" --out "$tmp/creds" --days 2
secure="$tmp/creds"
run secure
results secure
secure=""

# 3. Discovery Server, no multicast (SIMPLE discovery finds nobody: the control run).
# No multicast at all: the bridge forwards none (no snooping, no flooding to any port).
ip -n "$prefix-br" link set br0 type bridge mcast_snooping 0
for h in "${hosts[@]}"; do
  ip -n "$prefix-$h" route del 224.0.0.0/4 dev eth0
  ip netns exec "$prefix-br" bridge link set dev "v$$-$h" mcast_flood off
done
extra=(--set run.discovery_timeout=3)
run no_discovery
check "control, no multicast and no server: the processes do not find each other (exit 1:$rcs)" \
  test "$(echo $rcs)" = "1 1 1"
extra=()
command -v fast-discovery-server > /dev/null || { fail "fast-discovery-server is missing (Debian: fastdds-tools)"; finish; }
ip netns exec "$prefix-netem" fast-discovery-server -i 0 -l "${addr[netem]}" -p 11811 > "$tmp/server.log" 2>&1 &
server=$!
started_pids+=("$server")
sleep 1
run discovery_server "ROS_DISCOVERY_SERVER=${addr[netem]}:11811"
results discovery_server
kill -TERM "$server" 2> /dev/null

finish
