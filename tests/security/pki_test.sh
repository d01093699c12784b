#!/usr/bin/env bash
# deploy/security/make-pki.sh on its own (label security): the documents of PKI_DIR (made by the
# fixture security.pki) verify against their CAs, every grant names its certificate's subject,
# each role is granted exactly its topics, and bad arguments are refused before anything is
# written.
# Usage: bash tests/security/pki_test.sh PKI_DIR MAKE_PKI
set -euo pipefail
pki=$1 make_pki=$2
fail() { echo "pki_test: $*" >&2; exit 1; }
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT

openssl smime -verify -in "$pki/governance.p7s" -CAfile "$pki/permissions_ca.pem" -out /dev/null 2>/dev/null ||
  fail "governance.p7s does not verify against permissions_ca.pem"
ids=(service client reader service-state service-ros2 ros2-node)
for id in "${ids[@]}"; do
  openssl verify -CAfile "$pki/identity_ca.pem" "$pki/$id/identity.pem" >/dev/null || fail "$id: certificate"
  openssl smime -verify -in "$pki/$id/permissions.p7s" -CAfile "$pki/permissions_ca.pem" -out "$scratch/$id.xml" \
    2>/dev/null || fail "$id: permissions.p7s does not verify"
  subject=$(openssl x509 -in "$pki/$id/identity.pem" -noout -subject -nameopt RFC2253)
  grep -qF "<subject_name>${subject#subject=}</subject_name>" "$scratch/$id.xml" || fail "$id: grant subject"
  [ "$(stat -c %a "$pki/$id/identity.key")" = 600 ] || fail "$id: identity.key is not private"
done

# The topics of one side of a grant, one a line, sorted: `granted ID publish|subscribe`.
granted() { grep -o "<$2><topics>.*</topics></$2>" "$scratch/$1.xml" | grep -o '<topic>[^<]*</topic>' | sed 's/<[^>]*>//g' | sort || true; }
expect_grant() {  # expect_grant ID publish|subscribe TOPIC...: exactly these topics
  local want
  want=$(printf '%s\n' "${@:3}" | sed '/^$/d' | sort)
  [ "$(granted "$1" "$2")" = "$want" ] || fail "$1 may $2: $(granted "$1" "$2" | tr '\n' ' ')(expected: $(echo "$want" | tr '\n' ' '))"
}
service_pub=(dualpose/pose/\* dualpose/status dualpose/status2) service_sub=(dualpose/twist dualpose/set_pose)
expect_grant service publish "${service_pub[@]}"
expect_grant service subscribe "${service_sub[@]}"
expect_grant service-state publish "${service_pub[@]}" dualpose/state
expect_grant service-state subscribe "${service_sub[@]}" dualpose/state
expect_grant service-ros2 publish "${service_pub[@]}" rt/tf "rt/dualpose/*/odom"
expect_grant service-ros2 subscribe "${service_sub[@]}" rt/dualpose/twist
expect_grant client publish dualpose/twist dualpose/set_pose
expect_grant client subscribe dualpose/pose/\* dualpose/status dualpose/status2
expect_grant reader publish ""
expect_grant reader subscribe dualpose/pose/\* dualpose/status dualpose/status2
expect_grant ros2-node publish rt/dualpose/twist
expect_grant ros2-node subscribe rt/tf "rt/dualpose/*/odom"
grep -q "<publish>" "$scratch/reader.xml" && fail "the reader may publish"

# The prefix and the ROS 2 namespace are the deployment's.
cp "$pki"/identity_ca.* "$pki"/permissions_ca.* "$scratch/"
DUALPOSE_PREFIX=lab/ DUALPOSE_ROS2_NAMESPACE=robots/r_1 bash "$make_pki" "$scratch" issue both service+state+ros2 2>/dev/null ||
  fail "make-pki.sh refused service+state+ros2"
openssl smime -verify -in "$scratch/both/permissions.p7s" -CAfile "$pki/permissions_ca.pem" -out "$scratch/both.xml" \
  2>/dev/null || fail "both: permissions.p7s does not verify"
expect_grant both publish lab/pose/\* lab/status lab/status2 lab/state rt/tf "rt/robots/r_1/*/odom"
expect_grant both subscribe lab/twist lab/set_pose lab/state rt/robots/r_1/twist

# Refusals: an unknown role, a feature of a role other than service, an unknown or repeated
# feature, a name with a slash, a namespace ROS 2 (or a topic expression) cannot take, domains
# Cyclone cannot take; nothing written.
for args in "issue x admin" "issue x client+state" "issue x service+all" "issue x service+state+state" \
  "issue x ros2-node+ros2" "issue ../x client"; do
  # shellcheck disable=SC2086
  if bash "$make_pki" "$scratch" $args 2>/dev/null; then fail "make-pki.sh accepted '$args'"; fi
done
for ns in "a/*" "/a" "a//b" "2a" "a/"; do
  if DUALPOSE_ROS2_NAMESPACE=$ns bash "$make_pki" "$scratch" issue x ros2-node 2>/dev/null; then
    fail "make-pki.sh accepted the ROS 2 namespace '$ns'"
  fi
done
[ ! -e "$scratch/x" ] || fail "a refused identity left files"
if DUALPOSE_DOMAINS=0-232 bash "$make_pki" "$scratch/new" 2>/dev/null; then fail "domains 0-232 accepted"; fi
[ ! -e "$scratch/new" ] || fail "a refused PKI left files"
echo "pki_test: ok"
