<?xml version="1.0" encoding="UTF-8" ?>
<!--
  pomnet Fast DDS profile (c): large sites (many rooms, hundreds of
  processes). Every pomnet process is a Discovery Server CLIENT: it talks
  discovery only with the servers, which tell each client about the others it
  shares topics with. Traffic grows linearly with the number of processes
  instead of quadratically (SIMPLE), and works without multicast.

  Same file on every box. Two servers: the primary on 192.168.10.10 port
  11811 and the backup on 192.168.10.11 port 11812 (different ports so that
  both can also run on one host, as the tests do). Every client lists both:
  when one dies, the other still knows everybody and discovery goes on; user
  data never goes through a server (it flows directly between the matched
  processes), so a server outage only delays discovery of new processes.

  Run the servers (deploy/systemd/pomnet-discovery-server@.service does it):
    primary: fast-discovery-server -i 0 -l 192.168.10.10 -p 11811
    backup:  fast-discovery-server -i 1 -l 192.168.10.11 -p 11812
  Run fast-discovery-server directly, not through the `fastdds discovery`
  wrapper: the wrapper forks a child that stays behind when it is killed.
  The server id (-i N) fixes the server's GUID prefix, which clients must
  know: 44.53.<N as two hex digits>.5f.45.50.52.4f.53.49.4d.41.

  Instead of this file, a process can be made a client by the environment:
    ROS_DISCOVERY_SERVER="192.168.10.10:11811;192.168.10.11:11812"
  (the position in the list is the server id: 0 then 1). This file is
  preferred: it also sets the transports and lease.

  Choices:
  - The domain id does not isolate under a discovery server (FASTDDS-NOTES);
    rooms are isolated by partitions anyway ("pomnet.room.<id>"). Use one
    pair of servers per independent site.
  - Lease 10 s / announcements 2 s, UDPv4 + shared memory, 4 MB buffers, as in
    lan-multicast.xml.
  - Eclipse Cyclone DDS cannot join discovery-server discovery: a Cyclone
    integrator needs profile (a) or (b) on the boxes it talks with.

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
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>pomnet_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="pomnet_ds_client" is_default_profile="true">
      <rtps>
        <name>pomnet-lan</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>pomnet_udp</transport_id>
          <transport_id>pomnet_shm</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator><udpv4><address>192.168.10.10</address><port>11811</port></udpv4></locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
              <RemoteServer prefix="44.53.01.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator><udpv4><address>192.168.10.11</address><port>11812</port></udpv4></locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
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
