<?xml version="1.0" encoding="UTF-8"?>
<!-- The project's Cyclone DDS 0.10 configuration: loopback only, no multicast. Every process,
     test and script of the project uses it unless CYCLONEDDS_URI is set. -->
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
      <!-- Without multicast, every process needs its own participant index: room for 300 (256
           actors, the learners, monitors and tools; proto/README.md "Limits"). -->
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>300</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
      <!-- A crashed process is noticed after its lease. -->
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
  </Domain>
</CycloneDDS>
