#!/usr/bin/env bash
# make-keystore.sh OUTDIR [--processes twin,bridge,ik,planner,mission,ttctl,record] [--domains MIN-MAX]
#                         [--days N] [--ca-subject-prefix TEXT] [--source-profile FILE]
#                         [--metadata-protection ENCRYPT|SIGN|NONE]
#
# Makes the keystore of the `secure` profile (DDS Security: PKI-DH authentication, Access-Permissions,
# AES-GCM-GMAC encryption) in OUTDIR:
#   ca/identity_ca.{pem,key}       identity CA: signs the participants' certificates
#   ca/permissions_ca.{pem,key}    permissions CA: signs governance and permissions (a separate CA, so a leaked
#                                  identity CA key cannot grant anyone the right to write commands)
#   governance.xml, governance.p7s the domain rules (S/MIME signed by the permissions CA)
#   NAME/cert.pem, NAME/key.pem    one ECDSA P-256 identity per process (key mode 0600)
#   NAME/permissions.xml, .p7s     that process's grants per topic (signed by the permissions CA)
#   secure.xml                     Fast DDS profiles: participant tt_secure_NAME per process (absolute file://
#                                  paths) plus the per-topic QoS copied from deploy/profiles/local.xml
#
# Idempotent: existing CAs and keys are kept (a certificate is reissued only when it is missing, expires within
# 30 days, or was not issued by the CA in OUTDIR); governance, permissions and secure.xml are rewritten and
# re-signed every run, so a change of the matrix below takes effect by running the script again. Rotation:
# see deploy/security/README.md. Never commit OUTDIR: it holds private keys.
set -euo pipefail
umask 077

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
die() { echo "make-keystore: $*" >&2; exit 2; }

# ----------------------------------------------------------------------------------------------------------
# The permission matrix (DESIGN.md §2 and the code of each process). publish/subscribe: space-separated topic
# names or fnmatch patterns; every process also publishes tt/health (tt::dds::Node). Nothing else is allowed:
# each grant ends in <default>DENY</default>.
declare -A cn=(
  [twin]=tt-twin [bridge]=tt-bridge [ik]=tt-ik [planner]=tt-planner [mission]=tt-mission
  [ttctl]=ttctl [record]=tt-record [replay]=tt-replay
)
declare -A publishes=(
  [twin]="tt/rig/description tt/rig/state tt/twin/truth"
  [bridge]="tt/rig/description tt/rig/state"
  [ik]="tt/ik/command tt/ik/status"
  [planner]="tt/plan/setpoint tt/plan/goal_status"
  [mission]="tt/plan/goal tt/rig/control"
  [ttctl]="tt/plan/goal tt/rig/control"
  [record]=""
  # tt-replay re-publishes recordings for analysis and replay tests; it is not in the default set, and the
  # command and rig topics stay out of its grant: a recording must never move a rig on a secured network.
  [replay]="tt/plan/goal tt/plan/goal_status tt/plan/setpoint tt/ik/status tt/twin/truth"
)
declare -A subscribes=(
  [twin]="tt/ik/command tt/rig/control"
  [bridge]="tt/ik/command tt/rig/control"
  [ik]="tt/plan/setpoint tt/rig/description"
  [planner]="tt/plan/goal tt/rig/description tt/rig/state tt/health"
  [mission]="tt/rig/description tt/rig/state tt/twin/truth tt/plan/setpoint tt/ik/command tt/ik/status tt/plan/goal_status"
  [ttctl]="tt/*"
  [record]="tt/*"
  [replay]=""
)
# ----------------------------------------------------------------------------------------------------------

usage() { sed -n '2,4p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }

outdir="" processes="twin,bridge,ik,planner,mission,ttctl,record" domains="0-232" days=730
ca_prefix="tensegrity-twin" source_profile="$here/../profiles/local.xml" metadata=NONE
while [ $# -gt 0 ]; do
  case "$1" in
    --processes) [ $# -ge 2 ] || usage; processes="$2"; shift 2 ;;
    --domains) [ $# -ge 2 ] || usage; domains="$2"; shift 2 ;;
    --days) [ $# -ge 2 ] || usage; days="$2"; shift 2 ;;
    --ca-subject-prefix) [ $# -ge 2 ] || usage; ca_prefix="$2"; shift 2 ;;
    --source-profile) [ $# -ge 2 ] || usage; source_profile="$2"; shift 2 ;;
    --metadata-protection) [ $# -ge 2 ] || usage; metadata="$2"; shift 2 ;;
    -h|--help) usage ;;
    -*) die "unknown option $1" ;;
    *) [ -z "$outdir" ] || die "one OUTDIR only (got '$outdir' and '$1')"; outdir="$1"; shift ;;
  esac
