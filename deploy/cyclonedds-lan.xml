<?xml version="1.0" encoding="UTF-8"?>
<!--
  Cyclone DDS configuration for several hosts on one LAN (dualposed on one, clients on others).
    CYCLONEDDS_URI=file:///etc/dualpose/cyclonedds-lan.xml dualposed (with its config file /etc/dualpose/dualposed.toml)
  Every host uses the same domain id and a configuration like this one. Do not use it on a
  machine whose network you do not own: it sends discovery multicast on the chosen interface.
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <!-- The interface facing the other hosts: replace eth0 (see `ip -br addr`).
             Pinning it keeps DDS off docker bridges, VPNs and Wi-Fi. -->
        <NetworkInterface name="eth0" priority="default" multicast="default" />
      </Interfaces>
      <!-- Stay on the local subnet: multicast with TTL 1 is not routed further. -->
      <MulticastTimeToLive>1</MulticastTimeToLive>
      <!-- Twists and poses are small: no need for fragments beyond the usual Ethernet MTU. -->
      <MaxMessageSize>1400B</MaxMessageSize>
    </General>
    <Discovery>
      <!-- Where multicast is blocked (many Wi-Fi and cloud networks), list the hosts instead and
           set <AllowMulticast>false</AllowMulticast> under General:
      <ParticipantIndex>auto</ParticipantIndex>
      <Peers>
        <Peer address="192.168.1.10" />
        <Peer address="192.168.1.11" />
      </Peers>
      -->
    </Discovery>
    <Internal>
      <!-- On a lossy link, resend sooner than the default heartbeat would ask for. -->
      <HeartbeatInterval>50ms</HeartbeatInterval>
      <!-- ... and ask for it sooner: by default a reader waits 100 ms after a heartbeat before it
           asks for a lost sample, and that wait makes the tail of the latency under packet loss
           (BENCHMARKS.md, "DDS Security and several hosts"). -->
      <NackDelay>10ms</NackDelay>
    </Internal>
  </Domain>
</CycloneDDS>
