#pragma once
// The fusion server's offline mode on an MCAP recording (`pomnet record`):
// the room's pomnet/silhouettes and pomnet/uwb messages (CDR) are decoded
// chunk by chunk, in log-time order, and fed to run_offline_recorded with
// arrival = log time. Samples of other rooms are skipped. Deterministic:
// the same file and options give byte-identical estimates.

#include <ostream>
#include <string>

#include "pomnet/fusion/offline.hpp"

namespace pomnet::fusion {

Result<OfflineSummary> run_offline_mcap(RoomFusion& fusion, const std::string& room_id, const std::string& path,
                                        std::ostream& estimates, std::ostream* tracks = nullptr);

}  // namespace pomnet::fusion
