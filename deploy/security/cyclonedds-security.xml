<?xml version="1.0" encoding="UTF-8"?>
<!--
  DDS Security for dualpose (docs/deployment.md): authentication, access control and encryption
  with the Cyclone DDS plugins Debian ships (libdds_security_auth, _crypto, _ac). Add it after the
  network configuration in CYCLONEDDS_URI (a comma-separated list of files, merged in order), and
  name the identity of the process:

    DUALPOSE_SECURITY_DIR=/etc/dualpose/security DUALPOSE_IDENTITY=service \
    CYCLONEDDS_URI=file:///etc/dualpose/cyclonedds-lan.xml,file:///etc/dualpose/cyclonedds-security.xml dualposed

  DUALPOSE_SECURITY_DIR is a directory made by deploy/security/make-pki.sh (the CA certificates
  and governance.p7s) and DUALPOSE_IDENTITY one of its identities (DIR/NAME/identity.pem,
  identity.key and permissions.p7s). Cyclone expands ${...} in every value; an unset variable
  stops the participant's creation with the message after ":?".
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <Security>
      <Authentication>
        <Library path="dds_security_auth" initFunction="init_authentication" finalizeFunction="finalize_authentication" />
        <IdentityCA>file:${DUALPOSE_SECURITY_DIR:?set DUALPOSE_SECURITY_DIR to a directory made by deploy/security/make-pki.sh}/identity_ca.pem</IdentityCA>
        <IdentityCertificate>file:${DUALPOSE_SECURITY_DIR}/${DUALPOSE_IDENTITY:?set DUALPOSE_IDENTITY to an identity of DUALPOSE_SECURITY_DIR}/identity.pem</IdentityCertificate>
        <PrivateKey>file:${DUALPOSE_SECURITY_DIR}/${DUALPOSE_IDENTITY}/identity.key</PrivateKey>
      </Authentication>
      <Cryptographic>
        <Library path="dds_security_crypto" initFunction="init_crypto" finalizeFunction="finalize_crypto" />
      </Cryptographic>
      <AccessControl>
        <Library path="dds_security_ac" initFunction="init_access_control" finalizeFunction="finalize_access_control" />
        <PermissionsCA>file:${DUALPOSE_SECURITY_DIR}/permissions_ca.pem</PermissionsCA>
        <Governance>file:${DUALPOSE_SECURITY_DIR}/governance.p7s</Governance>
        <Permissions>file:${DUALPOSE_SECURITY_DIR}/${DUALPOSE_IDENTITY}/permissions.p7s</Permissions>
      </AccessControl>
    </Security>
  </Domain>
</CycloneDDS>
