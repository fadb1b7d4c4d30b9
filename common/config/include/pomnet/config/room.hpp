#pragma once
// Room descriptions: one protobuf text-format file per room (schema in
// common/config/proto/room.proto, examples in deploy/rooms/). Loading parses,
// validates and fills in the defaults, so that every consumer sees the same
// complete description.
//
// Every error message starts "<file>:<line>:<column>: " (line and column
// 1-based, the position of the offending field, or of the enclosing block
// for a missing field) and names the field by its path in the room, e.g.
//   rooms/lab.textproto:23:16: cameras[1].intrinsics.fx: must be > 0, got -500 (camera "door")
//   rooms/lab.textproto:1:1: cameras: at least one camera is required
// A missing field points at the block that lacks it (the room itself: 1:1).
// A file with several problems reports all of them, one per line.

#include <filesystem>
#include <string>
#include <string_view>

#include "pomnet/config/room.pb.h"
#include "pomnet/status.hpp"

namespace pomnet::config {

// Reads, parses and validates a room file. Errors name the file as given.
Result<Room> load_room(const std::filesystem::path& path);

// Parses and validates text-format room description `text`; `source_name`
// stands for the file in messages.
//
// On success every optional field with a documented default is set
// explicitly (has_x() is true): grid origin, camera view size (= image size),
// pose up (+z, look-at form), fps, person model, UWB transform and margin,
// all fusion parameters; fusion.align_tolerance defaults to half the shortest
// frame period among the cameras.
Result<Room> parse_room(std::string_view text, std::string_view source_name);

// Validates an already-built Room (e.g. one made in code) and fills in the
// defaults as parse_room does; messages then have no line numbers:
// "<source_name>: cameras[0] ("a").fps: must be > 0, got 0".
Result<Room> validate_room(Room room, std::string_view source_name = "room");

// The room in protobuf text format, readable by parse_room.
std::string room_to_text(const Room& room);

}  // namespace pomnet::config
