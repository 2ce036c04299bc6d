# Shared by the integration tests (sourced, not run):
#   source common.sh BUILD_DIR DOMAIN
# Sets: root, build, domain, tmp (a fresh folder, removed on exit), sim, robot, netem,
# operator, py (/usr/bin/python3), tools (csvtools.py), paper, stability.
# Counts checks and prints "N passed, N failed" at the end (finish).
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

tmp="$(mktemp -d)"
started_pids=()  # every background process this test started (killed on exit if still alive)
cleanup() {
  local p
  for p in "${started_pids[@]}"; do
    if kill -0 "$p" 2>/dev/null; then
      kill -TERM "$p" 2>/dev/null
      sleep 1
      kill -KILL "$p" 2>/dev/null
    fi
  done
  rm -rf "$tmp"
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
