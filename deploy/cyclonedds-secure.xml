<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS 0.10 configuration with DDS Security (docs/security.md): deploy/cyclonedds.xml
     (127.0.0.1 only, multicast off, the same discovery) plus one role's identity and
     permissions. A template: deploy/security/make_certs.sh fills in the @...@ file URIs, one
     copy per role (learner.xml, actor-0.xml, monitor.xml), and deploy/launch.sh --secure points
     each process's CYCLONEDDS_URI at its copy. The plugins are Cyclone's own (libddsc0debian
     finds dds_security_auth, _ac and _crypto in its own folder). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <MaxMessageSize>65500B</MaxMessageSize>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>300</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
      <LeaseDuration>3s</LeaseDuration>
    </Discovery>
    <Internal>
      <Watermarks>
        <WhcHigh>2MB</WhcHigh>
      </Watermarks>
      <SocketReceiveBufferSize min="4MB"/>
      <!-- Larger samples are dropped as they arrive, before they are put together: the largest
           payload is a 64 MiB snapshot (kMaxSnapshotBytes). Each topic's type bounds its own
           payload further (proto/envelope.idl). -->
      <MaxSampleSize>65MiB</MaxSampleSize>
    </Internal>
    <Security>
      <Authentication>
        <Library path="dds_security_auth" initFunction="init_authentication"
                 finalizeFunction="finalize_authentication"/>
        <IdentityCA>@IDENTITY_CA@</IdentityCA>
        <IdentityCertificate>@CERTIFICATE@</IdentityCertificate>
        <PrivateKey>@PRIVATE_KEY@</PrivateKey>
      </Authentication>
      <AccessControl>
        <Library path="dds_security_ac" initFunction="init_access_control"
                 finalizeFunction="finalize_access_control"/>
        <PermissionsCA>@PERMISSIONS_CA@</PermissionsCA>
        <Governance>@GOVERNANCE@</Governance>
        <Permissions>@PERMISSIONS@</Permissions>
      </AccessControl>
      <Cryptographic>
        <Library path="dds_security_crypto" initFunction="init_crypto"
                 finalizeFunction="finalize_crypto"/>
      </Cryptographic>
    </Security>
  </Domain>
</CycloneDDS>
