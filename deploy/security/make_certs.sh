#!/usr/bin/env bash
# Makes the DDS Security files of a run (README "Security"): an identity CA and a separate
# permissions CA; per role (learner, actor-0 … actor-N-1, monitor) an identity key and
# certificate, a permissions document signed by the permissions CA, and a Cyclone DDS
# configuration (deploy/cyclonedds-secure.xml filled in: loopback only, multicast off) to point
# CYCLONEDDS_URI at; and the governance document, signed too.
#
#   deploy/security/make_certs.sh <out-dir> [--actors=N] [--partition=GLOB] [--days=D]
#
# --actors (1): actor identities actor-0 … actor-N-1. --partition (*): the run ids (DDS
# partitions) the permissions allow, a glob. --days (365): certificate lifetime. Files already in
# <out-dir> are reused: run it again with a larger --actors to add actors to the same CAs. The
# documents and configurations are written anew each time. Keys are mode 600; keep the CA keys
# (*_ca.key) away from the hosts that run processes when it matters.
set -euo pipefail
src=$(cd "$(dirname "$0")/../.." && pwd)

out="" actors=1 partition="*" days=365
for arg in "$@"; do
  case "$arg" in
    --actors=*) actors="${arg#*=}" ;;
    --partition=*) partition="${arg#*=}" ;;
    --days=*) days="${arg#*=}" ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "make_certs.sh: unknown flag $arg (see --help)" >&2; exit 2 ;;
    *) [[ -n "$out" ]] && { echo "make_certs.sh: one output folder only (got $out and $arg)" >&2; exit 2; }
       out=$arg ;;
  esac
done
[[ -n "$out" ]] || { echo "make_certs.sh: give the output folder (see --help)" >&2; exit 2; }
if [[ ! "$actors" =~ ^[0-9]+$ ]] || ((actors > 1000)); then
  echo "make_certs.sh: --actors=$actors: give a number from 0 to 1000" >&2; exit 2
fi
if [[ ! "$days" =~ ^[0-9]+$ ]] || ((days < 1)); then
  echo "make_certs.sh: --days=$days: give a positive number of days" >&2; exit 2
fi
if [[ ! "$partition" =~ ^[A-Za-z0-9._*?-]{1,64}$ ]]; then
  echo "make_certs.sh: --partition=$partition: give a run id or a glob of A-Z a-z 0-9 . _ - * ?" >&2
  exit 2
fi
command -v openssl > /dev/null || { echo "make_certs.sh: openssl not found (apt-get install openssl)" >&2; exit 2; }
mkdir -p "$out"
out=$(cd "$out" && pwd)
umask 077

new_key() {  # file: an EC P-256 key (Cyclone's authentication takes RSA-2048 or P-256)
  [[ -s $1 ]] || openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$1" 2> /dev/null
}
new_ca() {  # name subject (no keyUsage: S/MIME verification wants the signer's to allow signing)
  new_key "$out/$1.key"
  [[ -s $out/$1.pem ]] || openssl req -x509 -new -key "$out/$1.key" -out "$out/$1.pem" \
    -days "$days" -subj "$2" -addext "basicConstraints=critical,CA:TRUE"
}
# The CAs' subjects carry a random serial, so that two CAs made by this script never look alike.
new_ca identity_ca "/O=MNDQ/OU=identity/CN=MNDQ identity CA $(openssl rand -hex 4)"
new_ca permissions_ca "/O=MNDQ/OU=permissions/CN=MNDQ permissions CA $(openssl rand -hex 4)"

sign() {  # in.xml out.p7s: S/MIME, signed by the permissions CA (what Cyclone's access control reads)
  openssl smime -sign -text -in "$1" -out "$2" -signer "$out/permissions_ca.pem" \
    -inkey "$out/permissions_ca.key"
}

# Governance (DDS Security 1.1, 9.4.1.2): authenticated participants only, protected
# discovery, liveliness and RTPS messages, and encrypted data on the project's topics. No rule
# covers other topics, so no participant may create one.
cat > "$out/governance.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>230</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>SIGN</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>mndq_*</topic_expression>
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
XML
sign "$out/governance.xml" "$out/governance.p7s"

