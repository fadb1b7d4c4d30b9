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
// Status: RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1 per node (key). A monitor
//   that starts late sees at once the last heartbeat of every node that is
//   still up; one sample per node is all it costs. Readers must ask for
//   TRANSIENT_LOCAL too to receive that history.

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "pomnet/dds/topics.hpp"

namespace pomnet::dds {

eprosima::fastdds::dds::DataWriterQos default_writer_qos(QosClass c, int depth);
eprosima::fastdds::dds::DataReaderQos default_reader_qos(QosClass c, int depth);

template <typename T>
eprosima::fastdds::dds::DataWriterQos default_writer_qos() {
  return default_writer_qos(TopicTraits<T>::qos, TopicTraits<T>::depth);
}
template <typename T>
eprosima::fastdds::dds::DataReaderQos default_reader_qos() {
  return default_reader_qos(TopicTraits<T>::qos, TopicTraits<T>::depth);
}

}  // namespace pomnet::dds
