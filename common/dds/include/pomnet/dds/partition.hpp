#pragma once
// Room isolation: every room-scoped writer and reader sits in the DDS
// partition "pomnet.room.<id>". A writer publishes in its own room's
// partition; a reader asks for a list of rooms, or "*" for all of them
// ("pomnet.room.*", DDS partition names match fnmatch-style). Adding a room
// touches nobody else's configuration.

#include <string>
#include <string_view>
#include <vector>

namespace pomnet::dds {

inline constexpr std::string_view kRoomPartitionPrefix = "pomnet.room.";
inline constexpr std::string_view kAllRooms = "*";

// "pomnet.room.<room_id>"; room_id "*" gives the all-rooms wildcard.
std::string partition_for_room(std::string_view room_id);

// One partition per room; {"*"} gives {"pomnet.room.*"}.
std::vector<std::string> partitions_for_rooms(const std::vector<std::string>& room_ids);

}  // namespace pomnet::dds
