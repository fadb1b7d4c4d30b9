#include "pomnet/fusion/offline_mcap.hpp"

#include <algorithm>
#include <map>

#include "pomnet/dds/cdr.hpp"
#include "pomnet/fusion/convert.hpp"
#include "pomnet/mcap/mcap.hpp"

namespace pomnet::fusion {
namespace {

enum class Kind { kSilhouette, kUwb };

}  // namespace

Result<OfflineSummary> run_offline_mcap(RoomFusion& fusion, const std::string& room_id, const std::string& path,
                                        std::ostream& estimates, std::ostream* tracks) {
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
        if (!dds::from_cdr(m.data, sil)) {
          ++undecodable;
          continue;
        }
        if (sil.room() != room_id) continue;
        in.mask_bytes = sil.mask();
        in.silhouette = from_idl(sil);  // its mask view is re-pointed at mask_bytes
        return true;
      }
      if (!dds::from_cdr(m.data, uwb)) {
        ++undecodable;
        continue;
      }
      if (uwb.room() != room_id) continue;
      in.uwb = from_idl(uwb);
      return true;
    }
  };
  auto summary = run_offline_recorded(fusion, source, estimates, tracks);
  if (!summary) return Status::error(path + ": " + summary.error());
  if (undecodable > 0) summary->missing_masks += undecodable;
  return summary;
}

}  // namespace pomnet::fusion
