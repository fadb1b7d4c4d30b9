#pragma once
// What record, replay and info share: the pomnet topics as MCAP channels.
//
// Schema per type: the type's IDL file text (idl/<Type>.idl, embedded at
// build time), encoding "omgidl", name "pomnet::<Type>". Message encoding
// "cdr": the bytes the generated PubSubType serializes, 4-byte encapsulation
// header included, i.e. what went on the wire. Channel metadata: "topic",
// "qos" (sensor-stream | result | status), "partition", "room".

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "pomnet/dds/cdr.hpp"
#include "pomnet/dds/endpoint.hpp"
#include "pomnet/dds/partition.hpp"
#include "pomnet/dds/topics.hpp"

namespace pomnet::record {

// The IDL text of a scoped type name; empty when unknown.
std::string_view idl_schema(std::string_view type_name);

std::string_view qos_class_name(dds::QosClass c);

// The five pomnet topics, in the order record lists them.
struct TopicInfo {
  std::string_view topic;
  std::string_view type_name;
  dds::QosClass qos;
};
const std::vector<TopicInfo>& all_topics();

// CDR bytes of a sample and back (pomnet/dds/cdr.hpp).
using dds::from_cdr;
using dds::to_cdr;

// The time a sample carries (capture or set time, UTC ns) and its room.
inline std::int64_t sample_time(const pomnet::Silhouette& s) { return s.capture_time_ns(); }
inline std::int64_t sample_time(const pomnet::UwbReading& s) { return s.capture_time_ns(); }
inline std::int64_t sample_time(const pomnet::OccupancyMap& s) { return s.set_time_ns(); }
inline std::int64_t sample_time(const pomnet::Detections& s) { return s.set_time_ns(); }
inline std::int64_t sample_time(const pomnet::Tracks& s) { return s.set_time_ns(); }
inline std::int64_t sample_time(const pomnet::NodeStatus& s) { return s.time_ns(); }
template <typename T>
std::string sample_room(const T& s) {
  return s.room();
}

// A reader of T's topic as record (and view) subscribe: room topics in the
// partitions of `rooms` (pomnet.room.<id>; {"*"}: every room), pomnet/status
// in the default partition, where every node's heartbeat is; the topic's
// default QoS. on_sample runs on the DDS listener thread.
template <typename T>
std::unique_ptr<dds::ReaderBase> subscribe_topic(dds::Participant& participant, const std::vector<std::string>& rooms,
                                                 std::function<void(const T&)> on_sample) {
  dds::ReaderOptions ro;
  if (dds::TopicTraits<T>::qos != dds::QosClass::kStatus) ro.partitions = dds::partitions_for_rooms(rooms);
  return std::make_unique<dds::Reader<T>>(participant, ro, std::move(on_sample));
}

// Sleeps until an absolute deadline: an absolute clock_nanosleep (timer
// slack 1 ns) ends `spin` early and the rest is a yielding spin, so wake-up
// latency does not add to the error.
void sleep_until_precise(std::chrono::steady_clock::time_point deadline,
                         std::chrono::microseconds spin = std::chrono::microseconds(500));

// Comma-separated list; empty items dropped.
std::vector<std::string> split_list(std::string_view text);

}  // namespace pomnet::record
