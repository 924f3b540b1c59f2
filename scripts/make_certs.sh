#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# A PKI and DDS Security documents for teleop-dds (Fast DDS built-in plugins: PKI-DH
# authentication, Access-Permissions access control, AES-GCM-GMAC cryptography).
#
#   scripts/make_certs.sh OUT_DIR [--domain N|N-M (0)] [--partition NAME] [--test-identities]
#                         [--protection origin|encrypt (origin)] [--days N (3650)] [--force]
#
# Writes into OUT_DIR (created if needed; see docs/security.md for what each host gets):
#   ca.pem, ca.key              the teleop CA (ECDSA P-256), identity CA and permissions CA in
#                               one. ca.key signs everything below: keep it off the robots.
#   governance.xml, .p7s        the domain rules (and the copy signed by the CA, S/MIME)
#   <id>/cert.pem, key.pem      an identity issued by the CA, for id = master, slave, recorder,
#                               operator (teleop_ctl)
#   <id>/permissions.xml, .p7s  what that identity may publish and subscribe (signed by the CA),
#                               on DDS domain N only (--domain; N-M: that range, for test rigs)
#   <id>.xml                    a ready Fast DDS profile for that identity: the participant
#                               profile "teleop_participant" of config/fastdds/loopback.xml
#                               (UDPv4 on 127.0.0.1 only, no multicast, no SHM) plus the security
#                               properties with absolute file: URIs. Use it with --dds-profile.
# --partition NAME   every grant requires the DDS partition "teleop.pair.NAME" (the pair's
#                    partition, --pair NAME on the nodes; an entity in another is refused).
#                    NAME: [A-Za-z0-9_-], 1-32. Without it the grants allow any pair's
#                    partition ("teleop.pair.*") and nothing outside the pairs.
# --test-identities  also the identities of tests/integration/test_security.py, never needed
#                    by a deployment:
#   intruder/, intruder.xml     a valid identity whose permissions publish nothing
#   rogue_ca/ca.pem, ca.key     a second, unrelated CA, with its own signed governance.p7s
#   rogue/...  , rogue.xml      an identity of that other CA (same subject name as master, full
#                               permissions under its own CA): what an attacker with its own PKI has
# --protection encrypt  the former governance (ENCRYPT without origin authentication), only to
#                    measure what origin authentication costs (scripts/bench.sh); not for use.
#
# Idempotent: existing keys and certificates are kept while they verify against their CA (and
# the key matches); documents are re-signed only when their content changed. --force issues
# everything anew. Needs openssl (one-line error and exit 1 without it); bad arguments exit 2.
set -euo pipefail

die() { echo "make_certs.sh: $1" >&2; exit "${2:-1}"; }

