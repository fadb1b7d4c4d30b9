#pragma once
// Publishes a StatusRegistry as a NodeStatus on pomnet/status once per period
// (1 s by default) from its own thread, plus a last one with state "stopped"
// when it stops. The clock gives the content (time_ns, uptime_s, rate_hz);
// the period is real (steady) time.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "pomnet/clock.hpp"
#include "pomnet/dds/endpoint.hpp"
#include "pomnet/dds/status_registry.hpp"

namespace pomnet::dds {

struct StatusReporterOptions {
  std::string node;  // unique node name, e.g. "edge-uwb/lab/rtls0" (the key)
  std::string kind;  // "edge-uwb", "edge-camera", ...
  std::string room;  // empty for nodes serving several rooms
  std::chrono::milliseconds period{1000};
  // rate_hz is this counter's increase per second between two heartbeats;
  // empty: rate_hz stays 0.
  std::string rate_counter;
  // Partitions of the status writer; empty: the default partition, where
  // monitors of every room find all nodes.
  std::vector<std::string> partitions;
};

// The NodeStatus for a snapshot at time now_ns (pure; used by the reporter).
pomnet::NodeStatus build_node_status(const StatusReporterOptions& options, const StatusSnapshot& snap,
                                     TimeNs now_ns, double uptime_s, double rate_hz);

class StatusReporter {
 public:
  StatusReporter(Participant& participant, StatusRegistry& registry, StatusReporterOptions options,
                 Clock& clock = SystemClock::instance());
  ~StatusReporter();  // stop()
  StatusReporter(const StatusReporter&) = delete;
  StatusReporter& operator=(const StatusReporter&) = delete;

  void start();  // starts the periodic thread
  // Publishes "stopped" once (waiting up to 0.3 s for matched readers to
  // acknowledge it) and joins the thread; idempotent.
  void stop();
  // Builds and publishes one heartbeat now; false when DDS refused it.
  bool publish_now();
  std::uint64_t published() const { return writer_.written(); }
  Writer<pomnet::NodeStatus>& writer() { return writer_; }

 private:
  void run();

  StatusRegistry& registry_;
  StatusReporterOptions options_;
  Clock& clock_;
  Writer<pomnet::NodeStatus> writer_;
  TimeNs start_ns_;
  std::mutex mutex_;  // guards the fields below and publish_now()
  std::condition_variable cv_;
  bool stopping_ = false;
  bool stopped_ = false;
  TimeNs last_ns_;
  std::uint64_t last_count_ = 0;
  std::thread thread_;
};

}  // namespace pomnet::dds
