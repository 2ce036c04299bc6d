#!/usr/bin/env bash
# The docker-compose demo, as far as it can be checked without a Docker engine:
#  1. deploy/docker-compose.yml parses (docker-compose config) and declares the three
#     services, UDP-only participants (containers do not share /dev/shm) and SIGTERM stops;
#  2. each service's command runs through the image's entry point (deploy/container-entry.sh,
#     the same executables) with the service's environment, each in a network namespace of
#     its own on a bridge, as containers on the compose network: the paper scenario passes;
#  3. `docker-compose down` sends SIGTERM: all three stop within the grace period with
#     status 130, the operator's files complete.
# Exit 77 (ctest: skipped) where network namespaces cannot be made. The same compose file
# on a real Docker engine, image build included: test_compose_engine.sh (label engine).
#   tests/integration/test_compose.sh BUILD_DIR DOMAIN_ID
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

compose="$root/deploy/docker-compose.yml"
command -v docker-compose > /dev/null || { fail "docker-compose is missing (deploy/install-deps.sh installs it)"; finish; }
check "docker-compose config parses deploy/docker-compose.yml" \
  sh -c "docker-compose -f '$compose' config > '$tmp/config.yml' 2> '$tmp/config.err'"
# One line per service: NAME|stop_signal|grace|ENV=V ENV=V|arg arg ...
"$py" - "$tmp/config.yml" > "$tmp/services" << 'PY'
import sys, yaml
config = yaml.safe_load(open(sys.argv[1]))
for name, s in sorted(config["services"].items()):
    env = " ".join(f"{k}={v}" for k, v in sorted((s.get("environment") or {}).items()))
    print(f"{name}|{s.get('stop_signal', '')}|{s.get('stop_grace_period', '')}|{env}|{' '.join(s['command'])}")
PY
sed 's/^/  /' "$tmp/services"
check "the services are netem, operator and robot" test "$(cut -d'|' -f1 "$tmp/services" | tr '\n' ' ')" = "netem operator robot "
check "every service uses the UDP-only participant (no shared memory across containers)" \
  test "$(grep -c 'DDMR_DDS_PARTICIPANT=ddmr_udp_only' "$tmp/services")" -eq 3
check "every service stops on SIGTERM" test "$(cut -d'|' -f2 "$tmp/services" | grep -c SIGTERM)" -eq 3

why=$(netns_possible) || skip "running the services: $why"
prefix="ddmrc$$"
names=(netem operator robot)
bridged_namespaces "$prefix" "c$$" 10.232.0 "${names[@]}"
for n in "${names[@]}"; do ip -n "$prefix-$n" route add 224.0.0.0/4 dev eth0; done

# up OUT: every service's command, with its environment, volumes mapped to this tree.
up() {
  local out="$1" name signal grace env cmd
  mkdir -p "$out"
  pids=()
  while IFS='|' read -r name signal grace env cmd; do
    cmd="${cmd//\/scenarios/$root/deploy/scenarios}"
    cmd="${cmd//\/out/$out}"
    # shellcheck disable=SC2086  # the words of env and cmd are the compose file's list items
    ip netns exec "$prefix-$name" env $env DDMR_DOMAIN_ID="$domain" DDMR_BUILD_DIR="$build" \
      "$root/deploy/container-entry.sh" $cmd > "$out/$name.log" 2>&1 &
    pids+=($!)
  done < "$tmp/services"
  started_pids+=("${pids[@]}")
}
statuses() {  # sets rcs (not in a subshell: only this shell can wait for its children)
  local p
  rcs=""
  for p in "${pids[@]}"; do
    wait "$p"
    rcs="$rcs $?"
  done
  rcs="${rcs# }"
}

up "$tmp/up"
statuses
check "compose up: the three services exit 0 (got $rcs)" test "$rcs" = "0 0 0"
err=$("$py" -c "import json; print(json.load(open('$tmp/up/summary.json'))['max_abs_err_y2'])" 2> /dev/null)
check "compose up: the paper scenario tracks its model (max |y2 - y_m| = $err rad <= 1e-3)" le "$err" 1e-3
check "compose up: --record-all wrote the samples of every link" \
  sh -c "for f in heading_raw heading_uplink heading_loopback command_raw command_downlink; do test -s $tmp/up/\$f.csv || exit 1; done"

up "$tmp/down"
sleep 2.5
t0=$(date +%s.%N)
kill -TERM "${pids[@]}"
statuses
took=$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.2f", b - a }')
check "compose down (SIGTERM): all three exit 130 (got $rcs) within the 15 s grace period (${took} s)" \
  sh -c "[ '$rcs' = '130 130 130' ] && awk -v t=$took 'BEGIN { exit !(t < 15) }'"
check "compose down: the operator's summary and run.csv are complete" \
  sh -c "'$py' -c \"import json; json.load(open('$tmp/down/summary.json'))\" && tail -c 1 '$tmp/down/run.csv' | od -c | grep -q '\\\\n'"

finish
