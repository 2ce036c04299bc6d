#!/usr/bin/env bash
# What DDS-Security costs, side by side in one run on this host: the paper scenario in
# real time (tau split 0.295 up / 0.005 down) through the three processes, plain and at
# each protection level, plus "encrypt-all" (the governance that encrypts the whole RTPS
# message and each submessage and each payload again, which deploy/security does not
# use: shown to say why). Per configuration and run: one hop's latency (the netem's
# heading arrival - stamp, robot -> netem), the netem's release error p99 per link, the
# commands late at the robot, the robot's and operator's missed deadlines, max |y2 - y_m|,
# and the CPU time (user + system) of each process.
#   bench/security_cost.sh [runs] [duration_s]     (defaults 3 4)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${DDMR_BUILD_DIR:-$root/build}"
runs="${1:-3}" duration="${2:-4}"
domain=71
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
"$root/deploy/security/make-credentials.sh" --out "$tmp/creds" --days 2 > /dev/null

# encrypt-all: the same credentials with a governance that protects everything three times.
cp -r "$tmp/creds" "$tmp/creds-all"
sed -n '/<?xml/,/<\/dds>/p' "$tmp/creds/netem/governance-encrypt.p7s" |
  sed -e 's|<rtps_protection_kind>NONE|<rtps_protection_kind>ENCRYPT|' \
      -e 's|<data_protection_kind>NONE|<data_protection_kind>ENCRYPT|' > "$tmp/all.xml"
openssl smime -sign -text -in "$tmp/all.xml" -out "$tmp/all.p7s" -signer "$tmp/creds/ca/permissions_ca.pem" \
  -inkey "$tmp/creds/ca/permissions_ca.key"
for d in "$tmp/creds-all"/*/; do [ -f "$d/cert.pem" ] && cp "$tmp/all.p7s" "$d/governance-encrypt.p7s"; done

# A build folder whose three processes run under /usr/bin/time (CPU per process).
fake="$tmp/build"
mkdir -p "$fake/tools/sim" "$fake/robot" "$fake/netem" "$fake/operator"
ln -s "$build/tools/sim/ddmr-sim" "$fake/tools/sim/ddmr-sim"
for p in robot netem operator; do
  printf '#!/bin/sh\nexec /usr/bin/time -f "%%U %%S" -o "$DDMR_BENCH_CPU/%s" %s "$@"\n' "$p" "$build/$p/ddmr-$p" \
    > "$fake/$p/ddmr-$p"
  chmod +x "$fake/$p/ddmr-$p"
done

printf "%-12s %4s %10s %10s %10s %10s %6s %6s %6s %10s %6s %6s %6s\n" config run "hop [us]" "up p99" "loop p99" \
  "down p99" late "r miss" "o miss" "y2 err" "cpu r" "cpu n" "cpu o"
for config in plain auth sign encrypt encrypt-all; do
  case "$config" in
    plain) sec=() ;;
    encrypt-all) sec=(--security "$tmp/creds-all" --security-level encrypt) ;;
    *) sec=(--security "$tmp/creds" --security-level "$config") ;;
  esac
  for r in $(seq 1 "$runs"); do
    out="$tmp/$config-$r"
    mkdir -p "$out/cpu"
    DDMR_BUILD_DIR="$fake" DDMR_BENCH_CPU="$out/cpu" "$root/deploy/launch.sh" --scenario "$root/deploy/scenarios/paper.yaml" \
      --clock realtime --duration "$duration" --set links.tau_up=0.295 --set links.tau_down=0.005 --domain "$domain" \
      --output "$out" --timeout 120 --quiet "${sec[@]}" > "$out.log" 2>&1 || true
    # The summary files (tests/integration/csvtools.py json: dotted keys); "-" when missing.
    value() { /usr/bin/python3 "$root/tests/integration/csvtools.py" json "$out/$1" "$2" 2> /dev/null || echo "-"; }
    us() { awk -v v="$1" 'BEGIN { if (v == "-") print v; else printf "%.1f", v / 1e3 }'; }
    hop=$(us "$(value netem_summary.json clock_offset.mean_ns)")
    p99() { us "$(value netem_summary.json "$1.release_error_p99_ns")"; }
    late=$(value netem_summary.json downlink.late)
    rmiss=$(value robot_summary.json loop_timing.missed)
    omiss=$(value summary.json loop_timing.operator.missed)
    err=$(/usr/bin/python3 -c "import json,sys; print('%.2e' % json.load(open(sys.argv[1]))['max_abs_err_y2'])" \
      "$out/summary.json" 2>/dev/null || echo "-")
    cpu() { awk '{ printf "%.2f", $1 + $2 }' "$out/cpu/$1" 2>/dev/null || echo "-"; }
    printf "%-12s %4s %10s %10s %10s %10s %6s %6s %6s %10s %6s %6s %6s\n" "$config" "$r" "${hop:--}" "$(p99 uplink)" \
      "$(p99 loopback)" "$(p99 downlink)" "${late:--}" "${rmiss:--}" "${omiss:--}" "$err" "$(cpu robot)" \
      "$(cpu netem)" "$(cpu operator)"
  done
done
echo "(hop: mean heading arrival - stamp at the netem; p99: the netem's release error per link [us]; late:"
echo " commands past their hold; r/o miss: robot/operator missed deadlines of $((duration * 1000)); cpu: seconds)"
