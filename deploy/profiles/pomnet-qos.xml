<?xml version="1.0" encoding="UTF-8" ?>
<!--
  The per-topic QoS that pomnet sets in code (common/dds/src/qos.cpp), as
  Fast DDS data_writer / data_reader profiles for other Fast DDS applications
  that join a pomnet room (load this file and create the endpoint with
  create_datawriter_with_profile / create_datareader_with_profile). pomnet's
  own processes do not read it: none is a default profile. A test
  (tests/deploy) checks that these profiles equal what pomnet sets.

  Why each class (see qos.hpp):
  - Sensor streams, pomnet/silhouettes and pomnet/uwb: BEST_EFFORT, VOLATILE,
    KEEP_LAST small. A lost frame or reading is superseded 40 ms later;
    resending it only adds latency. Nobody wants old sensor data on joining.
  - Results, pomnet/occupancy, pomnet/detections and pomnet/tracks: RELIABLE, VOLATILE,
    KEEP_LAST 8. Displays and recorders want every set in order; keep-last
    bounds memory and never blocks the solver behind a slow reader
    (writer max_blocking_time 100 ms). Not TRANSIENT_LOCAL: a stale map
    replayed to a late joiner would look new.
  - Status, pomnet/status: RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1 per node, so
    a monitor started late (pomnet doctor) gets every live node's last
    heartbeat at once. Readers must ask for TRANSIENT_LOCAL too.
  - Instances unlimited (Fast DDS's default of 10 would refuse the 11th tag,
    camera or node); depth bounds each instance.
    OWNERSHIP EXCLUSIVE (readers must ask for EXCLUSIVE too, or they do not
    match pomnet's writers) and LIVELINESS MANUAL_BY_TOPIC with a 750 ms lease
    (every write asserts it; AUTOMATIC is unreliable for this in Fast DDS 2.9,
    see qos.cpp): per room (the key), readers take sets only from
    the live writer with the highest ownershipStrength, so a standby fusion
    server (lower strength) adds no duplicates and takes over within about a
    second of the primary's death. pomnet-fusion-server sets its strength
    with its ownership-strength option (default 100); a writer made from this profile
    has strength 0 and is shadowed by any live fusion server of the room.
  - No deadline: the heartbeat on pomnet/status (1 s) is the node's liveness
    signal for people; the liveliness lease above is for ownership.
  Partitions (not part of a profile; set them on the publisher/subscriber):
  "pomnet.room.<room id>" for every topic but pomnet/status, which is
  published in the default partition.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <data_writer profile_name="pomnet/silhouettes">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
        <resourceLimitsQos><max_samples>0</max_samples><max_instances>0</max_instances><max_samples_per_instance>4</max_samples_per_instance></resourceLimitsQos></topic>
      <qos><reliability><kind>BEST_EFFORT</kind></reliability><durability><kind>VOLATILE</kind></durability></qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="pomnet/silhouettes">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
        <resourceLimitsQos><max_samples>0</max_samples><max_instances>0</max_instances><max_samples_per_instance>4</max_samples_per_instance></resourceLimitsQos></topic>
      <qos><reliability><kind>BEST_EFFORT</kind></reliability><durability><kind>VOLATILE</kind></durability></qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <data_writer profile_name="pomnet/uwb">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
        <resourceLimitsQos><max_samples>0</max_samples><max_instances>0</max_instances><max_samples_per_instance>16</max_samples_per_instance></resourceLimitsQos></topic>
      <qos><reliability><kind>BEST_EFFORT</kind></reliability><durability><kind>VOLATILE</kind></durability></qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="pomnet/uwb">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
        <resourceLimitsQos><max_samples>0</max_samples><max_instances>0</max_instances><max_samples_per_instance>16</max_samples_per_instance></resourceLimitsQos></topic>
      <qos><reliability><kind>BEST_EFFORT</kind></reliability><durability><kind>VOLATILE</kind></durability></qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <data_writer profile_name="pomnet/occupancy">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos>
        <resourceLimitsQos><max_samples>0</max_samples><max_instances>0</max_instances><max_samples_per_instance>8</max_samples_per_instance></resourceLimitsQos></topic>
      <qos><reliability><kind>RELIABLE</kind><max_blocking_time><nanosec>100000000</nanosec></max_blocking_time></reliability><durability><kind>VOLATILE</kind></durability>
        <ownership><kind>EXCLUSIVE</kind></ownership><ownershipStrength><value>0</value></ownershipStrength>
        <liveliness><kind>MANUAL_BY_TOPIC</kind><lease_duration><nanosec>750000000</nanosec></lease_duration></liveliness></qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="pomnet/occupancy">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos>
        <resourceLimitsQos><max_samples>0</max_samples><max_instances>0</max_instances><max_samples_per_instance>8</max_samples_per_instance></resourceLimitsQos></topic>
      <qos><reliability><kind>RELIABLE</kind></reliability><durability><kind>VOLATILE</kind></durability>
        <ownership><kind>EXCLUSIVE</kind></ownership>
        <liveliness><kind>MANUAL_BY_TOPIC</kind><lease_duration><nanosec>750000000</nanosec></lease_duration></liveliness></qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <data_writer profile_name="pomnet/detections">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos>
        <resourceLimitsQos><max_samples>0</max_samples><max_instances>0</max_instances><max_samples_per_instance>8</max_samples_per_instance></resourceLimitsQos></topic>
      <qos><reliability><kind>RELIABLE</kind><max_blocking_time><nanosec>100000000</nanosec></max_blocking_time></reliability><durability><kind>VOLATILE</kind></durability>
        <ownership><kind>EXCLUSIVE</kind></ownership><ownershipStrength><value>0</value></ownershipStrength>
        <liveliness><kind>MANUAL_BY_TOPIC</kind><lease_duration><nanosec>750000000</nanosec></lease_duration></liveliness></qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="pomnet/detections">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos>
        <resourceLimitsQos><max_samples>0</max_samples><max_instances>0</max_instances><max_samples_per_instance>8</max_samples_per_instance></resourceLimitsQos></topic>
      <qos><reliability><kind>RELIABLE</kind></reliability><durability><kind>VOLATILE</kind></durability>
        <ownership><kind>EXCLUSIVE</kind></ownership>
        <liveliness><kind>MANUAL_BY_TOPIC</kind><lease_duration><nanosec>750000000</nanosec></lease_duration></liveliness></qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <data_writer profile_name="pomnet/tracks">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos>
        <resourceLimitsQos><max_samples>0</max_samples><max_instances>0</max_instances><max_samples_per_instance>8</max_samples_per_instance></resourceLimitsQos></topic>
      <qos><reliability><kind>RELIABLE</kind><max_blocking_time><nanosec>100000000</nanosec></max_blocking_time></reliability><durability><kind>VOLATILE</kind></durability>
        <ownership><kind>EXCLUSIVE</kind></ownership><ownershipStrength><value>0</value></ownershipStrength>
        <liveliness><kind>MANUAL_BY_TOPIC</kind><lease_duration><nanosec>750000000</nanosec></lease_duration></liveliness></qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="pomnet/tracks">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos>
        <resourceLimitsQos><max_samples>0</max_samples><max_instances>0</max_instances><max_samples_per_instance>8</max_samples_per_instance></resourceLimitsQos></topic>
      <qos><reliability><kind>RELIABLE</kind></reliability><durability><kind>VOLATILE</kind></durability>
        <ownership><kind>EXCLUSIVE</kind></ownership>
        <liveliness><kind>MANUAL_BY_TOPIC</kind><lease_duration><nanosec>750000000</nanosec></lease_duration></liveliness></qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <data_writer profile_name="pomnet/status">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>0</max_samples><max_instances>0</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos></topic>
      <qos><reliability><kind>RELIABLE</kind><max_blocking_time><nanosec>100000000</nanosec></max_blocking_time></reliability><durability><kind>TRANSIENT_LOCAL</kind></durability></qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="pomnet/status">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos><max_samples>0</max_samples><max_instances>0</max_instances><max_samples_per_instance>1</max_samples_per_instance></resourceLimitsQos></topic>
      <qos><reliability><kind>RELIABLE</kind></reliability><durability><kind>TRANSIENT_LOCAL</kind></durability></qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>
