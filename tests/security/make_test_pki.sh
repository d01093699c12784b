#!/usr/bin/env bash
# The ctest fixture security.pki: the tests' PKI, made fresh by deploy/security/make-pki.sh (no
# private key is ever committed). PKI_DIR gets make-pki.sh's identities (service, client, reader)
# and one identity per further role the tests use; FOREIGN_DIR is another CA's, whose identities
# must be refused.
# Usage: bash tests/security/make_test_pki.sh PKI_DIR FOREIGN_DIR MAKE_PKI
set -euo pipefail
pki=$1 foreign=$2 make_pki=$3
rm -rf "$pki" "$foreign"
bash "$make_pki" "$pki"
# NAME ROLE: the dualposed of a state topic (standby, shards), of the ROS 2 profile, and a ROS 2 node.
while read -r name role; do
  bash "$make_pki" "$pki" issue "$name" "$role"
done <<'IDENTITIES'
service-state service+state
service-ros2 service+ros2
ros2-node ros2-node
IDENTITIES
ORG=outsider bash "$make_pki" "$foreign"
