#!/usr/bin/env bash
# DDS Security for dualpose, with openssl only: a test PKI (an identity CA and a permissions CA),
# the signed governance document, and identities with signed permissions documents.
#
#   bash deploy/security/make-pki.sh DIR                     # CAs, governance, and the identities
#                                                            # service, client, reader
#   bash deploy/security/make-pki.sh DIR issue NAME ROLE     # one more identity in DIR/NAME, signed
#                                                            # by DIR's CAs; ROLE: see below
#
# Roles (README "Security"), each granted exactly the topics it uses; anything not granted is
# denied:
#   service     publishes <prefix>pose/*, <prefix>status and <prefix>status2, reads <prefix>twist
#               and <prefix>set_pose: dualposed over DDS (LCM and the Foxglove server are not DDS:
#               they need no grant).
#   service+state  also publishes and reads <prefix>state: a dualposed with a state topic
#               (--liveliness-lease > 0: the active instance, a --standby, --shard).
#   service+ros2   also reads rt/<ns>/twist and publishes rt/tf and rt/<ns>/*/odom: --ros2.
#               The features combine: service+state+ros2.
#   client      publishes <prefix>twist and <prefix>set_pose, reads poses and status: the dualpose
#               CLI (send, set-pose, echo, demo).
#   reader      only reads poses and status.
#   ros2-node   publishes rt/<ns>/twist, reads rt/tf and rt/<ns>/*/odom: a ROS 2 node feeding and
#               reading the ROS 2 profile.
# Env: DUALPOSE_PREFIX (topic prefix, default "dualpose/"), DUALPOSE_ROS2_NAMESPACE (the ROS 2
# profile's namespace <ns>, default "dualpose"), DUALPOSE_DOMAINS (domain ids the
# documents cover, "MIN-MAX" within 0-230, Cyclone's limit; default 0-230), DAYS (validity of
# certificates and grants, default 3650), ORG (the O= of every subject, default "dualpose test").
#
# DIR then holds identity_ca.pem, permissions_ca.pem, governance.p7s (give these to every host),
# the CA keys identity_ca.key and permissions_ca.key (keep them off the robots), and per identity
# DIR/NAME/{identity.pem,identity.key,permissions.p7s}. deploy/security/cyclonedds-security.xml
# uses them with DUALPOSE_SECURITY_DIR=DIR and DUALPOSE_IDENTITY=NAME.
set -euo pipefail

usage() {
  sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//' >&2
  exit 2
}
[ $# -ge 1 ] || usage
dir=$1
shift
prefix=${DUALPOSE_PREFIX:-dualpose/}
ros2_ns=${DUALPOSE_ROS2_NAMESPACE:-dualpose}
domains=${DUALPOSE_DOMAINS:-0-230}
days=${DAYS:-3650}
org=${ORG:-dualpose test}
domain_min=${domains%-*}
domain_max=${domains#*-}
if ! [[ $domains =~ ^[0-9]+-[0-9]+$ ]] || [ "$domain_min" -gt "$domain_max" ] || [ "$domain_max" -gt 230 ]; then
  echo "make-pki: DUALPOSE_DOMAINS must be MIN-MAX within 0-230, got $domains" >&2
  exit 2
fi
# ROS 2's rule for a topic path (service/ros2/names.hpp): tokens [A-Za-z0-9_]+ joined by single
# '/', none starting with a digit. It also keeps fnmatch's special characters out of the grants.
if ! [[ $ros2_ns =~ ^[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*$ ]]; then
  echo "make-pki: DUALPOSE_ROS2_NAMESPACE must be a ROS 2 topic path (a/b_2), got '$ros2_ns'" >&2
  exit 2
fi
command -v openssl >/dev/null || { echo "make-pki: openssl is not installed (apt-get install openssl)" >&2; exit 2; }

new_key() {  # new_key FILE: an EC P-256 private key, readable by its owner only
  (umask 077 && openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$1" 2>/dev/null)
}

# S/MIME signature by the permissions CA: the form Cyclone's access control plugin verifies.
sign() {  # sign IN.xml OUT.p7s
  openssl smime -sign -text -in "$1" -out "$2" -signer "$dir/permissions_ca.pem" -inkey "$dir/permissions_ca.key"
}

make_ca() {  # make_ca NAME CN KEY_USAGE
  new_key "$dir/$1.key"
  openssl req -x509 -new -key "$dir/$1.key" -out "$dir/$1.pem" -days "$days" -sha256 -subj "/O=$org/CN=$2" \
    -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,$3"
}

# DDS-Security 1.1 section 9.4.1.2: discovery, liveliness and every topic's data and submessages
# encrypted; nobody joins without an identity of the identity CA and a grant of the permissions CA.
write_governance() {
  cat >"$dir/governance.xml" <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>$domain_min</min><max>$domain_max</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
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
  sign "$dir/governance.xml" "$dir/governance.p7s"
}

dds_topics() {  # dds_topics NAME...: <topic> elements, each NAME after the prefix
  local t
  for t in "$@"; do printf '<topic>%s%s</topic>' "$prefix" "$t"; done
}
ros2_topics() {  # ros2_topics NAME...: <topic> elements of ROS 2 topics /NAME (DDS: rt/NAME)
  local t
  for t in "$@"; do printf '<topic>rt/%s</topic>' "$t"; done
}

# Which topics a ROLE (see the top) publishes and reads: sets `publish` and `subscribe`.
grants_of() {  # grants_of ROLE
  local feature
  local -a features
  IFS=+ read -r -a features <<<"$1"
  case "${features[0]}" in
    service) publish=$(dds_topics 'pose/*' status status2) subscribe=$(dds_topics twist set_pose) ;;
    client) publish=$(dds_topics twist set_pose) subscribe=$(dds_topics 'pose/*' status status2) ;;
    reader) publish="" subscribe=$(dds_topics 'pose/*' status status2) ;;
    ros2-node) publish=$(ros2_topics "$ros2_ns/twist") subscribe=$(ros2_topics tf "$ros2_ns/*/odom") ;;
  esac
  for feature in "${features[@]:1}"; do
    case "$feature" in
      state) publish+=$(dds_topics state) subscribe+=$(dds_topics state) ;;
      ros2) publish+=$(ros2_topics tf "$ros2_ns/*/odom") subscribe+=$(ros2_topics "$ros2_ns/twist") ;;
    esac
  done
}

