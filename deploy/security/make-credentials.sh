#!/usr/bin/env bash
# Makes the DDS-Security credentials of a ddmr-remote deployment (openssl; ECDSA P-256):
#   an identity CA and a permissions CA, one identity (certificate + key) and one signed
#   permissions document per process, and the signed governance documents, one per
#   protection level (auth, sign, encrypt).
#
#   deploy/security/make-credentials.sh [--out DIR] [--robots 1,2,...] [--days N]
#                                       [--reissue | --force]
#
#   --out DIR      where to write (default deploy/security/credentials, ignored by git)
#   --robots LIST  the robot_ids to make robot-K and operator-K identities for (default 1);
#                  the netem and the observer are granted all of them
#   --days N       validity of every certificate and permissions grant (default 365)
#   --reissue      keep the two CAs, make new identities, permissions and governance
#                  (rotation: the old identities stay valid until they expire)
#   --force        delete DIR and start again with new CAs (every old identity is void)
#
# Layout: DIR/<process>/ holds everything one process needs and nothing else, so that a
# container can mount that folder alone, read-only:
#   identity_ca.pem permissions_ca.pem   the two CA certificates (public)
#   cert.pem key.pem                     its identity (key.pem is secret, mode 600)
#   permissions.p7s                      its grants, signed by the permissions CA
#   governance-{auth,sign,encrypt}.p7s   the domain's rules per level, signed likewise
# <process> is robot-K, operator-K, netem or observer. The CA keys stay in DIR/ca/
# (mode 700): keep them off the robots.
#
# Grants (default DENY; partition ddmr/robot/K is robot K's traffic):
#   robot-K     writes its raw headings, telemetry, run start, timing, events, markers;
#               reads the delayed loop-back headings and commands, link config, design, markers
#   operator-K  writes its raw commands, design, telemetry, timing, events, markers;
#               reads every topic of robot K (its recorder may record them all)
#   netem       writes the delayed headings and commands, link config, stats, events,
#               markers; reads raw headings and commands, run start, markers; robots LIST
#   observer    reads every topic of robots LIST; writes nothing
set -euo pipefail

out="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/credentials"
robots="1" days=365 mode=new
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out="$2"; shift 2 ;;
    --robots) robots="$2"; shift 2 ;;
    --days) days="$2"; shift 2 ;;
    --reissue) mode=reissue; shift ;;
    --force) mode=force; shift ;;
    -h|--help) sed -n '2,34p' "$0"; exit 0 ;;
    *) echo "make-credentials.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
die() { echo "make-credentials.sh: $*" >&2; exit 2; }
command -v openssl >/dev/null || die "openssl is not installed (deploy/install-deps.sh installs it)"
[[ "$days" =~ ^[1-9][0-9]{0,4}$ ]] || die "--days must be a whole number of days in [1, 99999], not '$days'"
[[ "$robots" =~ ^[0-9]+(,[0-9]+)*$ ]] || die "--robots must be a comma-separated list of robot_ids, not '$robots'"
IFS=, read -r -a robot_ids <<< "$robots"

case "$mode" in
  new) [ ! -e "$out/ca" ] || die "$out already holds credentials: --reissue keeps its CAs, --force replaces them" ;;
  force) rm -rf "$out" ;;
  reissue) [ -f "$out/ca/identity_ca.key" ] && [ -f "$out/ca/permissions_ca.key" ] ||
             die "--reissue needs the CAs of an earlier run in $out/ca" ;;
esac
umask 077
mkdir -p "$out/ca"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

new_key() { openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$1" 2>/dev/null; }
serial() { echo "0x$(openssl rand -hex 16)"; }

make_ca() {  # name, common name
  new_key "$out/ca/$1.key"
  openssl req -x509 -new -key "$out/ca/$1.key" -sha256 -days "$days" -set_serial "$(serial)" \
    -subj "/O=ddmr-remote/CN=$2" -out "$out/ca/$1.pem"
}
if [ "$mode" != reissue ]; then
  make_ca identity_ca "ddmr-remote identity CA"
  make_ca permissions_ca "ddmr-remote permissions CA"
fi

# The permissions grants' validity, in the plugin's format. Fast DDS 2.9 reads these as
# local time (mktime), so not_before is a day early: a host in any time zone, or with a
# skewed clock, accepts the grant at once.
not_before="$(date -u -d '-1 day' +%Y-%m-%dT%H:%M:%S)"
not_after="$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)"
domains='<domains><id_range><min>0</min><max>232</max></id_range></domains>'

sign() {  # xml in, signed out
  openssl smime -sign -text -in "$1" -out "$2" -signer "$out/ca/permissions_ca.pem" -inkey "$out/ca/permissions_ca.key"
}

# governance LEVEL: NONE everywhere for auth; SIGN or ENCRYPT for the discovery and
# liveliness traffic and for every submessage (metadata: header, sequence number and
# payload together, so the payload needs no second pass of its own).
governance() {
  local kind
  case "$1" in auth) kind=NONE ;; sign) kind=SIGN ;; encrypt) kind=ENCRYPT ;; esac
  local protect_discovery=false
  [ "$kind" = NONE ] || protect_discovery=true
  cat > "$tmp/governance-$1.xml" <<XML
