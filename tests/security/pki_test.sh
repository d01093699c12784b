#!/usr/bin/env bash
# deploy/security/make-pki.sh on its own (label security): the documents of PKI_DIR (made by the
# fixture security.pki) verify against their CAs, every grant names its certificate's subject,
# and bad arguments are refused before anything is written.
# Usage: bash tests/security/pki_test.sh PKI_DIR MAKE_PKI
set -euo pipefail
pki=$1 make_pki=$2
fail() { echo "pki_test: $*" >&2; exit 1; }
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT

openssl smime -verify -in "$pki/governance.p7s" -CAfile "$pki/permissions_ca.pem" -out /dev/null 2>/dev/null ||
  fail "governance.p7s does not verify against permissions_ca.pem"
for id in service client reader; do
  openssl verify -CAfile "$pki/identity_ca.pem" "$pki/$id/identity.pem" >/dev/null || fail "$id: certificate"
  openssl smime -verify -in "$pki/$id/permissions.p7s" -CAfile "$pki/permissions_ca.pem" -out "$scratch/$id.xml" \
    2>/dev/null || fail "$id: permissions.p7s does not verify"
  subject=$(openssl x509 -in "$pki/$id/identity.pem" -noout -subject -nameopt RFC2253)
  grep -qF "<subject_name>${subject#subject=}</subject_name>" "$scratch/$id.xml" || fail "$id: grant subject"
  [ "$(stat -c %a "$pki/$id/identity.key")" = 600 ] || fail "$id: identity.key is not private"
done
grep -q "<publish>" "$scratch/reader.xml" && fail "the reader may publish"
grep -qF "<topic>dualpose/twist</topic>" "$scratch/client.xml" || fail "the client may not publish twists"

# Refusals: an unknown role, a name with a slash, domains Cyclone cannot take; nothing written.
cp "$pki"/identity_ca.* "$pki"/permissions_ca.* "$scratch/"
for args in "issue x admin" "issue ../x client"; do
  # shellcheck disable=SC2086
  if bash "$make_pki" "$scratch" $args 2>/dev/null; then fail "make-pki.sh accepted '$args'"; fi
done
[ ! -e "$scratch/x" ] || fail "a refused identity left files"
if DUALPOSE_DOMAINS=0-232 bash "$make_pki" "$scratch/new" 2>/dev/null; then fail "domains 0-232 accepted"; fi
[ ! -e "$scratch/new" ] || fail "a refused PKI left files"
echo "pki_test: ok"
