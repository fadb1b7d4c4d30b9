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
#include <string>
#include <string_view>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>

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

// CDR bytes of a sample, as Fast DDS puts them on the wire.
template <typename T>
std::string to_cdr(const T& sample) {
  typename dds::TopicTraits<T>::PubSubType type;
  void* p = const_cast<T*>(&sample);
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(p)());
  if (!type.serialize(p, &payload)) return {};
  return std::string(reinterpret_cast<const char*>(payload.data), payload.length);
}

// Decodes CDR bytes; false when they do not decode as T.
template <typename T>
bool from_cdr(const std::string& bytes, T& out) {
  typename dds::TopicTraits<T>::PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(bytes.size()));
  std::copy(bytes.begin(), bytes.end(), payload.data);
  payload.length = static_cast<std::uint32_t>(bytes.size());
  try {
    return type.deserialize(&payload, &out);
  } catch (...) {
    return false;
  }
}

// The time a sample carries (capture or set time, UTC ns) and its room.
inline std::int64_t sample_time(const pomnet::Silhouette& s) { return s.capture_time_ns(); }
inline std::int64_t sample_time(const pomnet::UwbReading& s) { return s.capture_time_ns(); }
inline std::int64_t sample_time(const pomnet::OccupancyMap& s) { return s.set_time_ns(); }
inline std::int64_t sample_time(const pomnet::Detections& s) { return s.set_time_ns(); }
inline std::int64_t sample_time(const pomnet::NodeStatus& s) { return s.time_ns(); }
template <typename T>
std::string sample_room(const T& s) {
  return s.room();
}

// Sleeps until an absolute deadline: an absolute clock_nanosleep (timer
// slack 1 ns) ends `spin` early and the rest is a yielding spin, so wake-up
// latency does not add to the error.
void sleep_until_precise(std::chrono::steady_clock::time_point deadline,
                         std::chrono::microseconds spin = std::chrono::microseconds(500));

// Comma-separated list; empty items dropped.
std::vector<std::string> split_list(std::string_view text);

}  // namespace pomnet::record
