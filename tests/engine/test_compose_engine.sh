#!/usr/bin/env bash
# The docker-compose demo on a real Docker engine (ctest label engine; run alone, after the
# other tests: a docker build on 2 cores would upset their timing).
#  1. The engine: the one of DOCKER_HOST or the default socket if it answers; else one of
#     this test's own (dockerd --iptables=false --ip6tables=false, its own data root,
#     exec root and socket in this test's folder; stopped and removed afterwards).
#  2. The image through deploy/build-image.sh, the documented offline path: debian:12 made
#     locally with debootstrap if the engine lacks it (no registry is asked), then
#     `docker build --network host`. Its size is printed.
#  3. docker-compose.yml up --no-build: all three containers exit 0, the model is tracked
#     (max |y2 - y_m| <= 1e-3 rad, as the real-time tests), the operator never used a sample
#     early, every file is complete; the netem's release errors are printed.
#  3b. the same with docker-compose.security.yml on top (DDS-Security, level auth): each
#     container mounts only its own credentials, read-only; all exit 0 and track the model.
#  4. docker-compose.two-robots.yml up (lockstep): five containers exit 0, each robot's run
#     equals ddmr-sim's for its scenario, and no robot or operator saw the other's samples.
#  5. up -d, then docker-compose down mid-run: all three exit 130 within the grace period
#     with complete files; no container or network of the project is left.
#  6. Everything this test created is removed: the project's containers and networks, its
#     image tag, debian:12 if it imported it, or its whole engine.
# Exit 77 (ctest: skipped) with the reason where no engine can run here.
#   tests/engine/test_compose_engine.sh BUILD_DIR DOMAIN_ID
source "$(dirname "${BASH_SOURCE[0]}")/../integration/common.sh"

elapsed() { awk -v a="$1" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }'; }
t_start=$(date +%s.%N)

for tool in docker docker-compose; do
  command -v "$tool" > /dev/null || skip "no $tool here (deploy/install-deps.sh installs docker.io and docker-compose)"
done

# --- 1. the engine -----------------------------------------------------------------------
own_engine=0 engine_dir="" dockerd_pid=""
stop_engine() {  # stops this test's dockerd and removes its data root (also on failure)
  [ "$own_engine" -eq 1 ] || return 0
  if [ -n "$dockerd_pid" ] && kill -0 "$dockerd_pid" 2> /dev/null; then
    kill -TERM "$dockerd_pid"
    for _ in $(seq 150); do kill -0 "$dockerd_pid" 2> /dev/null || break; sleep 0.2; done
    kill -KILL "$dockerd_pid" 2> /dev/null
  fi
  # A dockerd that did not stop cleanly can leave its overlay mounts; unmount them first.
  findmnt -rn -o TARGET | grep "^$engine_dir/" | sort -r | while read -r m; do umount -l "$m"; done
  rm -rf "$engine_dir"
  own_engine=0
}
project="ddmrtest$$"
image="ddmr-remote:test$$"
imported_base=0
remove_created() {  # in an engine that was running before: only what this test created
  docker-compose -p "$project" -f "$root/deploy/docker-compose.yml" down --remove-orphans > /dev/null 2>&1
  docker-compose -p "${project}two" -f "$root/deploy/docker-compose.two-robots.yml" down --remove-orphans > /dev/null 2>&1
  docker image rm "$image" > /dev/null 2>&1
  [ "$imported_base" -eq 0 ] || docker image rm debian:12 > /dev/null 2>&1
  # The builder stage's image is untagged: remove the untagged images this test made.
  comm -13 <(sort "$tmp/images.before") <(docker images -q -a --filter dangling=true | sort -u) |
    xargs -r docker image rm > /dev/null 2>&1
}
trap 'if [ "$own_engine" -eq 1 ]; then stop_engine; elif [ -s "$tmp/images.before" ]; then remove_created; fi; cleanup' EXIT

if timeout 20 docker info > /dev/null 2>&1; then
  echo "engine: the running one (${DOCKER_HOST:-default socket})"
  docker images -q -a | sort -u > "$tmp/images.before"
  echo "(none)" >> "$tmp/images.before"   # not empty: remove_created runs even with no images
