#include "pomnet/edge_uwb/dds_sink.hpp"

#include "pomnet/dds/partition.hpp"

namespace pomnet::edge_uwb {

namespace {

void fill(pomnet::UwbReading& s, const Reading& r) {
  s.tag(std::to_string(r.tag));
  s.capture_time_ns(r.time_ns);
  s.x(r.x);
  s.y(r.y);
  s.z(r.z);
  s.sigma(r.sigma);
  s.quality(r.quality);
  s.person(r.person);
}

}  // namespace

pomnet::UwbReading to_uwb_reading(const Reading& r, const std::string& room_id) {
  pomnet::UwbReading s;
  s.room(room_id);
  s.schema_version(1);
  fill(s, r);
  return s;
}

DdsSink::DdsSink(dds::Participant& participant, std::string room_id)
    : room_id_(std::move(room_id)),
      writer_(participant, {.partitions = {dds::partition_for_room(room_id_)}, .qos = std::nullopt}) {
  sample_.room(room_id_);
  sample_.schema_version(1);
}

bool DdsSink::publish(const Reading& reading) {
  fill(sample_, reading);
  return writer_.write(sample_);
}

}  // namespace pomnet::edge_uwb