# Why ROLE is not one of the roles at the top, or nothing when it is.
role_problem() {  # role_problem ROLE
  local base=${1%%+*} feature seen=+
  case "$base" in service | client | reader | ros2-node) ;; *) echo "unknown role '$base' (service, client, reader or ros2-node)"; return ;; esac
  [ "$base" = "$1" ] && return
  [ "$base" = service ] || { echo "only the service role takes features (+state, +ros2), got '$1'"; return; }
  local -a features
  IFS=+ read -r -a features <<<"${1#*+}"
  for feature in "${features[@]}"; do
    case "$feature" in state | ros2) ;; *) echo "unknown feature '$feature' in '$1' (state or ros2)"; return ;; esac
    case "$seen" in *"+$feature+"*) echo "feature '$feature' twice in '$1'"; return ;; esac
    seen+="$feature+"
  done
}

# The grant of one subject: publish and subscribe lists by role.
write_permissions() {  # write_permissions NAME ROLE SUBJECT
  local name=$1 role=$2 subject=$3 publish subscribe
  grants_of "$role"
  local from until
  from=$(date -u +%Y-%m-%dT%H:%M:%S -d '-1 day')
  until=$(date -u +%Y-%m-%dT%H:%M:%S -d "+$days days")
  {
    cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$name">
      <subject_name>$subject</subject_name>
      <validity><not_before>$from</not_before><not_after>$until</not_after></validity>
      <allow_rule>
        <domains><id_range><min>$domain_min</min><max>$domain_max</max></id_range></domains>
EOF
    [ -z "$publish" ] || echo "        <publish><topics>$publish</topics></publish>"
    [ -z "$subscribe" ] || echo "        <subscribe><topics>$subscribe</topics></subscribe>"
    cat <<EOF
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  } >"$dir/$name/permissions.xml"
  sign "$dir/$name/permissions.xml" "$dir/$name/permissions.p7s"
}

issue() {  # issue NAME ROLE
  local name=$1 role=$2
  case "$name" in "" | *[!A-Za-z0-9._-]*) echo "make-pki: identity name must be [A-Za-z0-9._-]+, got '$name'" >&2; exit 2 ;; esac
  local problem
  problem=$(role_problem "$role")
  [ -z "$problem" ] || { echo "make-pki: $problem" >&2; exit 2; }
  for f in identity_ca.pem identity_ca.key permissions_ca.pem permissions_ca.key; do
    [ -f "$dir/$f" ] || { echo "make-pki: $dir/$f missing: run 'make-pki.sh $dir' first" >&2; exit 2; }
  done
  mkdir -p "$dir/$name"
  new_key "$dir/$name/identity.key"
  openssl req -new -key "$dir/$name/identity.key" -subj "/O=$org/CN=$name" -out "$dir/$name/identity.csr"
  openssl x509 -req -in "$dir/$name/identity.csr" -CA "$dir/identity_ca.pem" -CAkey "$dir/identity_ca.key" \
    -CAcreateserial -days "$days" -sha256 -out "$dir/$name/identity.pem" \
    -extfile <(printf 'basicConstraints=critical,CA:FALSE\nkeyUsage=critical,digitalSignature,keyAgreement\n') \
    2>/dev/null
  rm -f "$dir/$name/identity.csr"
  # The access control plugin matches the grant to the certificate's subject in RFC 2253 form.
  local subject
  subject=$(openssl x509 -in "$dir/$name/identity.pem" -noout -subject -nameopt RFC2253)
  write_permissions "$name" "$role" "${subject#subject=}"
  echo "make-pki: $dir/$name: identity '$name' ($role)" >&2
}

if [ $# -eq 0 ]; then
  mkdir -p "$dir"
  make_ca identity_ca "$org identity CA" keyCertSign,cRLSign
  # The permissions CA signs the S/MIME documents itself (PKCS7_verify checks that purpose).
  make_ca permissions_ca "$org permissions CA" digitalSignature,keyCertSign,cRLSign
  write_governance
  issue service service
  issue client client
  issue reader reader
elif [ "$1" = issue ] && [ $# -eq 3 ]; then
  issue "$2" "$3"
else
  usage
fi
