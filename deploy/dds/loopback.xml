<?xml version="1.0" encoding="UTF-8"?>
<!-- papertrack on one machine: every packet stays on the loopback interface (docs/dds.md).
     lo has no MULTICAST flag, so discovery is unicast to the local ports of participant
     indices 0..63 (ParticipantIndex auto; Cyclone's default of 9 fails beyond 10 processes).
     The domain id is chosen by each program (its domain flag), not here. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>63</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
