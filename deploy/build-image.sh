#!/usr/bin/env bash
# Builds the image where the Docker engine can reach no image registry and has no NAT
# (dockerd --iptables=false), i.e. offline but for Debian's package mirror:
#  1. the base image debian:12, when the engine lacks it, is made locally: debootstrap
#     (minbase) from the Debian mirror apt is configured with, imported as debian:12;
#  2. `docker build --network host` (the build's apt reaches the mirror through the host).
# Then run the demo without building: docker-compose -f deploy/docker-compose.yml up --no-build
# (With a registry and NAT, `docker-compose ... up --build` does all of this by itself.)
#
#   deploy/build-image.sh [--image NAME:TAG] [--mirror URL]
#     --image   the tag to build (default ddmr-remote:latest, the compose file's image)
#     --mirror  Debian mirror for debootstrap (default: the one in /etc/apt/sources.list{,.d})
# Talks to the engine of DOCKER_HOST, else the default socket. debootstrap needs root.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
image=ddmr-remote:latest
mirror=""
while [ $# -gt 0 ]; do
  case "$1" in
    --image) image="$2"; shift 2 ;;
    --mirror) mirror="$2"; shift 2 ;;
    -h | --help) sed -n '2,14p' "$0"; exit 0 ;;
    *) echo "build-image.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done

# apt_uri SUITE: the first URI apt fetches SUITE from (one-line and deb822 sources).
apt_uri() {
  local f uri
  for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list /etc/apt/sources.list.d/*.sources; do
    [ -f "$f" ] || continue
    uri="$(awk -v suite="$1" '
      function has(list, word,   n, a, i) { n = split(list, a, " "); for (i = 1; i <= n; i++) if (a[i] == word) return 1; return 0 }
      function block() { if (!found && deb && has(suites, suite) && uris != "") { split(uris, u, " "); print u[1]; found = 1; exit } deb = 0; uris = ""; suites = "" }
      /^[[:space:]]*#/ { next }
      /^deb[[:space:]]/ { sub(/\[[^]]*\]/, ""); if ($3 == suite) { print $2; exit } next }
      /^Types:/ { deb = has(substr($0, 7), "deb") }
      /^URIs:/ { uris = substr($0, 6) }
      /^Suites:/ { suites = substr($0, 8) }
      /^[[:space:]]*$/ { block() }
      END { block() }
    ' "$f")"
    [ -z "$uri" ] || { echo "$uri"; return 0; }
  done
}

if docker image inspect debian:12 > /dev/null 2>&1; then
  echo "build-image: the engine has debian:12"
else
  command -v debootstrap > /dev/null || { echo "build-image.sh: debootstrap is missing (deploy/install-deps.sh installs it)" >&2; exit 1; }
  [ "$(id -u)" -eq 0 ] || { echo "build-image.sh: debootstrap needs root to make debian:12" >&2; exit 1; }
  [ -n "$mirror" ] || mirror="$(apt_uri bookworm)"
  [ -n "$mirror" ] || { echo "build-image.sh: no Debian mirror for bookworm in /etc/apt/sources.list{,.d}; give --mirror URL" >&2; exit 2; }
  security="$(apt_uri bookworm-security)"
  rootfs="$(mktemp -d)"
  trap 'rm -rf "$rootfs"' EXIT
  echo "build-image: making debian:12 with debootstrap from $mirror"
  debootstrap --variant=minbase bookworm "$rootfs" "$mirror" > "$rootfs.log" 2>&1 ||
    { tail -n 20 "$rootfs.log" >&2; rm -f "$rootfs.log"; echo "build-image.sh: debootstrap failed" >&2; exit 1; }
  rm -f "$rootfs.log"
  # apt's sources as in Debian's own image: the release, its updates and security.
  rm -f "$rootfs/etc/apt/sources.list"
  {
    printf 'Types: deb\nURIs: %s\nSuites: bookworm bookworm-updates\nComponents: main\n' "$mirror"
    printf 'Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg\n'
    [ -z "$security" ] || printf '\nTypes: deb\nURIs: %s\nSuites: bookworm-security\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n' "$security"
  } > "$rootfs/etc/apt/sources.list.d/debian.sources"
  rm -rf "$rootfs"/var/cache/apt/archives/*.deb "$rootfs"/var/lib/apt/lists/*
  tar -C "$rootfs" -c . | docker import -c 'CMD ["bash"]' - debian:12 > /dev/null
  echo "build-image: imported debian:12 ($(docker image inspect -f '{{.Size}}' debian:12 | awk '{ printf "%.0f MB", $1 / 1e6 }'))"
fi

docker build --network host -f "$root/deploy/Dockerfile" --target runtime -t "$image" "$root"
echo "build-image: built $image ($(docker image inspect -f '{{.Size}}' "$image" | awk '{ printf "%.0f MB", $1 / 1e6 }'))"
