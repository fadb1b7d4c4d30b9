<?xml version="1.0" encoding="UTF-8" ?>
<!--
  pomnet Fast DDS profile (a): a small LAN (one or a few rooms, up to a few
  dozen processes) where IP multicast works between all boxes (one switch, or
  IGMP snooping configured with a querier).

  Same file on every box: cameras, UWB gateway, fusion servers, monitors.
  Select it with the profile option of any pomnet process
  (profile /etc/pomnet/profiles/lan-multicast.xml), or by the environment
  variable FASTRTPS_DEFAULT_PROFILES_FILE (it is the file's default profile).

  Choices:
  - Discovery: SIMPLE (the RTPS standard). Every participant announces itself
    to 239.255.0.1 port 7400+250*domain; nothing to configure per box, a new
    camera box is found as soon as it starts. Cost: announcement traffic grows
    with the square of the number of participants, so beyond ~50 processes
    prefer the discovery server (lan-discovery-server-client.xml).
  - Lease 10 s, announcements every 2 s (Fast DDS defaults: 20 s / 3 s): a box
    that loses power is dropped from discovery within 10 s, so `pomnet doctor`
    and matched counts reflect it soon; three announcements can be lost before
    a live box is wrongly dropped.
  - Transports: UDPv4 on every interface (user data is unicast once matched)
    plus shared memory between the processes of one box (a fusion server and
    a recorder on the same machine exchange maps without the network stack).
    Socket buffers are 4 MB: a silhouette at 640x480 is a few kB, but a burst
    of 4 cameras x 25 fps of occupancy maps can overflow Linux's 208 kB
    default; raise net.core.rmem_max/wmem_max to at least 4194304 on the
    boxes (see deploy/LAN.md) or the kernel silently caps the request.
  - To keep pomnet off an office interface, add an interfaceWhiteList with the
    camera network's address of this box to the UDP transport (then the file
    differs per box; generate it from deploy/env/).
  - Rooms are isolated by DDS partitions ("pomnet.room.<id>"), not here: every
    room shares this profile and this domain.

  Per-topic QoS is set by pomnet in code (common/dds/src/qos.cpp); it is
  repeated, for other Fast DDS applications, in pomnet-qos.xml:
    pomnet/silhouettes  BEST_EFFORT  VOLATILE        KEEP_LAST 4 per camera
    pomnet/uwb          BEST_EFFORT  VOLATILE        KEEP_LAST 16 per tag
    pomnet/occupancy    RELIABLE     VOLATILE        KEEP_LAST 8 per room
    pomnet/detections   RELIABLE     VOLATILE        KEEP_LAST 8 per room
    pomnet/status       RELIABLE     TRANSIENT_LOCAL KEEP_LAST 1 per node
  No deadline or liveliness QoS is set: a missing camera is reported by the
  fusion server (cameras_used) and by the 1 s heartbeats on pomnet/status,
  which `pomnet doctor` reads.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>pomnet_udp</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>pomnet_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="pomnet_lan_multicast" is_default_profile="true">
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
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
