<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Cyclone DDS configuration matching deploy/profiles/loopback.xml: loopback
  only, unicast discovery to 127.0.0.1 with a participant index (so Cyclone
  listens on the standard RTPS ports 7410+250*domain+2*index that Fast DDS's
  initial peers probe), no multicast. Use: CYCLONEDDS_URI=file://<this file>.
  On a LAN the same three settings apply with the box's interface address
  and the site's peers (profile (b)), or multicast on (profile (a)).
-->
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
      <MaxAutoParticipantIndex>39</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
