#!/usr/bin/env bash
# Installs the Debian 12 packages ddmr-remote needs to build, test and plot.
# Does nothing (and needs no network) when they are all present already.
#   deploy/install-deps.sh [--runtime]   (--runtime: not the tools only tests use; the container image)
set -euo pipefail
runtime_only=0
[ "${1:-}" = --runtime ] && runtime_only=1

packages=(
  build-essential cmake pkg-config       # compiler and build
  libeigen3-dev libyaml-cpp-dev          # core: linear algebra, scenario files
  libspdlog-dev libcli11-dev             # logging, command lines
  libgtest-dev                           # unit and integration tests
  libssl-dev openssl libtinyxml2-dev     # DDS-Security credentials: checks (common/security), making them
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools   # DDS and IDL code generation
  python3-numpy python3-matplotlib       # plots (used through /usr/bin/python3)
  iproute2 procps                        # network namespaces in multi-host tests; pkill/pgrep
)
[ "$runtime_only" -eq 1 ] || packages+=(
  docker-compose                         # validates deploy/docker-compose.yml (no engine needed)
  tcpdump                                # the eavesdropper of the DDS-Security capture test
)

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
