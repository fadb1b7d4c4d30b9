#pragma once
// The pure core of edge-uwb: RTLS frame -> room frame, validation with a
// counted reason for every drop. No DDS: readings come out as plain structs;
// the adapter (dds_sink.hpp) turns them into pomnet::UwbReading.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>

#include "pomnet/clock.hpp"
#include "pomnet/config/room.pb.h"
#include "pomnet/dds/status_registry.hpp"
#include "pomnet/edge_uwb/parse.hpp"
#include "pomnet/status.hpp"

namespace pomnet::edge_uwb {

// A validated reading in the room frame.
struct Reading {
  std::uint64_t tag = 0;
  std::string person;  // from the room description; empty if unknown
  TimeNs time_ns = 0;  // UTC
  double x = 0, y = 0, z = 0;  // room frame, metres
  double sigma = 0;    // metres (room frame, scale applied)
  float quality = 0;   // 0..1
};

// p_room = Rz(yaw) * (scale * p_rtls) + translation (room.proto, message Uwb),
// and the plausible area: the grid grown by the margin.
class RoomFrame {
 public:
  struct Params {
    std::string room_id;
    double yaw_deg = 0, scale = 1;
    std::array<double, 3> translation{0, 0, 0};
    double xmin = 0, xmax = 0, ymin = 0, ymax = 0;  // the grid, room metres
    double margin = 0.5;
    std::unordered_map<std::uint64_t, std::string> persons;  // tag -> person
  };
  explicit RoomFrame(Params p);
  // From a loaded room description; errors name the field (e.g. a tag id that
  // is not a decimal 64-bit number).
  static Result<RoomFrame> from_room(const config::Room& room);

  std::array<double, 3> to_room(double x, double y, double z) const;
  double scale() const { return p_.scale; }
  bool inside(double x, double y) const;
  // Empty when the tag is not in the room description.
  const std::string* person(std::uint64_t tag) const;
  const std::string& room_id() const { return p_.room_id; }

 private:
  Params p_;
  double cos_ = 1, sin_ = 0;
};

struct ValidatorOptions {
  // Readings whose time is farther than this from the host clock are dropped
  // ("time_skew"); 0 switches the check off (log replay).
  TimeNs max_skew_ns = 2 * kNsPerSecond;
  double default_sigma = 0.15;  // metres, when the input gives no spread
  bool drop_unknown_tags = false;  // true: tags not in the room are dropped
};

// Counters it keeps in the registry:
//   readings_in            every packet or line that was not ignored
//   ignored_lines          keep-alive and header lines
//   accepted               readings that passed validation
//   dropped_<reason>       per DropReason (drop_reason_name), and dropped_total
class Validator {
 public:
  Validator(RoomFrame frame, ValidatorOptions options, dds::StatusRegistry& registry,
            const Clock& clock = SystemClock::instance());

  // The reading in the room frame, or nullopt (counted) when dropped/ignored.
  std::optional<Reading> process(const Parsed& parsed);
  const RoomFrame& frame() const { return frame_; }

 private:
  std::optional<Reading> drop(DropReason r);

  RoomFrame frame_;
  ValidatorOptions options_;
  const Clock& clock_;
  dds::StatusCounter& in_;
  dds::StatusCounter& ignored_;
  dds::StatusCounter& accepted_;
  dds::StatusCounter& dropped_total_;
  std::array<dds::StatusCounter*, kDropReasonCount> dropped_{};
  std::unordered_map<std::uint64_t, TimeNs> last_time_;  // per tag, for duplicates
};

}  // namespace pomnet::edge_uwb
