<?xml version="1.0" encoding="UTF-8" ?>
<!--
  The edge-camera process test's profile: deploy/profiles/loopback.xml with a
  participant announcement every 250 ms instead of Fast DDS's 3 s. When the
  test's subscriber starts first, the edge camera it launches is otherwise
  discovered only at the next periodic announcement, and its first seconds of
  (best-effort, volatile) silhouettes are gone.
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

    <participant profile_name="pomnet_edge_camera_test" is_default_profile="true">
      <rtps>
        <name>pomnet-loopback</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>pomnet_udp_loopback</transport_id>
          <transport_id>pomnet_shm</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <leaseDuration>
              <sec>3</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>0</sec>
              <nanosec>250000000</nanosec>
            </leaseAnnouncement>
          </discovery_config>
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