else
  [ "$(id -u)" -eq 0 ] || skip "no Docker engine answers, and starting one needs root"
  command -v dockerd > /dev/null || skip "no Docker engine answers, and dockerd is missing (deploy/install-deps.sh installs docker.io)"
  engine_dir="$tmp/engine"
  mkdir -p "$engine_dir"
  own_engine=1
  t0=$(date +%s.%N)
  # No NAT (iptables off) and no default bridge: builds use the host's network, the
  # compose networks are bridges of their own, from an address pool docker does not use
  # by default. The socket and everything else are in this test's folder.
  dockerd --iptables=false --ip6tables=false --bridge=none \
    --default-address-pool "base=10.231.0.0/16,size=24" \
    --data-root "$engine_dir/data" --exec-root "$engine_dir/exec" --pidfile "$engine_dir/dockerd.pid" \
    -H "unix://$engine_dir/docker.sock" > "$engine_dir/dockerd.log" 2>&1 &
  dockerd_pid=$!
  export DOCKER_HOST="unix://$engine_dir/docker.sock"
  for _ in $(seq 100); do
    docker info > /dev/null 2>&1 && break
    kill -0 "$dockerd_pid" 2> /dev/null || break
    sleep 0.3
  done
  if ! docker info > /dev/null 2>&1; then
    why=$(grep -m1 -iE 'level=(fatal|error)' "$engine_dir/dockerd.log" | sed 's/.*msg="\([^"]*\)".*/\1/')
    stop_engine
    skip "a Docker engine cannot run here: dockerd did not start (${why:-no error logged})"
  fi
  echo "engine: started dockerd $(docker version -f '{{.Server.Version}}'), $(docker info -f '{{.Driver}}'), in $(elapsed "$t0") s"
fi
docker image inspect debian:12 > /dev/null 2>&1 || imported_base=1

# --- 2. the image ------------------------------------------------------------------------
t0=$(date +%s.%N)
if timeout 1500 "$root/deploy/build-image.sh" --image "$image" > "$tmp/build.log" 2>&1; then build_rc=0; else build_rc=$?; fi
build_s=$(elapsed "$t0")
grep '^build-image:' "$tmp/build.log" | sed 's/^/  /'
[ "$build_rc" -eq 0 ] || tail -n 30 "$tmp/build.log" | sed 's/^/    /'
check "deploy/build-image.sh builds the image ($build_s s)" test "$build_rc" -eq 0
[ "$build_rc" -eq 0 ] || finish
size_mb=$(docker image inspect -f '{{.Size}}' "$image" | awk '{ printf "%.0f", $1 / 1e6 }')
check "the runtime image is lean: $size_mb MB (<= 400 MB)" test "$size_mb" -le 400
check "the image holds no compiler" sh -c "! docker run --rm --network none --entrypoint sh '$image' -c 'command -v c++ || command -v cmake'"

# --- compose helpers ---------------------------------------------------------------------
export DDMR_IMAGE="$image" DDMR_DOMAIN_ID="$domain"
# compose P FILE OUT ARGS...: docker-compose on project P (its own name: nothing shared
# with a user's project) with the results in OUT. Every step has a timeout well inside
# ctest's, so that this test always stops its engine itself.
compose() {
  local p="$1" file="$2" out="$3"
  shift 3
  DDMR_COMPOSE_OUT="$out" timeout 300 docker-compose -p "$p" -f "$root/deploy/$file" "$@"
}
# statuses P FILE OUT: "service=exit_code ..." of the project's containers, sorted, and
# each container's log in OUT/logs/SERVICE.log.
statuses() {
  local id name
  mkdir -p "$3/logs"
  for id in $(compose "$@" ps -q); do
    name=$(docker inspect -f '{{index .Config.Labels "com.docker.compose.service"}}' "$id")
    docker logs "$id" > "$3/logs/$name.log" 2>&1
    echo "$name=$(docker inspect -f '{{.State.ExitCode}}' "$id")"
  done | sort | tr '\n' ' ' | sed 's/ $//'
}
leftovers() {  # the project's containers and networks still in the engine
  docker ps -a -q --filter "label=com.docker.compose.project=$1" | wc -l
  docker network ls -q --filter "label=com.docker.compose.project=$1" | wc -l
}
tracks() {  # tracks LABEL SUMMARY: max |y2 - y_m| <= 1e-3 rad
  local err
  err=$("$py" "$tools" json "$2" max_abs_err_y2 2> /dev/null)
  check "$1 tracks its model (max |y2 - y_m| = $err rad <= 1e-3)" le "$err" 1e-3
}

# --- 3. the paper scenario ---------------------------------------------------------------
out="$tmp/paper"
mkdir -p "$out"
t0=$(date +%s.%N)
compose "$project" docker-compose.yml "$out" up --no-build > "$tmp/paper.up" 2>&1
up_rc=$?
up_s=$(elapsed "$t0")
rcs=$(statuses "$project" docker-compose.yml "$out")
check "paper: docker-compose up returns 0 ($up_rc, $up_s s) and each container exits 0 ($rcs)" \
  test "$up_rc/$rcs" = "0/netem=0 operator=0 robot=0"
