#pragma once
// Default QoS per topic class (see QosClass in topics.hpp).
//
// Sensor streams (silhouettes, uwb): BEST_EFFORT, VOLATILE, KEEP_LAST small.
//   A lost frame or tag reading is superseded by the next one 40 ms later;
//   resending it would only add latency and head-of-line blocking behind a
//   slow reader. Nobody wants old sensor data on joining.
// Results (occupancy, detections): RELIABLE, VOLATILE, KEEP_LAST 8.
//   Displays, recorders and evaluation want every set, in order; keep-last
//   bounds the writer's memory and never blocks the solver behind a slow
//   reader. VOLATILE, not TRANSIENT_LOCAL: a new map comes every frame, so a
//   late joiner is current within one frame period anyway, and a replayed old
//   map (possibly seconds stale after a pause) would be recorded or drawn as
//   if it were new. The writer keeps no history for late joiners.
//   OWNERSHIP EXCLUSIVE, keyed by room: of the writers of one room (a primary
//   and a standby fusion server), readers take samples only from the live one
//   with the highest ownership_strength, so a standby never duplicates the
//   primary's sets. Readers must request EXCLUSIVE as well (a SHARED reader
//   does not match), Cyclone or other peers included. LIVELINESS
//   MANUAL_BY_TOPIC, lease 750 ms, on writers and readers: each write
//   asserts the writer's liveliness; a writer silent for one lease (killed,
//   cut off) is not alive and the next strongest writer takes the room
//   (AUTOMATIC would not work on Fast DDS 2.9: see qos.cpp).
//   Ownership is per instance (the room key): servers of different rooms
//   never shadow each other.
// Status: RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1 per node (key). A monitor
//   that starts late sees at once the last heartbeat of every node that is
//   still up; one sample per node is all it costs. Readers must ask for
//   TRANSIENT_LOCAL too to receive that history.

#include <cstdint>

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "pomnet/dds/topics.hpp"

namespace pomnet::dds {

eprosima::fastdds::dds::DataWriterQos default_writer_qos(QosClass c, int depth);
eprosima::fastdds::dds::DataReaderQos default_reader_qos(QosClass c, int depth);
// qos with OWNERSHIP_STRENGTH = strength (meaningful for kResult writers).
eprosima::fastdds::dds::DataWriterQos with_ownership_strength(eprosima::fastdds::dds::DataWriterQos qos,
                                                              std::uint32_t strength);

template <typename T>
eprosima::fastdds::dds::DataWriterQos default_writer_qos() {
  return default_writer_qos(TopicTraits<T>::qos, TopicTraits<T>::depth);
}
template <typename T>
eprosima::fastdds::dds::DataReaderQos default_reader_qos() {
  return default_reader_qos(TopicTraits<T>::qos, TopicTraits<T>::depth);
}

}  // namespace pomnet::dds
