<?xml version="1.0" encoding="UTF-8" ?>
<!--
  pomnet Fast DDS profile (b): a LAN without multicast (routed subnets, Wi-Fi,
  managed switches that drop it). Discovery goes by unicast to a fixed list
  of the site's boxes: the initial peers.

  Same file on every box. Edit the initialPeersList once for the site: one
  locator per box that runs a pomnet process (this box included: processes
  of one box find each other through its own address). Adding a camera box
  means adding its address here and copying the file to every box; boxes
  whose address is missing from a peer's list are still found when they list
  that peer (discovery answers go back to whoever announced), but list all of
  them so a restart of either side is always recovered.

  The addresses below are an example site, 192.168.10.0/24:
    .10 fusion server, .11 standby fusion server, .21-.24 camera boxes,
    .30 UWB gateway, .40 monitoring / recorder.

  Choices:
  - maxInitialPeersRange 20: without a port, a peer locator means "the
    participants 0..N-1 of this domain on that host" (ports 7410+2i); Fast DDS
    probes only 0..4 by default, so the 6th process of a box (fusion server,
    recorder, doctor, a restart while the old one lingers...) would never be
    found (FASTDDS-NOTES.md). 20 covers a busy server box; each extra id costs
    one small unicast packet per announcement per peer.
  - With an initial peers list, participant announcements (SPDP) go only to
    those peers, never to the multicast group; nothing depends on multicast.
  - Lease 10 s, announcements every 2 s, as in lan-multicast.xml.
  - UDPv4 + shared memory, 4 MB socket buffers, as in lan-multicast.xml.
  - All processes on a host must use this same profile: a multicast-only
    participant and a unicast-only one on the same box do not find each other.

  Per-topic QoS: see lan-multicast.xml and pomnet-qos.xml (set in code).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>pomnet_udp</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
        <maxInitialPeersRange>20</maxInitialPeersRange>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>pomnet_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="pomnet_lan_unicast" is_default_profile="true">
      <rtps>
        <name>pomnet-lan</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>pomnet_udp</transport_id>
          <transport_id>pomnet_shm</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SIMPLE</discoveryProtocol>
            <leaseDuration>
              <sec>10</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>2</sec>
            </leaseAnnouncement>
          </discovery_config>
          <initialPeersList>
            <locator><udpv4><address>192.168.10.10</address></udpv4></locator>
            <locator><udpv4><address>192.168.10.11</address></udpv4></locator>
            <locator><udpv4><address>192.168.10.21</address></udpv4></locator>
            <locator><udpv4><address>192.168.10.22</address></udpv4></locator>
            <locator><udpv4><address>192.168.10.23</address></udpv4></locator>
            <locator><udpv4><address>192.168.10.24</address></udpv4></locator>
            <locator><udpv4><address>192.168.10.30</address></udpv4></locator>
            <locator><udpv4><address>192.168.10.40</address></udpv4></locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