topics_xml() {  # publish|subscribe partition topic...: one <publish>/<subscribe> element
  local kind=$1 where=$2; shift 2
  echo "        <$kind>"
  echo "          <topics>"
  for t in "$@"; do echo "            <topic>$t</topic>"; done
  echo "          </topics>"
  echo "          <partitions><partition>$where</partition></partitions>"
  echo "        </$kind>"
}

not_before=$(date -u -d '-1 day' +%Y-%m-%dT%H:%M:%S)
not_after=$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)
role() {  # name grant...: each grant "publish|subscribe partition topic..." (topics_xml)
  local name=$1 subject="CN=mndq-$1,O=MNDQ"
  new_key "$out/$name.key"
  if [[ ! -s $out/$name.pem ]]; then
    openssl req -new -key "$out/$name.key" -subj "/O=MNDQ/CN=mndq-$name" -out "$out/$name.csr"
    openssl x509 -req -in "$out/$name.csr" -CA "$out/identity_ca.pem" -CAkey "$out/identity_ca.key" \
      -CAcreateserial -days "$days" -out "$out/$name.pem" 2> /dev/null
    rm -f "$out/$name.csr"
  fi
  {
    echo '<?xml version="1.0" encoding="UTF-8"?>'
    echo '<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"'
    echo '     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">'
    echo '  <permissions>'
    echo "    <grant name=\"mndq-$name\">"
    echo "      <subject_name>$subject</subject_name>"
    echo "      <validity><not_before>$not_before</not_before><not_after>$not_after</not_after></validity>"
    echo '      <allow_rule>'
    echo '        <domains><id_range><min>0</min><max>230</max></id_range></domains>'
    local grant words
    for grant in "${@:2}"; do
      read -r -a words <<< "$grant"  # split, not globbed (partitions hold *)
      topics_xml "${words[@]}"
    done
    echo '      </allow_rule>'
    echo '      <default>DENY</default>'
    echo '    </grant>'
    echo '  </permissions>'
    echo '</dds>'
  } > "$out/$name.permissions.xml"
  sign "$out/$name.permissions.xml" "$out/$name.permissions.p7s"
  sed -e "s|@IDENTITY_CA@|file:$out/identity_ca.pem|" -e "s|@CERTIFICATE@|file:$out/$name.pem|" \
    -e "s|@PRIVATE_KEY@|file:$out/$name.key|" -e "s|@PERMISSIONS_CA@|file:$out/permissions_ca.pem|" \
    -e "s|@GOVERNANCE@|file:$out/governance.p7s|" -e "s|@PERMISSIONS@|file:$out/$name.permissions.p7s|" \
    "$src/deploy/cyclonedds-secure.xml" > "$out/$name.xml"
}

# Who may do what (proto/README.md "Topics" and "Identity"): only the learner writes
# configuration, tables and stats and reads transitions (and configuration, tables and table
# deltas: the run's other learners, a standby's state, which follows the deltas); actor i writes transitions in its own partition of the run only (<run>.actor-<i>,
# so that the learner knows from DDS which actor a writer speaks for) and reads configuration
# and tables; the monitor only reads stats and the configuration (its screen's header and limits).
role learner "publish $partition mndq_config mndq_tables mndq_table_deltas mndq_stats" \
  "subscribe $partition mndq_config mndq_tables mndq_table_deltas" \
  "subscribe $partition.actor-* mndq_transitions"
for ((i = 0; i < actors; i++)); do
  role "actor-$i" "publish $partition.actor-$i mndq_transitions" \
    "subscribe $partition mndq_config mndq_tables mndq_table_deltas"
done
role monitor "subscribe $partition mndq_stats mndq_config"
chmod 644 "$out"/*.pem "$out"/*.xml "$out"/*.p7s
echo "make_certs.sh: $out: CAs, governance, learner, $actors actor(s), monitor (partition $partition)"