out=""
days=3650
force=0
domain_min=0
domain_max=0
partition=""
test_ids=0
protection=origin
while (( $# )); do
  case $1 in
    --days) [[ $# -ge 2 && $2 =~ ^[1-9][0-9]{0,4}$ ]] || die "--days needs a number of days" 2
            days=$2; shift ;;
    --domain)
      [[ $# -ge 2 && $2 =~ ^([0-9]{1,3})(-([0-9]{1,3}))?$ ]] ||
        die "--domain needs a DDS domain id N or a range N-M (0-232)" 2
      domain_min=$((10#${BASH_REMATCH[1]}))
      domain_max=$((10#${BASH_REMATCH[3]:-${BASH_REMATCH[1]}}))
      (( domain_max <= 232 && domain_min <= domain_max )) ||
        die "--domain '$2' is not a DDS domain id or range within 0-232" 2
      shift ;;
    --partition)
      [[ $# -ge 2 && $2 =~ ^[A-Za-z0-9_-]{1,32}$ ]] ||
        die "--partition needs a pair name of 1-32 characters [A-Za-z0-9_-]" 2
      partition=$2; shift ;;
    --test-identities) test_ids=1 ;;
    --protection)
      [[ $# -ge 2 && ( $2 == origin || $2 == encrypt ) ]] ||
        die "--protection needs 'origin' or 'encrypt'" 2
      protection=$2; shift ;;
    --force) force=1 ;;
    -h|--help) sed -n '3,33p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) die "unknown option '$1' (see --help)" 2 ;;
    *) [[ -z $out ]] || die "one OUT_DIR only (got '$out' and '$1')" 2
       out=$1 ;;
  esac
  shift
done
[[ -n $out ]] || die "usage: make_certs.sh OUT_DIR [--domain N|N-M] [--partition NAME] [--test-identities] [--protection origin|encrypt] [--days N] [--force]" 2
command -v openssl >/dev/null 2>&1 ||
  die "openssl not found (Debian: apt-get install openssl)"
mkdir -p "$out" || die "cannot create '$out'"
out=$(cd "$out" && pwd)
# The paths go into XML text and file: URIs unescaped.
[[ $out != *[\&\<\>\"\'\ ]* ]] || die "OUT_DIR '$out' must not contain spaces, quotes, & < or >" 2

umask 077
log() { echo "make_certs.sh: $*"; }
quiet() {  # run openssl quietly; on failure print its message in one line
  local msg
  if ! msg=$("$@" 2>&1 >/dev/null); then
    die "$(basename "$1") $2 failed: $(echo "$msg" | tr '\n' ' ' | cut -c1-300)"
  fi
}

new_key() { quiet openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$1"; }

# make_ca DIR SUBJECT
make_ca() {
  local dir=$1 subj=$2
  mkdir -p "$dir"
  if (( !force )) && [[ -s $dir/ca.key && -s $dir/ca.pem ]] &&
     openssl x509 -in "$dir/ca.pem" -noout -checkend 86400 >/dev/null 2>&1; then
    return
  fi
  new_key "$dir/ca.key"
  quiet openssl req -x509 -new -key "$dir/ca.key" -sha256 -days "$days" -subj "$subj" \
    -addext "basicConstraints=critical,CA:TRUE" \
    -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature" -out "$dir/ca.pem"
  chmod 644 "$dir/ca.pem"
  log "issued CA $subj ($dir/ca.pem)"
  # A new CA invalidates what the old one signed.
  rm -f "$dir"/*.p7s
}

pubkey() { openssl pkey -in "$1" -pubout 2>/dev/null || true; }
certkey() { openssl x509 -in "$1" -noout -pubkey 2>/dev/null || true; }

# make_identity DIR SUBJECT CA_DIR
make_identity() {
  local dir=$1 subj=$2 ca=$3
  mkdir -p "$dir"
  if (( !force )) && [[ -s $dir/key.pem && -s $dir/cert.pem ]] &&
     openssl verify -CAfile "$ca/ca.pem" "$dir/cert.pem" >/dev/null 2>&1 &&
     openssl x509 -in "$dir/cert.pem" -noout -checkend 86400 >/dev/null 2>&1 &&
     [[ "$(pubkey "$dir/key.pem")" == "$(certkey "$dir/cert.pem")" ]]; then
    return
  fi
  new_key "$dir/key.pem"
  quiet openssl req -new -key "$dir/key.pem" -subj "$subj" -out "$dir/cert.csr"
  printf '%s\n' "basicConstraints=critical,CA:FALSE" \
    "keyUsage=critical,digitalSignature,keyAgreement" >"$dir/cert.ext"
  quiet openssl x509 -req -in "$dir/cert.csr" -CA "$ca/ca.pem" -CAkey "$ca/ca.key" -sha256 \
    -days "$days" -set_serial "0x$(openssl rand -hex 16)" -extfile "$dir/cert.ext" \
    -out "$dir/cert.pem"
  rm -f "$dir/cert.csr" "$dir/cert.ext" "$dir/permissions.p7s"
  chmod 644 "$dir/cert.pem"
  log "issued $subj by $(openssl x509 -in "$ca/ca.pem" -noout -subject | sed 's/^subject=//')"
}

# sign XML P7S CA_DIR: S/MIME-sign XML into P7S unless P7S already verifies and holds XML.
sign() {
  local xml=$1 p7s=$2 ca=$3 held
  if [[ -s $p7s ]] && held=$(openssl smime -verify -text -in "$p7s" -CAfile "$ca/ca.pem" \
                              2>/dev/null | tr -d '\r') && [[ "$held" == "$(cat "$xml")" ]]; then
    return
  fi
  quiet openssl smime -sign -text -in "$xml" -out "$p7s" -signer "$ca/ca.pem" \
    -inkey "$ca/ca.key"
  chmod 644 "$p7s"
  log "signed $(basename "$xml") -> $p7s"
}

# write_if_changed FILE (content on stdin): keeps the file (and its mtime) when equal.
write_if_changed() {
  local tmp
  tmp=$(mktemp "$1.XXXXXX")
  cat >"$tmp"
  chmod 644 "$tmp"
  if [[ -f $1 ]] && cmp -s "$tmp" "$1"; then rm -f "$tmp"; else mv -f "$tmp" "$1"; fi
}

iso_date() {  # openssl's notBefore/notAfter of a cert -> the permissions' xs:dateTime
  date -u -d "$(openssl x509 -in "$1" -noout "-$2" | cut -d= -f2-)" +%Y-%m-%dT%H:%M:%S
}

# The protection kind of the teleop topics' submessages and of discovery and liveliness.
# ENCRYPT_WITH_ORIGIN_AUTHENTICATION: besides the writer's key, which every matched reader
# holds, each submessage carries one MAC per receiving participant with a key only that
# receiver and the sender share, so one legitimate reader (the recorder) cannot pass a
# submessage it made off as the master's to the slave. Payloads (data_protection_kind) have no
# origin-authenticated kind in DDS Security: ENCRYPT, carried inside that submessage.
case $protection in
  origin) sub_kind=ENCRYPT_WITH_ORIGIN_AUTHENTICATION ;;
  encrypt) sub_kind=ENCRYPT ;;
esac

governance_xml() {
  cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<!--
  teleop-dds domain governance (written by scripts/make_certs.sh --protection $protection,
  signed by the permissions CA). The rules for every domain (0-232; which domain an identity may
  use is its permissions' business): only participants authenticated by the identity CA join
  (no unauthenticated participants, join checked against their permissions); discovery and
  liveliness $sub_kind. Topics teleop/*: discovered only over the secure channel, read and write
  checked against each participant's permissions, every submessage (data, heartbeats, acknacks,
  gaps) $sub_kind, every payload ENCRYPT. A topic matching no rule here cannot be created.
  rtps_protection_kind is NONE on purpose: with ENCRYPT (or SIGN), Debian's Fast DDS 2.9.1
  (built with statistics and assertions) aborts a sender whose grouped datagram fills up
  ("add_statistics_submessage: Assertion msg->max_size >= msg->length +
  statistics_submessage_length failed"; measured in docs/security.md): it does not reserve
  room for the whole-message encryption overhead. The topic and discovery protection above
  cover every endpoint submessage; what whole-message protection would add is the RTPS header
  and INFO_TS/INFO_DST. See docs/security.md.
-->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains>
        <id_range><min>0</min><max>232</max></id_range>
      </domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>$sub_kind</discovery_protection_kind>
      <liveliness_protection_kind>$sub_kind</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>teleop/*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>$sub_kind</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
}

# topics_block publish|subscribe PATTERN...
topics_block() {
  local kind=$1 t
  shift
  echo "        <$kind>"
  echo "          <topics>"
  for t in "$@"; do echo "            <topic>$t</topic>"; done
  echo "          </topics>"
  # The grant holds only for entities in a pair's partition: with --partition exactly that
  # pair's, otherwise any pair's (the nodes always put their entities in teleop.pair.<NAME>).
  echo "          <partitions>"
  echo "            <partition>teleop.pair.${partition:-*}</partition>"
  echo "          </partitions>"
  echo "        </$kind>"
}

# The permissions' domains (--domain): one id, or a range.
domains_xml() {
  if (( domain_min == domain_max )); then
    echo "          <id>$domain_min</id>"
  else
    echo "          <id_range><min>$domain_min</min><max>$domain_max</max></id_range>"
  fi
}
domain_text=$domain_min
(( domain_min == domain_max )) || domain_text="$domain_min-$domain_max"
partition_text="in partition teleop.pair.${partition:-*} only"

# permissions_xml ID SUBJECT CERT RULES_FUNCTION
permissions_xml() {
  local id=$1 subject=$2 cert=$3 rules=$4
  cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<!-- teleop-dds permissions of '$id' (written by scripts/make_certs.sh, signed by the
     permissions CA). Valid as long as its certificate; on DDS domain $domain_text only
     $partition_text; anything not allowed is denied. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="teleop_$id">
      <subject_name>$subject</subject_name>
      <validity>
        <not_before>$(iso_date "$cert" startdate)</not_before>
        <not_after>$(iso_date "$cert" enddate)</not_after>
      </validity>
      <allow_rule>
        <domains>
$(domains_xml)
        </domains>
$($rules)
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
}

# Each identity publishes only its own topics. The nodes also read the recorder's status (for
# --wait-for-recorder); the recorder reads everything and publishes only that status.
rules_master() {
  topics_block publish 'teleop/master_*'
  topics_block subscribe 'teleop/slave_*' 'teleop/recorder_status' 'teleop/operator_command'
}
rules_slave() {
  topics_block publish 'teleop/slave_*'
  topics_block subscribe 'teleop/master_*' 'teleop/recorder_status'
}
# The operator's console (teleop_ctl): commands to the master, and its telemetry for `status`.
rules_operator() {
  topics_block publish 'teleop/operator_command'
  topics_block subscribe 'teleop/master_telemetry'
}
rules_recorder() {
  topics_block publish 'teleop/recorder_status'
  topics_block subscribe 'teleop/*'
}
rules_intruder() { topics_block subscribe 'teleop/*_status'; }  # joins, reads status, publishes nothing
rules_rogue() {
  topics_block publish 'teleop/*'
  topics_block subscribe 'teleop/*'
}

# profile_xml ID CA_DIR ID_DIR GOVERNANCE_P7S: the Fast DDS profile of one identity.
profile_xml() {
  local id=$1 ca=$2 dir=$3 gov=$4 extra_transport="" extra_builtin=""
  if [[ $id == recorder || $id == operator ]]; then
    # As tools/teleop_record/recorder_loopback.xml: announce every 100 ms so a node started
    # after the recorder (or a running node, by teleop_ctl) is matched at once, and larger
    # socket buffers (all topics, one port).
    extra_transport="
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>"
    extra_builtin="
          <discovery_config>
            <leaseAnnouncement><sec>0</sec><nanosec>100000000</nanosec></leaseAnnouncement>
          </discovery_config>"
  fi
  cat <<EOF
<?xml version="1.0" encoding="UTF-8" ?>
<!--
  teleop-dds secure profile of '$id' (written by scripts/make_certs.sh). The participant profile
  "teleop_participant" of config/fastdds/loopback.xml (UDPv4 bound to 127.0.0.1 only, unicast
  discovery through initial peers on 127.0.0.1, no multicast, no shared memory, built-in
  transports off) plus DDS Security: PKI-DH authentication, Access-Permissions, AES-GCM-GMAC.
    ${id}_node/teleop_record ... --dds-profile $out/$id.xml
  For hosts on a LAN see config/fastdds/secure_lan.xml and docs/security.md.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>teleop_udp_loopback_secure</transport_id>
        <type>UDPv4</type>$extra_transport
        <maxInitialPeersRange>16</maxInitialPeersRange>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="teleop_participant" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>teleop_udp_loopback_secure</transport_id>
        </userTransports>
        <defaultUnicastLocatorList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </defaultUnicastLocatorList>
        <builtin>$extra_builtin
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
        <propertiesPolicy>
          <properties>
            <property>
              <name>dds.sec.auth.plugin</name>
              <value>builtin.PKI-DH</value>
            </property>
            <property>
              <name>dds.sec.auth.builtin.PKI-DH.identity_ca</name>
              <value>file://$ca/ca.pem</value>
            </property>
            <property>
              <name>dds.sec.auth.builtin.PKI-DH.identity_certificate</name>
              <value>file://$dir/cert.pem</value>
            </property>
            <property>
              <name>dds.sec.auth.builtin.PKI-DH.private_key</name>
              <value>file://$dir/key.pem</value>
            </property>
            <property>
              <name>dds.sec.access.plugin</name>
              <value>builtin.Access-Permissions</value>
            </property>
            <property>
              <name>dds.sec.access.builtin.Access-Permissions.permissions_ca</name>
              <value>file://$ca/ca.pem</value>
            </property>
            <property>
              <name>dds.sec.access.builtin.Access-Permissions.governance</name>
              <value>file://$gov</value>
            </property>
            <property>
              <name>dds.sec.access.builtin.Access-Permissions.permissions</name>
              <value>file://$dir/permissions.p7s</value>
            </property>
            <property>
              <name>dds.sec.crypto.plugin</name>
              <value>builtin.AES-GCM-GMAC</value>
            </property>
          </properties>
        </propertiesPolicy>
      </rtps>
    </participant>
  </profiles>
</dds>
EOF
}

# The CA (and, for the tests, a rogue one) and the governance each signs.
make_ca "$out" "/C=XX/O=teleop-dds/CN=teleop-dds CA"
governance_xml | write_if_changed "$out/governance.xml"
sign "$out/governance.xml" "$out/governance.p7s" "$out"
specs=(master:"$out":"$out/governance.p7s" slave:"$out":"$out/governance.p7s"
       recorder:"$out":"$out/governance.p7s" operator:"$out":"$out/governance.p7s")
if (( test_ids )); then
  make_ca "$out/rogue_ca" "/C=XX/O=teleop-dds/CN=teleop-dds CA"  # same name, other key
  sign "$out/governance.xml" "$out/rogue_ca/governance.p7s" "$out/rogue_ca"
  specs+=(intruder:"$out":"$out/governance.p7s"
          rogue:"$out/rogue_ca":"$out/rogue_ca/governance.p7s")
fi

# id:ca_dir:governance. Subjects are written in RFC 4514 order (most specific first), the
# form Fast DDS compares against the permissions' subject_name.
ids=()
for spec in "${specs[@]}"; do
  IFS=: read -r id ca gov <<<"$spec"
  ids+=("$id.xml")
  cn=$id
  [[ $id == rogue ]] && cn=master  # impersonates master's name; only the CA differs
  make_identity "$out/$id" "/C=XX/O=teleop-dds/CN=$cn" "$ca"
  permissions_xml "$id" "CN=$cn,O=teleop-dds,C=XX" "$out/$id/cert.pem" "rules_$id" |
    write_if_changed "$out/$id/permissions.xml"
  sign "$out/$id/permissions.xml" "$out/$id/permissions.p7s" "$ca"
  profile_xml "$id" "$ca" "$out/$id" "$gov" | write_if_changed "$out/$id.xml"
  chmod 600 "$out/$id/key.pem"
done
chmod 600 "$out/ca.key"
if (( test_ids )); then chmod 600 "$out/rogue_ca/ca.key"; fi
log "ready in $out (profiles: ${ids[*]}; domain $domain_text${partition:+, partition teleop.pair.$partition}; protection $protection)"
