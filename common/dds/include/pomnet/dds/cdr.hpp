#pragma once
// A sample's CDR bytes as Fast DDS puts them on the wire (4-byte
// encapsulation header included), and back: what recordings store and what
// replay and the offline fusion read.

#include <algorithm>
#include <string>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "pomnet/dds/topics.hpp"

namespace pomnet::dds {

template <typename T>
std::string to_cdr(const T& sample) {
  typename TopicTraits<T>::PubSubType type;
  void* p = const_cast<T*>(&sample);
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(p)());
  if (!type.serialize(p, &payload)) return {};
  return std::string(reinterpret_cast<const char*>(payload.data), payload.length);
}

// False when the bytes do not decode as T (truncated, corrupt, another type).
template <typename T>
bool from_cdr(const std::string& bytes, T& out) {
  typename TopicTraits<T>::PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(bytes.size()));
  std::copy(bytes.begin(), bytes.end(), payload.data);
  payload.length = static_cast<std::uint32_t>(bytes.size());
  try {
    return type.deserialize(&payload, &out);
  } catch (...) {
    return false;
  }
}

}  // namespace pomnet::dds