[ "$rcs" = "netem=0 operator=0 robot=0" ] || tail -n 20 "$tmp/paper.up" | sed 's/^/    /'
tracks "paper (three containers)" "$out/summary.json"
check "paper: run.csv is complete" tool complete "$out/run.csv"
check "paper: the operator never used a sample before stamp + tau_up" \
  tool never_early "$out/operator.csv" "$out/robot.csv" 0.295 0.9
check "paper: --record-all wrote the samples of every link" \
  sh -c "for f in heading_raw heading_uplink heading_loopback command_raw command_downlink netem_samples; do test -s $out/\$f.csv || exit 1; done"
for link in uplink loopback downlink; do
  echo "  netem $link received, delivered, lost, late, release error p99 [ns]:" \
    "$("$py" "$tools" json "$out/netem_summary.json" "$link.received" "$link.delivered" "$link.lost" "$link.late" \
      "$link.release_error_p99_ns" 2> /dev/null)"
done
echo "  netem clock offset + transport: $("$py" "$tools" json "$out/netem_summary.json" clock_offset 2> /dev/null)"
for who in robot operator; do
  echo "  $who loop timing: $("$py" "$tools" json "$out/summary.json" "loop_timing.$who" 2> /dev/null)"
done
compose "$project" docker-compose.yml "$out" down > "$tmp/paper.down" 2>&1
check "paper: docker-compose down leaves no container or network ($(leftovers "$project" | tr '\n' ' '))" \
  test "$(leftovers "$project" | tr '\n' ' ')" = "0 0 "

# --- 3b. the paper scenario with DDS-Security ---------------------------------------------
# docker-compose.security.yml on top: each container mounts its own credentials folder
# read-only (and nothing of the others'). At level auth (authentication and access
# control, no cryptography on the samples): at the default, encrypt, this run missed the
# real-time bound 1 time in 3 here (0.66 rad: commands overdue, robot stopped), since
# encrypted transport across containers has latency spikes (up to 28 ms measured) against
# the paper split's 5 ms tau_down hold. Every level is held to the bound on one host by
# test_security_levels.sh; docs/security.md gives the container figures.
secure="$tmp/secure"
mkdir -p "$secure"
"$root/deploy/security/make-credentials.sh" --out "$tmp/creds" --days 2 > /dev/null
sec() { DDMR_CREDENTIALS="$tmp/creds" DDMR_SECURITY_LEVEL=auth compose "$project" docker-compose.yml "$secure" -f "$root/deploy/docker-compose.security.yml" "$@"; }
t0=$(date +%s.%N)
sec up --no-build > "$tmp/secure.up" 2>&1
up_rc=$?
up_s=$(elapsed "$t0")
declare -A own=([netem]=netem [operator]=operator-1 [robot]=robot-1)
for id in $(sec ps -q); do
  name=$(docker inspect -f '{{index .Config.Labels "com.docker.compose.service"}}' "$id")
  mount=$(docker inspect -f '{{range .Mounts}}{{if eq .Destination "/security"}}{{.Source}} rw={{.RW}}{{end}}{{end}}' "$id")
  check "secure: $name mounts only its own credentials, read-only ($mount)" test "$mount" = "$tmp/creds/${own[$name]} rw=false"
done
rcs=$(DDMR_CREDENTIALS="$tmp/creds" DDMR_SECURITY_LEVEL=auth statuses "$project" docker-compose.yml "$secure" -f "$root/deploy/docker-compose.security.yml")
check "secure: docker-compose up returns 0 ($up_rc, $up_s s) and each container exits 0 ($rcs)" \
  test "$up_rc/$rcs" = "0/netem=0 operator=0 robot=0"
[ "$rcs" = "netem=0 operator=0 robot=0" ] || tail -n 20 "$tmp/secure.up" | sed 's/^/    /'
tracks "secure paper (three containers, auth)" "$secure/summary.json"
got=$("$py" "$tools" json "$secure/robot_summary.json" unexpected_loopback_headings.samples unexpected_commands.samples \
  unexpected_commands.refused 2> /dev/null)
check "secure: the robot ran with DDS-Security (its readers refuse unexpected writers; samples, samples, refused: $got)" \
  test "$got" = "0 0 true"
sec down > "$tmp/secure.down" 2>&1
check "secure: docker-compose down leaves no container or network" test "$(leftovers "$project" | tr '\n' ' ')" = "0 0 "

# --- 4. two robots, each with its operator -------------------------------------------------
two="$tmp/two"
mkdir -p "$two"
t0=$(date +%s.%N)
compose "${project}two" docker-compose.two-robots.yml "$two" up --no-build > "$tmp/two.up" 2>&1
up_rc=$?
rcs=$(statuses "${project}two" docker-compose.two-robots.yml "$two")
check "two robots: up returns 0 ($up_rc, $(elapsed "$t0") s) and the five containers exit 0 ($rcs)" \
  test "$up_rc/$rcs" = "0/netem=0 operator1=0 operator2=0 robot1=0 robot2=0"
