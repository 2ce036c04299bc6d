#!/usr/bin/env bash
# Makes, in an empty directory, the DDS-Security credentials test_credentials.cpp checks:
# a good set for the participant "robot-1" and one file per bad variant. Fixed dates
# (openssl ca -startdate/-enddate) so the tests can pass in any `now` they need:
#   CAs          2020-01-01 .. 2040-01-01 (short_lived_ca: .. 2030-01-01)
#   participant  2021-01-01 .. 2035-01-01
#   grant        2021-01-01T00:00:00 .. 2030-01-01T00:00:00
#   tests/security/make_test_credentials.sh DIR
set -euo pipefail
dir="$1"
cd "$dir"

ca_config() {  # a minimal `openssl ca` of its own in directory $1
  mkdir -p "$1/issued"
  : >"$1/index.txt"
  echo 01 >"$1/serial"
  cat >"$1/ca.cnf" <<EOF
[ ca ]
default_ca = this_ca
[ this_ca ]
dir = $dir/$1
database = \$dir/index.txt
new_certs_dir = \$dir/issued
serial = \$dir/serial
default_md = sha256
policy = any_name
unique_subject = no
email_in_dn = no
[ any_name ]
countryName = optional
organizationName = optional
commonName = supplied
[ v3_ca ]
basicConstraints = critical, CA:true
subjectKeyIdentifier = hash
authorityKeyIdentifier = keyid:always
[ participant ]
basicConstraints = CA:false
keyUsage = critical, digitalSignature
EOF
}

ec_key() { openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:prime256v1 -out "$1" 2>/dev/null; }

make_ca() {  # $1 = name, $2 = end date; makes $1/cert.pem and $1/key.pem, self-signed
  ca_config "$1"
  ec_key "$1/key.pem"
  openssl req -new -key "$1/key.pem" -subj "/C=ES/O=ddmr test/CN=$1" -out "$1/req.pem"
  openssl ca -batch -notext -config "$1/ca.cnf" -selfsign -keyfile "$1/key.pem" -extensions v3_ca \
    -startdate 20200101000000Z -enddate "${2:-20400101000000Z}" -in "$1/req.pem" -out "$1/cert.pem" 2>/dev/null
}

issue() {  # $1 = CA, $2 = key, $3 = subject, $4 = cert out, then extra `openssl ca` options
  local ca="$1" key="$2" subject="$3" out="$4"
  shift 4
  openssl req -new -key "$key" -subj "$subject" -out "$out.req"
  openssl ca -batch -notext -config "$ca/ca.cnf" -cert "$ca/cert.pem" -keyfile "$ca/key.pem" \
    -extensions participant -startdate 20210101000000Z -enddate 20350101000000Z "$@" \
    -in "$out.req" -out "$out" 2>/dev/null
  rm "$out.req"
}

sign() {  # $1 = CA, $2 = XML in, $3 = S/MIME out, then extra `openssl smime` options
  local ca="$1" in="$2" out="$3"
  shift 3
  openssl smime -sign -in "$in" -signer "$ca/cert.pem" -inkey "$ca/key.pem" -out "$out" "$@"
}

permissions_xml() {  # $1 = subject name as Fast DDS reads it (RFC 2253 order)
  cat <<EOF
<?xml version="1.0" encoding="utf-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance">
  <permissions>
    <grant name="robot-1">
      <subject_name>$1</subject_name>
      <validity>
        <not_before>2021-01-01T00:00:00</not_before>
        <not_after>2030-01-01T00:00:00</not_after>
      </validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>230</max></id_range></domains>
        <publish><topics><topic>*</topic></topics></publish>
        <subscribe><topics><topic>*</topic></topics></subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
}

make_ca identity_ca
make_ca permissions_ca
make_ca other_ca
make_ca short_lived_ca 20300101000000Z

# The participant, and the variants of its identity.
subject="/C=ES/O=ddmr test/CN=robot-1"
ec_key key.pem
issue identity_ca key.pem "$subject" cert.pem
issue other_ca key.pem "$subject" cert_from_other_ca.pem
issue identity_ca key.pem "$subject" cert_sha384.pem -md sha384
ec_key key_of_another_cert.pem

cat >governance.xml <<'EOF'
<?xml version="1.0" encoding="utf-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>230</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
sign permissions_ca governance.xml governance.p7s -text
sign other_ca governance.xml governance_from_other_ca.p7s -text
sign permissions_ca governance.xml governance_not_text.p7s
printf '<?xml version="1.0"?>\n<dds><permissions/></dds>\n' >not_governance.xml
sign permissions_ca not_governance.xml governance_without_rules.p7s -text

permissions_xml "CN=robot-1,O=ddmr test,C=ES" >permissions.xml
sign permissions_ca permissions.xml permissions.p7s -text
# The same signed file with one date moved on: the signature no longer matches.
sed 's/2030-01-01T00:00:00/2099-01-01T00:00:00/' permissions.p7s >permissions_tampered.p7s
permissions_xml "CN=robot-2,O=ddmr test,C=ES" >permissions_robot_2.xml
sign permissions_ca permissions_robot_2.xml permissions_for_robot_2.p7s -text
# Signed, but no <permissions> in it: Fast DDS 2.9.1 dereferences a null element on it.
printf '<?xml version="1.0"?>\n<dds/>\n' >empty_permissions.xml
sign permissions_ca empty_permissions.xml permissions_empty.p7s -text
# The subject in the order `openssl x509 -subject` prints it: Fast DDS does not match it.
permissions_xml "C=ES, O=ddmr test, CN=robot-1" >permissions_reversed.xml
sign permissions_ca permissions_reversed.xml permissions_reversed_subject.p7s -text
