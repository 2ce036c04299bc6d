# Shared by the integration tests (sourced, not run):
#   source common.sh BUILD_DIR DOMAIN
# Sets: root, build, domain, tmp (a fresh folder, removed on exit), sim, robot, netem,
# operator, py (/usr/bin/python3), tools (csvtools.py), paper, stability.
# Counts checks and prints "N passed, N failed" at the end (finish, or skip).
set -u
if [ $# -lt 2 ]; then
  echo "usage: $0 BUILD_DIR DOMAIN_ID" >&2
  exit 2
fi
build="$(cd "$1" && pwd)"
domain="$2"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
export DDMR_BUILD_DIR="$build"   # deploy/launch.sh finds the executables here
unset DDMR_DOMAIN_ID             # --domain is passed explicitly everywhere
sim="$build/tools/sim/ddmr-sim"
robot="$build/robot/ddmr-robot"
netem="$build/netem/ddmr-netem"
operator="$build/operator/ddmr-operator"
py=/usr/bin/python3
tools="$root/tests/integration/csvtools.py"
paper="$root/deploy/scenarios/paper.yaml"
stability="$root/deploy/scenarios/stability.yaml"
launch="$root/deploy/launch.sh"
# The main job's holds (deploy/scenarios/paper-network.yaml), for real-time runs of paper.yaml:
# with them a burst of samples late at the netem (a stall of the host's timer) costs
# nothing, where the polynomial holds can miss the step of r by 0.1 rad.
model_holds=(--set schemes.loopback_hold=model --set schemes.downlink_hold=model --set schemes.uplink_hold=model)

tmp="$(mktemp -d)"
started_pids=()  # every background process this test started (killed on exit if still alive)
made_netns=()    # every network namespace this test made (deleted on exit)
cleanup() {
  local p n
  for p in "${started_pids[@]}"; do
    if kill -0 "$p" 2>/dev/null; then
      kill -TERM "$p" 2>/dev/null
      sleep 1
      kill -KILL "$p" 2>/dev/null
    fi
  done
  for n in "${made_netns[@]}"; do ip netns del "$n" 2>/dev/null; done
  if [ -n "${DDMR_KEEP_TEST_OUTPUT:-}" ]; then
    echo "kept the test's files in $tmp (DDMR_KEEP_TEST_OUTPUT)"
  else
    rm -rf "$tmp"
  fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM

for exe in "$sim" "$robot" "$netem" "$operator"; do
  [ -x "$exe" ] || { echo "missing executable $exe (build first)"; echo "0 passed, 1 failed"; exit 1; }
done

passed=0
failed=0
pass() { passed=$((passed + 1)); echo "PASS: $1"; }
fail() { failed=$((failed + 1)); echo "FAIL: $1"; }
check() {  # check NAME COMMAND...: passes when the command succeeds
  local name="$1"
  shift
  if "$@"; then pass "$name"; else fail "$name"; fi
}
# le A B: A is a number and A <= B (an empty or non-numeric A fails).
le() {
  awk -v a="$1" -v b="$2" 'BEGIN { if (a !~ /^[-+]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][-+]?[0-9]+)?$/) exit 1; exit !(a + 0 <= b + 0) }'
}
finish() {
  echo "$passed passed, $failed failed"
  [ "$failed" -eq 0 ]
  exit $?
}
# skip REASON: the rest of the test cannot run here. Exit 77, which ctest counts as
# skipped (SKIP_RETURN_CODE 77), never as passed; 1 if a check before it failed.
skip() {
  echo "SKIP: $1"
  echo "$passed passed, $failed failed"
  [ "$failed" -eq 0 ] || exit 1
  exit 77
}

# launch OUT SCENARIO CLOCK [launch.sh options...]: the three processes through
# deploy/launch.sh on this test's domain, stdout+stderr to OUT.launch; sets launch_rc
# and launch_wall (seconds). A --timeout in the options overrides the default 120 s.
launch() {
  local out="$1" scenario="$2" clock="$3"
  shift 3
  local t0 t1
  t0=$(date +%s.%N)
  "$launch" --scenario "$scenario" --output "$out" --domain "$domain" --clock "$clock" --timeout 120 --quiet "$@" \
    > "$out.launch" 2>&1 &
  local pid=$!
  started_pids+=("$pid")
  wait "$pid"
  launch_rc=$?
  t1=$(date +%s.%N)
  launch_wall=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.2f", b - a }')
  if [ "$launch_rc" -ne 0 ]; then
    echo "  launch.sh exited with $launch_rc after $launch_wall s; its output:"
    sed 's/^/    /' "$out.launch" | tail -n 20
  fi
}

# simulate OUT SCENARIO [ddmr-sim options...]: the in-process reference; stdout to OUT.sim.
simulate() {
  local out="$1" scenario="$2"
  shift 2
  "$sim" --scenario "$scenario" --output "$out" --quiet "$@" > "$out.sim" 2>&1
  sim_rc=$?
  [ "$sim_rc" -eq 0 ] || { echo "  ddmr-sim exited with $sim_rc:"; sed 's/^/    /' "$out.sim" | tail -n 5; }
}

# tool SUBCOMMAND ARGS...: csvtools.py, its output indented; status = its status.
tool() {
  local rc
  "$py" "$tools" "$@" > "$tmp/tool.out" 2>&1
  rc=$?
  sed 's/^/  /' "$tmp/tool.out"
  return $rc
}

# netns_possible: true when this test may make network namespaces (root, iproute2, and
# the kernel lets it); else prints why on stdout and returns 1.
netns_possible() {
  [ "$(id -u)" -eq 0 ] || { echo "needs root to create network namespaces"; return 1; }
  command -v ip > /dev/null || { echo "needs iproute2 (ip)"; return 1; }
  ip netns add "ddmr$$-probe" 2> /dev/null || { echo "cannot create a network namespace here (ip netns add failed)"; return 1; }
  ip netns del "ddmr$$-probe"
}

# bridged_namespaces PREFIX PORT SUBNET NAME...: per NAME a network namespace PREFIX-NAME
# with lo up and an eth0 at SUBNET.i/24 (i = 1, 2, ... in the order given), as hosts on
# one switch: a bridge br0 in the namespace PREFIX-br, whose port to NAME is PORT-NAME
# (at most 15 characters). Everything is deleted on exit.
bridged_namespaces() {
  local prefix="$1" port="$2" subnet="$3" name i=1
  shift 3
  ip netns add "$prefix-br"
  made_netns+=("$prefix-br")
  ip -n "$prefix-br" link add br0 type bridge
  ip -n "$prefix-br" link set br0 up
  for name in "$@"; do
    ip netns add "$prefix-$name"
    made_netns+=("$prefix-$name")
    ip -n "$prefix-$name" link set lo up
    ip link add "$port-$name" type veth peer name eth0 netns "$prefix-$name"
    ip link set "$port-$name" netns "$prefix-br"
    ip -n "$prefix-br" link set "$port-$name" master br0 up
    ip -n "$prefix-$name" addr add "$subnet.$i/24" dev eth0
    ip -n "$prefix-$name" link set eth0 up
    i=$((i + 1))
  done
}
