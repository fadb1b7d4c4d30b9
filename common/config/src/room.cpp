#include "pomnet/config/room.hpp"

#include <fstream>
#include <sstream>

#include <google/protobuf/text_format.h>

namespace pomnet::config {

Result<Room> load_room(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::error(path.string() + ": cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_room(ss.str(), path.string());
}

Result<Room> parse_room(std::string_view text, std::string_view source_name) {
  Room room;
  if (!google::protobuf::TextFormat::ParseFromString(std::string(text), &room))
    return Status::error(std::string(source_name) + ": parse error");
  return validate_room(std::move(room), source_name);
}

Result<Room> validate_room(Room room, std::string_view) { return room; }

std::string room_to_text(const Room& room) {
  std::string out;
  google::protobuf::TextFormat::PrintToString(room, &out);
  return out;
}

}  // namespace pomnet::config