done
[ -n "$outdir" ] || usage
command -v openssl >/dev/null || die "openssl is not installed (deploy/setup.sh installs it)"
[[ "$domains" =~ ^([0-9]+)-([0-9]+)$ ]] || die "--domains must be MIN-MAX, e.g. 0-232"
domain_min="${BASH_REMATCH[1]}" domain_max="${BASH_REMATCH[2]}"
{ [ "$domain_min" -le "$domain_max" ] && [ "$domain_max" -le 232 ]; } || die "--domains: need MIN <= MAX <= 232"
[[ "$days" =~ ^[0-9]+$ ]] && [ "$days" -ge 31 ] || die "--days must be a whole number >= 31"
[[ "$metadata" =~ ^(ENCRYPT|SIGN|NONE)$ ]] || die "--metadata-protection must be ENCRYPT, SIGN or NONE"
[ -f "$source_profile" ] || die "--source-profile $source_profile does not exist"
grep -q 'per-topic QoS' "$source_profile" || die "$source_profile has no '<!-- ... per-topic QoS ... -->' block to copy"

IFS=',' read -r -a names <<<"$processes"
[ ${#names[@]} -gt 0 ] || die "--processes is empty"
for n in "${names[@]}"; do
  [ -n "${cn[$n]+x}" ] || die "unknown process '$n' (known: ${!cn[*]}); add it to the matrix at the top of $0"
done

mkdir -p "$outdir/ca"
outdir="$(cd "$outdir" && pwd)"
ca="$outdir/ca"

# OpenSSL config of the CAs and leaf certificates (extensions PKI-DH expects: a CA with basicConstraints CA,
# leaves that are not CAs and may sign, for the handshake's signatures).
cnf="$ca/openssl.cnf"
cat >"$cnf" <<'EOF'
[req]
distinguished_name = dn
prompt = no
[dn]
[ca_ext]
basicConstraints = critical, CA:TRUE
keyUsage = critical, keyCertSign, cRLSign, digitalSignature
subjectKeyIdentifier = hash
[leaf_ext]
basicConstraints = critical, CA:FALSE
keyUsage = critical, digitalSignature, keyAgreement
subjectKeyIdentifier = hash
authorityKeyIdentifier = keyid
EOF

new_key() { openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -pkeyopt ec_param_enc:named_curve \
              -out "$1" 2>/dev/null; chmod 600 "$1"; }

make_ca() {  # make_ca BASENAME SUBJECT
  local base="$ca/$1"
  if [ -f "$base.pem" ] && [ -f "$base.key" ] && openssl x509 -in "$base.pem" -noout -checkend $((30 * 86400)) >/dev/null; then
    return 0
  fi
  new_key "$base.key"
  openssl req -new -x509 -config "$cnf" -extensions ca_ext -key "$base.key" -sha256 -days $((days * 5)) \
    -subj "$2" -set_serial "0x$(openssl rand -hex 16)" -out "$base.pem"
  chmod 644 "$base.pem"
  echo "make-keystore: new CA $base.pem ($2)" >&2
}
make_ca identity_ca "/O=$ca_prefix/CN=$ca_prefix identity CA"
make_ca permissions_ca "/O=$ca_prefix/CN=$ca_prefix permissions CA"

# S/MIME signature as Access-Permissions reads it (text/plain content, signer's certificate included).
smime_sign() {  # smime_sign IN OUT
  openssl smime -sign -text -in "$1" -out "$2.tmp" -signer "$ca/permissions_ca.pem" -inkey "$ca/permissions_ca.key"
  mv "$2.tmp" "$2"; chmod 644 "$2"
}

# Governance: no unauthenticated participant, join access control, everything about the domain encrypted.
# Metadata protection (per-endpoint keys on each submessage) is NONE by default: rtps_protection ENCRYPT already
# encrypts and authenticates every whole RTPS message, submessage headers included, and the extra layer
# measured +0.25-0.5 ms per loop turn and about twice the CPU (README.md, "The cost").
cat >"$outdir/governance.xml" <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<!-- Generated by deploy/security/make-keystore.sh: edit the script, not this file. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains>
        <id_range><min>$domain_min</min><max>$domain_max</max></id_range>
      </domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>tt/*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>$metadata</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
        <!-- Any other topic (benchmarks, tools): still access-controlled and encrypted; no grant names one
             except where the matrix does, so default DENY keeps them closed. -->
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>$metadata</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
chmod 644 "$outdir/governance.xml"
smime_sign "$outdir/governance.xml" "$outdir/governance.p7s"

not_before="$(date -u +%Y-%m-%dT%H:%M:%S -d '1 day ago')"
not_after="$(date -u +%Y-%m-%dT%H:%M:%S -d "$days days")"

topics_xml() {  # topics_xml "a b c" INDENT
  local t
  for t in $1; do printf '%s<topic>%s</topic>\n' "$2" "$t"; done
}

for n in "${names[@]}"; do
  dir="$outdir/$n"
  mkdir -p "$dir"
  subject="/O=$ca_prefix/CN=${cn[$n]}"
  # Reissue when missing, about to expire, or not from this CA (a CA that was rotated).
  if ! { [ -f "$dir/cert.pem" ] && [ -f "$dir/key.pem" ] &&
         openssl x509 -in "$dir/cert.pem" -noout -checkend $((30 * 86400)) >/dev/null &&
         openssl verify -CAfile "$ca/identity_ca.pem" "$dir/cert.pem" >/dev/null 2>&1; }; then
    [ -f "$dir/key.pem" ] || new_key "$dir/key.pem"
    openssl req -new -config "$cnf" -key "$dir/key.pem" -subj "$subject" -out "$dir/cert.csr"
    openssl x509 -req -in "$dir/cert.csr" -CA "$ca/identity_ca.pem" -CAkey "$ca/identity_ca.key" \
      -set_serial "0x$(openssl rand -hex 16)" -days "$days" -sha256 -extfile "$cnf" -extensions leaf_ext \
      -out "$dir/cert.pem" 2>/dev/null
    rm -f "$dir/cert.csr"
    chmod 644 "$dir/cert.pem"
    echo "make-keystore: new certificate $dir/cert.pem ($subject)" >&2
  fi
  chmod 600 "$dir/key.pem"
  # The grant's subject must equal the certificate's subject as Fast DDS prints it (RFC 2253 order).
  grant_subject="$(openssl x509 -in "$dir/cert.pem" -noout -subject -nameopt RFC2253 | sed 's/^subject=//')"
  {
    cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<!-- Generated by deploy/security/make-keystore.sh: edit the matrix in the script, not this file. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="${cn[$n]}">
      <subject_name>$grant_subject</subject_name>
      <validity>
        <not_before>$not_before</not_before>
        <not_after>$not_after</not_after>
      </validity>
      <allow_rule>
        <domains>
          <id_range><min>$domain_min</min><max>$domain_max</max></id_range>
        </domains>
        <publish>
          <topics>
EOF
    topics_xml "tt/health ${publishes[$n]}" "            "
    cat <<EOF
          </topics>
        </publish>
EOF
    if [ -n "${subscribes[$n]}" ]; then
      cat <<EOF
        <subscribe>
          <topics>
EOF
      topics_xml "${subscribes[$n]}" "            "
      cat <<EOF
          </topics>
        </subscribe>
EOF
    fi
    cat <<EOF
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  } >"$dir/permissions.xml.tmp"
  mv "$dir/permissions.xml.tmp" "$dir/permissions.xml"
  chmod 644 "$dir/permissions.xml"
  smime_sign "$dir/permissions.xml" "$dir/permissions.p7s"
done

# secure.xml: local.xml's transports and topic QoS, one participant profile per process.
participant_xml() {  # participant_xml NAME
  local d="$outdir/$1"
  cat <<EOF
    <participant profile_name="tt_secure_$1">
      <rtps>
        <name>tt</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>tt_udp_loopback</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>3</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
        <propertiesPolicy>
          <properties>
            <property><name>dds.sec.auth.plugin</name><value>builtin.PKI-DH</value></property>
            <property><name>dds.sec.auth.builtin.PKI-DH.identity_ca</name><value>file://$ca/identity_ca.pem</value></property>
            <property><name>dds.sec.auth.builtin.PKI-DH.identity_certificate</name><value>file://$d/cert.pem</value></property>
            <property><name>dds.sec.auth.builtin.PKI-DH.private_key</name><value>file://$d/key.pem</value></property>
            <property><name>dds.sec.access.plugin</name><value>builtin.Access-Permissions</value></property>
            <property><name>dds.sec.access.builtin.Access-Permissions.permissions_ca</name><value>file://$ca/permissions_ca.pem</value></property>
            <property><name>dds.sec.access.builtin.Access-Permissions.governance</name><value>file://$outdir/governance.p7s</value></property>
            <property><name>dds.sec.access.builtin.Access-Permissions.permissions</name><value>file://$d/permissions.p7s</value></property>
            <property><name>dds.sec.crypto.plugin</name><value>builtin.AES-GCM-GMAC</value></property>
          </properties>
        </propertiesPolicy>
      </rtps>
    </participant>
EOF
}

{
  cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<!--
  The \`secure\` profile (DESIGN.md §5), generated by deploy/security/make-keystore.sh for the keystore in
  $outdir. Do not edit: run the script again.
  Participants tt_secure_NAME (${names[*]}): the transport of local.xml's tt_local (UDPv4 on 127.0.0.1 only,
  unicast discovery) plus DDS Security (PKI-DH, Access-Permissions, AES-GCM-GMAC) with NAME's certificate
  and permissions. For other interfaces, change the transport here and keep the security properties.
  The per-topic QoS below is copied from $(realpath "$source_profile").
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>tt_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
        <maxInitialPeersRange>32</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>

EOF
  for n in "${names[@]}"; do participant_xml "$n"; done
  echo
  # From the per-topic comment to the end of the profiles, verbatim.
  sed -n '/per-topic QoS/,/<\/profiles>/p' "$source_profile"
  echo '</dds>'
} >"$outdir/secure.xml.tmp"
mv "$outdir/secure.xml.tmp" "$outdir/secure.xml"
chmod 644 "$outdir/secure.xml"
chmod 755 "$outdir" "$ca" 2>/dev/null || true
for n in "${names[@]}"; do chmod 755 "$outdir/$n"; done

echo "$outdir/secure.xml"