[ "$up_rc" -eq 0 ] || tail -n 20 "$tmp/two.up" | sed 's/^/    /'
for k in 1 2; do
  simulate "$tmp/sim$k" "$root/deploy/scenarios/two-robots/robot$k.yaml"
  check "two robots (lockstep): robot $k's run.csv equals ddmr-sim's for its scenario (1e-9)" \
    tool compare "$two/robot$k/run.csv" "$tmp/sim$k/run.csv" 1e-9
  check "two robots: robot $k saw no loop-back heading or command of the other robot" \
    test "$("$py" "$tools" json "$two/robot$k/robot_summary.json" foreign_loopback_headings foreign_commands 2> /dev/null)" = "0 0"
  check "two robots: operator $k saw no uplink heading of the other robot" \
    test "$("$py" "$tools" json "$two/robot$k/summary.json" operator.foreign_uplink_headings 2> /dev/null)" = 0
done
compose "${project}two" docker-compose.two-robots.yml "$two" down > "$tmp/two.down" 2>&1
check "two robots: down leaves no container or network" test "$(leftovers "${project}two" | tr '\n' ' ')" = "0 0 "

# --- 5. docker-compose down while the run goes on ----------------------------------------
# The paper run lasts 4 s, and down stops the netem only after the others: a netem that
# reached its scheduled end first would exit 0. An override file (as a user's would be)
# gives every service's command --duration 60, so the run is surely on when down comes.
down="$tmp/down"
mkdir -p "$down"
compose "$project" docker-compose.yml "$down" config > "$tmp/config.yml"
"$py" - "$tmp/config.yml" > "$tmp/long.yml" << 'PY'
import sys, yaml
services = yaml.safe_load(open(sys.argv[1]))["services"]
print(yaml.safe_dump({"version": "3.8", "services": {
    name: {"command": s["command"] + ["--duration", "60"]} for name, s in services.items()}}))
PY
long() { compose "$project" docker-compose.yml "$down" -f "$tmp/long.yml" "$@"; }
long up -d --no-build > "$tmp/down.up" 2>&1
ids=$(long ps -q | tr '\n' ' ')
for _ in $(seq 100); do [ -s "$down/run.csv" ] && break; sleep 0.1; done
sleep 1
for id in $ids; do  # the compose network's addresses, over which DDS runs (UDP)
  docker inspect -f '  {{index .Config.Labels "com.docker.compose.service"}}: {{.State.Status}} at {{range .NetworkSettings.Networks}}{{.IPAddress}}{{end}}' "$id"
done
# The exit codes, name=code, taken before down removes the containers.
# Only these waiters are waited for: a plain `wait` would also wait for this test's own
# dockerd, a child of this shell too, and never return.
waiters=()
for id in $ids; do
  (echo "$(docker inspect -f '{{index .Config.Labels "com.docker.compose.service"}}' "$id")=$(docker wait "$id")" > "$tmp/code.$id") &
  waiters+=($!)
done
t0=$(date +%s.%N)
long down > "$tmp/down.down" 2>&1
down_rc=$?
took=$(elapsed "$t0")
wait "${waiters[@]}"
codes=$(cat "$tmp"/code.* | sort | tr '\n' ' ' | sed 's/ $//')
check "down mid-run: docker-compose down returns 0 ($down_rc) and all three exit 130 ($codes) in $took s (< 15 s grace)" \
  sh -c "[ '$down_rc/$codes' = '0/netem=130 operator=130 robot=130' ] && awk -v t=$took 'BEGIN { exit !(t < 15) }'"
check "down mid-run: the operator's summary and run.csv are complete" \
  sh -c "'$py' -c \"import json; json.load(open('$down/summary.json'))\" && '$py' '$tools' complete '$down/run.csv' > /dev/null"
check "down mid-run: no container or network of the project is left" \
  test "$(leftovers "$project" | tr '\n' ' ')" = "0 0 "

# --- 6. remove what this test created ----------------------------------------------------
if [ "$own_engine" -eq 1 ]; then
  stop_engine
  check "this test's engine is stopped and its data root removed" \
    sh -c "! kill -0 $dockerd_pid 2> /dev/null && [ ! -e '$engine_dir' ]"
else
  remove_created
  check "the test's image tag is removed" sh -c "! docker image inspect '$image' > /dev/null 2>&1"
  rm -f "$tmp/images.before"
fi
echo "engine test: $(elapsed "$t_start") s in all, of which the image $build_s s"
finish
