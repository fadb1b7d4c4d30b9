#pragma once
// What an edge camera has done, for its NodeStatus heartbeat: counters since
// start, rates and processing-time percentiles over the last window. Updated
// by the frame loop, read by the status publisher on another thread.
// Pure: standard library only.

#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "pomnet/clock.hpp"

namespace pomnet::edge_camera {

enum class SourceState {
  kStarting,      // opening the source
  kRunning,       // frames arrive
  kStalled,       // live source: no frame for a while (reported, not acted on)
  kReconnecting,  // live source lost: re-opening with back-off
  kEnded,         // a file-like source has no more frames
  kStopped,       // stopped by a signal or --once
};
// "starting", "running", "stalled", "reconnecting", "source-ended", "stopped".
std::string_view to_string(SourceState s);

// Drop reasons (counter names are "dropped_" + reason).
inline constexpr std::string_view kDropCorrupt = "corrupt_frame";
inline constexpr std::string_view kDropWrongSize = "wrong_size";
inline constexpr std::string_view kDropPublishFailed = "publish_failed";
// Frames of a lighting change and of the relearning after it (not published:
// the fusion sees the camera as missing for them).
inline constexpr std::string_view kDropLightingChange = "lighting_change";
inline constexpr std::string_view kDropDetectorFailed = "detector_failed";

struct StatsSnapshot {
  TimeNs time_ns = 0;
  SourceState state = SourceState::kStarting;
  std::uint64_t frames_in = 0;        // frames read from the source (including skipped ones)
  std::uint64_t warmup = 0;           // frames used only to train the background
  std::uint64_t published = 0;        // silhouettes handed to the sinks successfully
  std::uint64_t bytes_published = 0;  // RLE mask bytes of those
  std::uint64_t source_lost = 0;      // live source stopped delivering
  std::uint64_t reconnects = 0;       // successful re-opens
  std::uint64_t lighting_changes = 0; // global lighting changes detected (each starts a relearn)
  std::map<std::string, std::uint64_t> dropped;  // by reason
  double fps_in = 0;          // frames in per second over the window
  double fps_published = 0;   // published per second over the window
  double processing_ms_p50 = 0;  // pipeline time per frame over the window
  double processing_ms_p99 = 0;
  double processing_ms_max = 0;
  double last_frame_age_s = -1;  // since the last frame read; -1 before the first
  std::vector<std::string> errors;  // recent, newest last (at most 8)
  std::uint64_t errors_total = 0;   // errors reported since start
  std::uint64_t dropped_total() const;
};

class RunStats {
 public:
  // window_ns: how far back rates and percentiles look.
  explicit RunStats(Clock& clock, TimeNs window_ns = 2 * kNsPerSecond);

  void set_state(SourceState s);
  void frame_in();
  void warmup();
  void published(std::size_t bytes);
  void dropped(std::string_view reason);
  void processing_time(double ms);
  void source_lost();
  void reconnected();
  void lighting_change();
  void error(std::string message);

  // stall_after_ns: a running live source with no frame for that long is
  // reported kStalled.
  StatsSnapshot snapshot(bool live, TimeNs stall_after_ns = 2 * kNsPerSecond) const;

 private:
  void trim(TimeNs now) const;
  Clock& clock_;
  TimeNs window_ns_;
  mutable std::mutex mutex_;
  StatsSnapshot totals_;
  TimeNs last_frame_ns_ = -1;
  mutable std::deque<TimeNs> in_times_, published_times_;
  mutable std::deque<std::pair<TimeNs, double>> processing_;
};

// The q-quantile (0..1, nearest rank) of values; 0 for none.
double percentile(std::vector<double> values, double q);

}  // namespace pomnet::edge_camera
