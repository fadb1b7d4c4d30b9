#pragma once
// The DDS side of edge-uwb: publishes validated readings as UwbReading on
// pomnet/uwb, in the room's partition, keyed by room and tag.

#include <string>

#include "pomnet/dds/endpoint.hpp"
#include "pomnet/edge_uwb/gateway.hpp"

namespace pomnet::edge_uwb {

pomnet::UwbReading to_uwb_reading(const Reading& r, const std::string& room_id);

class DdsSink final : public ReadingSink {
 public:
  DdsSink(dds::Participant& participant, std::string room_id);
  bool publish(const Reading& reading) override;
  dds::Writer<pomnet::UwbReading>& writer() { return writer_; }

 private:
  std::string room_id_;
  dds::Writer<pomnet::UwbReading> writer_;
  pomnet::UwbReading sample_;  // reused: no allocation per reading once warm
};

}  // namespace pomnet::edge_uwb
