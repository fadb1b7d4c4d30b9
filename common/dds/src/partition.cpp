#include "pomnet/dds/partition.hpp"

namespace pomnet::dds {

std::string partition_for_room(std::string_view room_id) {
  std::string p(kRoomPartitionPrefix);
  p += room_id;
  return p;
}

std::vector<std::string> partitions_for_rooms(const std::vector<std::string>& room_ids) {
  std::vector<std::string> out;
  out.reserve(room_ids.size());
  for (const auto& r : room_ids) out.push_back(partition_for_room(r));
  return out;
}

}  // namespace pomnet::dds
