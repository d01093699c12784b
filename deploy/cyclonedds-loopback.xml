<?xml version="1.0" encoding="UTF-8"?>
<!--
  Cyclone DDS configuration for one host: every packet stays on the loopback interface.
  Use it with   CYCLONEDDS_URI=file://$PWD/deploy/cyclonedds-loopback.xml
  (tools/netns.sh additionally runs the process in a namespace whose only interface is lo).

  Discovery uses multicast on lo where lo is multicast-capable (tools/netns.sh turns the flag on
  and routes 224.0.0.0/4 to lo), and unicast to 127.0.0.1 in any case, so that it also works on
  a host whose lo has no MULTICAST flag.
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <!-- Only lo; multicast="default" uses it when the interface supports it. -->
        <NetworkInterface name="lo" multicast="default" />
      </Interfaces>
      <DontRoute>true</DontRoute>
    </General>
    <Discovery>
      <!-- Unicast discovery on 127.0.0.1 needs a participant index per process. -->
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>120</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1" />
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
