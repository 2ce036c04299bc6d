#!/usr/bin/env bash
# Installs the Debian 12 packages ddmr-remote needs. Does nothing (and needs no network)
# when they are all present already.
#   deploy/install-deps.sh            everything: build, tests, plots, the Docker engine test
#   deploy/install-deps.sh --build    only what compiles the executables (the image's builder stage)
#   deploy/install-deps.sh --runtime  only the shared libraries the executables load (the image's
#                                     runtime stage; its build fails if one is missing here)
set -euo pipefail
build=(
  build-essential cmake pkg-config       # compiler and build
  libeigen3-dev libyaml-cpp-dev          # core: linear algebra, scenario files
  libspdlog-dev libcli11-dev             # logging, command lines
  libfmt-dev nlohmann-json3-dev          # console formatting, <node>_summary.json (header-only: no runtime package)
  libfastrtps-dev libfastcdr-dev fastddsgen   # DDS and IDL code generation
  libssl-dev libtinyxml2-dev             # DDS-Security: the credential check (common/security)
)
runtime=(
  libfastrtps2.9 libfastcdr1             # DDS
  libyaml-cpp0.7 libspdlog1.10 libfmt9   # scenario files, logging and console output
  libssl3 libtinyxml2-9                  # DDS-Security: the credential check
)
tests=(
  libgtest-dev                           # unit and integration tests
  fastdds-tools                          # fast-discovery-server (multi-host test)
  openssl                                # DDS-Security credentials (deploy/security/make-credentials.sh)
  tcpdump                                # the eavesdropper of the DDS-Security capture test
  python3-numpy python3-matplotlib       # plots (used through /usr/bin/python3)
  python3                                # the docs test (tests/docs/check_docs.py, standard library only)
  iproute2 procps                        # network namespaces in multi-host tests; pkill/pgrep
  docker.io docker-compose debootstrap   # the compose demo on a Docker engine (tests label engine)
  rt-tests time                          # bench/run.sh only: cyclictest (the host's floor), /usr/bin/time (CPU, peak RSS)
)
case "${1:-}" in
  --build) packages=("${build[@]}") ;;
  --runtime) packages=("${runtime[@]}") ;;
  "") packages=("${build[@]}" "${tests[@]}") ;;
  *) echo "install-deps.sh: unknown option '$1' (--build or --runtime)" >&2; exit 2 ;;
esac

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "install-deps: installing ${missing[*]}"
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