<?xml version="1.0" encoding="utf-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="omg_shared_ca_domain_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      $domains
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>$kind</discovery_protection_kind>
      <liveliness_protection_kind>$kind</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>$protect_discovery</enable_discovery_protection>
          <enable_liveliness_protection>$protect_discovery</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>$kind</metadata_protection_kind>
          <data_protection_kind>NONE</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
XML
  sign "$tmp/governance-$1.xml" "$tmp/governance-$1.p7s"
}
for level in auth sign encrypt; do governance "$level"; done

criteria() {  # publish|subscribe, "topic ...", "partition ..."
  local t p xml="<$1><topics>"
  for t in $2; do xml+="<topic>$t</topic>"; done
  xml+="</topics><partitions>"
  for p in $3; do xml+="<partition>$p</partition>"; done
  echo "$xml</partitions></$1>"
}

# identity NAME "publish topics" "subscribe topics" "partitions"
identity() {
  local name="$1" dir="$out/$1" subject="CN=ddmr-$1,O=ddmr-remote"
  rm -rf "$dir"
  mkdir -p "$dir"
  new_key "$dir/key.pem"
  openssl req -new -key "$dir/key.pem" -subj "/O=ddmr-remote/CN=ddmr-$name" -out "$tmp/$name.csr"
  openssl x509 -req -in "$tmp/$name.csr" -CA "$out/ca/identity_ca.pem" -CAkey "$out/ca/identity_ca.key" \
    -set_serial "$(serial)" -days "$days" -sha256 -out "$dir/cert.pem" 2>/dev/null
  local rules=""
  [ -z "$2" ] || rules+="$(criteria publish "$2" "$4")"
  [ -z "$3" ] || rules+="$(criteria subscribe "$3" "$4")"
  cat > "$tmp/$name-permissions.xml" <<XML
<?xml version="1.0" encoding="utf-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="ddmr-$name">
      <subject_name>$subject</subject_name>
      <validity><not_before>$not_before</not_before><not_after>$not_after</not_after></validity>
      <allow_rule>$domains$rules</allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
XML
  sign "$tmp/$name-permissions.xml" "$dir/permissions.p7s"
  cp "$out/ca/identity_ca.pem" "$out/ca/permissions_ca.pem" "$tmp"/governance-*.p7s "$dir/"
  chmod 0644 "$dir"/*.pem "$dir"/*.p7s
  chmod 0600 "$dir/key.pem"
  chmod 0755 "$dir"
}

t=ddmr  # topic prefix
all_partitions=""
for k in "${robot_ids[@]}"; do
  p="$t/robot/$k"
  all_partitions+=" $p"
  identity "robot-$k" \
    "$t/heading/raw $t/telemetry/robot $t/run_start $t/timing $t/events $t/lockstep/markers" \
    "$t/heading/loopback $t/command/downlink $t/link_config $t/design $t/lockstep/markers" "$p"
  identity "operator-$k" \
    "$t/command/raw $t/design $t/telemetry/operator $t/timing $t/events $t/lockstep/markers" \
    "$t/*" "$p"
done
identity netem \
  "$t/heading/uplink $t/heading/loopback $t/command/downlink $t/link_config $t/netem/stats $t/events $t/lockstep/markers" \
  "$t/heading/raw $t/command/raw $t/run_start $t/lockstep/markers" "$all_partitions"
identity observer "" "$t/*" "$all_partitions"

chmod 0755 "$out"
echo "make-credentials.sh: credentials for robots ${robots} (netem, observer, robot-K, operator-K) in $out, valid $days days"
