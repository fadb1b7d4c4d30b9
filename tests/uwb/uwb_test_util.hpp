#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "pomnet/edge_uwb/core.hpp"
#include "pomnet/edge_uwb/parse.hpp"

namespace pomnet::edge_uwb::test {

// Room "lab": grid 0..7 x 0..7 m, margin 0.5; RTLS -> room: scale 2, yaw 90
// degrees, translation (1, 2, 0). RTLS (1, 0, 0.5) -> room (1, 4, 1).
inline RoomFrame::Params lab_params() {
  RoomFrame::Params p;
  p.room_id = "lab";
  p.yaw_deg = 90;
  p.scale = 2;
  p.translation = {1, 2, 0};
  p.xmin = 0;
  p.xmax = 7;
  p.ymin = 0;
  p.ymax = 7;
  p.margin = 0.5;
  p.persons = {{1001, "alice"}, {1002, "bob"}};
  return p;
}

inline std::vector<std::uint8_t> packet(const PacketFields& f, ByteOrder o = ByteOrder::kNetwork) {
  std::array<std::uint8_t, kPacketSize> b{};
  encode_packet(f, b, o);
  return {b.begin(), b.end()};
}

}  // namespace pomnet::edge_uwb::test
