// libFuzzer target for room files (protobuf text format + validation): any
// text through parse_room, as load_room reads it; a room that loads is
// printed, and the print must load again and print the same.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "pomnet/config/room.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto room = pomnet::config::parse_room(text, "fuzz.textproto");
  if (!room) return 0;
  const std::string printed = pomnet::config::room_to_text(*room);
  auto again = pomnet::config::parse_room(printed, "printed.textproto");
  if (!again || pomnet::config::room_to_text(*again) != printed) std::abort();
  return 0;
}
