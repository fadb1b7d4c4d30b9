#pragma once
// The DDS side of an edge camera: silhouettes out on pomnet/silhouettes in the
// room's partition, and RunStats into the StatusRegistry that the NodeStatus
// reporter publishes. The only edge-camera code that sees Fast DDS.

#include <chrono>
#include <memory>
#include <mutex>
#include <string>

#include "pomnet/dds/endpoint.hpp"
#include "pomnet/dds/participant.hpp"
#include "pomnet/dds/status_registry.hpp"
#include "pomnet/edge_camera/runner.hpp"
#include "pomnet/edge_camera/stats.hpp"

namespace pomnet::edge_camera {

// The IDL sample of one silhouette.
pomnet::Silhouette to_silhouette(const std::string& room, const std::string& camera,
                                 const SilhouetteFrame& frame);

class DdsSilhouetteSink final : public FrameSink {
 public:
  // A writer in partition pomnet.room.<room>. Throws when DDS refuses it.
  DdsSilhouetteSink(dds::Participant& participant, std::string room, std::string camera,
                    std::chrono::milliseconds linger = std::chrono::milliseconds(100));
  ~DdsSilhouetteSink() override;

  // Thread-safe with close(): after close() it returns false and touches no DDS object.
  bool publish(const SilhouetteFrame& frame) override;
  // Waits for acknowledgements (reliable readers) and lingers a little so the
  // transport delivers the last best-effort samples before the participant goes.
  void flush() override;
  // Deletes the writer; the participant may go after this.
  void close();
  std::uint64_t written() const;

 private:
  std::string room_, camera_;
  std::chrono::milliseconds linger_;
  mutable std::mutex mutex_;
  std::unique_ptr<dds::Writer<pomnet::Silhouette>> writer_;
  pomnet::Silhouette sample_;
  std::uint64_t written_ = 0;
};

// Copies a snapshot into the registry: counters frames_in, published,
// warmup, bytes_published, source_lost, reconnects, dropped_<reason>;
// gauges fps, fps_published, processing_ms_p50/p99/max, last_frame_age_s;
// state; errors not yet copied.
class RegistryBridge {
 public:
  explicit RegistryBridge(dds::StatusRegistry& registry) : registry_(registry) {}
  void update(const StatsSnapshot& snapshot);

 private:
  void set_counter(const std::string& name, std::uint64_t value);
  dds::StatusRegistry& registry_;
  std::uint64_t errors_seen_ = 0;
};

}  // namespace pomnet::edge_camera
