#include "pomnet/fusion/offline_mcap.hpp"

#include <fastdds/rtps/common/SerializedPayload.h>

#include <algorithm>
#include <map>

#include "SilhouettePubSubTypes.h"
#include "UwbReadingPubSubTypes.h"
#include "pomnet/fusion/convert.hpp"
#include "pomnet/mcap/mcap.hpp"

namespace pomnet::fusion {
namespace {

template <typename PubSubType, typename T>
bool decode(const std::string& bytes, T& out) {
  PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(bytes.size()));
  std::copy(bytes.begin(), bytes.end(), payload.data);
  payload.length = static_cast<std::uint32_t>(bytes.size());
  try {
    return type.deserialize(&payload, &out);
  } catch (...) {
    return false;
  }
}

enum class Kind { kSilhouette, kUwb };

}  // namespace

Result<OfflineSummary> run_offline_mcap(RoomFusion& fusion, const std::string& room_id, const std::string& path,
                                        std::ostream& estimates) {
  mcap::Reader reader;
  if (auto s = reader.open(path); !s.ok()) return s;
  std::map<std::uint16_t, Kind> wanted;
  for (const auto& [id, ch] : reader.file().channels) {
    if (ch.message_encoding != "cdr") continue;
    const auto schema = reader.file().schemas.find(ch.schema_id);
    if (schema == reader.file().schemas.end()) continue;
    if (schema->second.name == "pomnet::Silhouette") wanted[id] = Kind::kSilhouette;
    if (schema->second.name == "pomnet::UwbReading") wanted[id] = Kind::kUwb;
  }
  if (wanted.empty())
    return Status::error(path + ": no pomnet/silhouettes or pomnet/uwb channel (was it recorded with those topics?)");
  mcap::Message m;
  pomnet::Silhouette sil;
  pomnet::UwbReading uwb;
  std::uint64_t undecodable = 0;
  const RecordedSource source = [&](RecordedInput& in) -> Result<bool> {
    while (true) {
      auto more = reader.next(m);
      if (!more) return more.status();
      if (!*more) return false;
      const auto it = wanted.find(m.channel_id);
      if (it == wanted.end()) continue;
      in.arrival_ns = static_cast<TimeNs>(m.log_time);
      if (it->second == Kind::kSilhouette) {
        if (!decode<pomnet::SilhouettePubSubType>(m.data, sil)) {
          ++undecodable;
          continue;
        }
        if (sil.room() != room_id) continue;
        in.mask_bytes = sil.mask();
        in.silhouette = from_idl(sil);  // its mask view is re-pointed at mask_bytes
        return true;
      }
      if (!decode<pomnet::UwbReadingPubSubType>(m.data, uwb)) {
        ++undecodable;
        continue;
      }
      if (uwb.room() != room_id) continue;
      in.uwb = from_idl(uwb);
      return true;
    }
  };
  auto summary = run_offline_recorded(fusion, source, estimates);
  if (!summary) return Status::error(path + ": " + summary.error());
  if (undecodable > 0) summary->missing_masks += undecodable;
  return summary;
}

}  // namespace pomnet::fusion
