#pragma once
// The fusion server over DDS: one or more rooms, each with its own
// RoomFusion, worker thread, writers and NodeStatus heartbeat.
//
// One Silhouette reader and one UwbReading reader subscribe to the served
// rooms' partitions; their callbacks (DDS listener threads) only copy the
// sample into its room's bounded queue. Each room's worker takes its queue,
// feeds its RoomFusion, solves the sets that are ready and publishes an
// OccupancyMap and a Detections per set. Rooms therefore solve in parallel on
// the available cores. A sample of a room the server does not serve is
// ignored and counted (in the server's own NodeStatus, node <prefix>); a full
// queue drops the oldest input and counts it (in the room's, <prefix>/<room>).
// stop() finishes the sets in hand, publishes them, then returns.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "pomnet/clock.hpp"
#include "pomnet/config/room.hpp"
#include "pomnet/dds/participant.hpp"
#include "pomnet/dds/status_registry.hpp"
#include "pomnet/dds/status_reporter.hpp"
#include "pomnet/fusion/room_fusion.hpp"

namespace pomnet::fusion {

struct ServerOptions {
  FusionOptions fusion;
  std::string node_prefix = "fusion-server";  // node names: <prefix>/<room>
  std::size_t queue_limit = 512;              // per room, inputs waiting
  // A camera with no silhouette for this long is reported silent in NodeStatus.
  std::chrono::milliseconds silence{1000};
  std::chrono::milliseconds status_period{1000};
  // OWNERSHIP_STRENGTH of the occupancy and detections writers (exclusive
  // ownership, common/dds/qos.hpp): of the servers publishing one room,
  // readers see only the live one with the highest strength. A standby runs
  // with a lower value and takes over within the 750 ms liveliness lease.
  std::uint32_t ownership_strength = 100;
  // Solving has fallen behind when a ready set waited longer than this for
  // its room's solver while a newer set is ready too: it is skipped
  // (sets_skipped_behind), so latency stays bounded. One frame period at 25
  // frames/s. Sets that arrive late together (a stalled network) did not
  // wait and are all solved.
  std::chrono::milliseconds max_wait{40};
};

class FusionServer {
 public:
  // Throws std::runtime_error naming the room when a room cannot be set up.
  FusionServer(dds::Participant& participant, const std::vector<config::Room>& rooms,
               ServerOptions options = {}, Clock& clock = SystemClock::instance());
  ~FusionServer();  // stop()
  FusionServer(const FusionServer&) = delete;
  FusionServer& operator=(const FusionServer&) = delete;

  void start();
  // Finishes and publishes the sets in hand; idempotent.
  void stop();

  std::size_t room_count() const;
  // The status counters of room i (for tests and the progress line).
  const dds::StatusRegistry& room_status(std::size_t i) const;
  // Sets published by all rooms so far.
  std::uint64_t sets_published() const;

 private:
  class Room;
  class Inputs;
  ServerOptions options_;  // the rooms keep a reference
  dds::StatusRegistry status_;
  std::vector<std::unique_ptr<Room>> rooms_;
  std::unique_ptr<dds::StatusReporter> reporter_;
  std::unique_ptr<Inputs> inputs_;
};

}  // namespace pomnet::fusion
