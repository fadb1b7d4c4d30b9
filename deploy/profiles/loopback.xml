<?xml version="1.0" encoding="UTF-8" ?>
<!--
  pomnet Fast DDS profile for tests and the local demo: every participant on
  this host talks only over loopback, nothing reaches the LAN.

  - Transports: UDPv4 restricted to 127.0.0.1 (interfaceWhiteList), plus
    shared memory for large samples between processes of this host. The
    built-in transports are off, so no other interface is used.
  - Discovery: unicast to 127.0.0.1 through initial peers. Fast DDS probes
    participant ids 0..maxInitialPeersRange-1 per peer address; the default (4)
    finds only the first five participants of a domain on the host, so it is
    raised to 40 (tests run several participants per process, two tests at a
    time). The metatraffic unicast locator is pinned to 127.0.0.1 too.
  - Load it with the profile option of any pomnet process
    (profile deploy/profiles/loopback.xml), or by
    FASTRTPS_DEFAULT_PROFILES_FILE=deploy/profiles/loopback.xml (it is the
    file's default profile). All processes of a host must use compatible
    profiles.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>pomnet_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
        <maxInitialPeersRange>40</maxInitialPeersRange>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>pomnet_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="pomnet_loopback" is_default_profile="true">
      <rtps>
        <name>pomnet-loopback</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>pomnet_udp_loopback</transport_id>
          <transport_id>pomnet_shm</transport_id>
        </userTransports>
        <builtin>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
