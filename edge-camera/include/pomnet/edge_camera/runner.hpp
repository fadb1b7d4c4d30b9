#pragma once
// The frame loop of an edge camera: read a frame, run the pipeline, hand the
// silhouette to every sink (DDS, debug files), count everything in RunStats.
// Pure: it knows sinks only through the FrameSink interface, so a test runs
// it with in-memory sinks, a ManualClock and an in-memory source.
//
// Live sources that are lost are re-opened with exponential back-off
// (reconnect_initial, doubling up to reconnect_max, reset once a frame
// arrives): a dead camera costs one open attempt per back-off period, never a
// busy loop. Every wait is cut into slices of at most 100 ms that check the
// stop flag, so a signal stops the loop within a slice.
//
// File-like sources are paced at `rate` times their fps (1: real time, as the
// camera would deliver; 0: as fast as the pipeline goes).
//
// Frames go to the pipeline with their capture times. A lighting change the
// pipeline reports is counted (RunStats::lighting_change); that frame and the
// relearning ones after it are not published, counted as dropped
// "lighting_change": the fusion sees the camera as missing for about a second
// instead of a room-sized blob.

#include <atomic>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "pomnet/clock.hpp"
#include "pomnet/edge_camera/pipeline.hpp"
#include "pomnet/edge_camera/source.hpp"
#include "pomnet/edge_camera/stats.hpp"

namespace pomnet::edge_camera {

// One silhouette ready to go out. The references are valid during publish().
struct SilhouetteFrame {
  TimeNs capture_time_ns = 0;
  std::uint64_t frame_number = 0;  // the frame's index in the source
  int width = 0;                   // view size
  int height = 0;
  std::span<const std::uint8_t> mask;  // pomnet RLE bytes
  const cv::Mat& view_mask;        // CV_8UC1 0/255, view size
  const cv::Mat& undistorted;      // the frame after undistortion, processing size
};

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  // False when the silhouette could not be delivered (counted, never fatal).
  virtual bool publish(const SilhouetteFrame& frame) = 0;
  // Called once when the loop ends: deliver whatever is buffered.
  virtual void flush() {}
};

struct RunnerOptions {
  std::uint64_t max_frames = 0;  // --once N: stop after N frames in; 0 = no limit
  double rate = 1.0;             // file-like pacing factor; 0 = no pacing
  // File-like: frame 0 is due at max(now, this), so that several edge cameras
  // given the same future --start-time replay in step; empty: when it is read.
  std::optional<TimeNs> pace_start_ns;
  TimeNs reconnect_initial_ns = kNsPerSecond / 2;
  TimeNs reconnect_max_ns = 8 * kNsPerSecond;
};

enum class RunOutcome { kSourceEnded, kFrameLimit, kStopped };

class Runner {
 public:
  // Everything must outlive the runner. The source must already be open.
  Runner(FrameSource& source, Pipeline& pipeline, std::vector<FrameSink*> sinks, Clock& clock,
         RunStats& stats, RunnerOptions options = {});

  // Runs until the source ends, max_frames are in, or `stop` becomes true;
  // sinks are flushed before it returns.
  RunOutcome run(const std::atomic<bool>& stop);

 private:
  // Waits until t or stop; false when stopped.
  bool wait_until(TimeNs t, const std::atomic<bool>& stop);
  // Re-opens a lost live source; false when stopped first.
  bool reconnect(const std::atomic<bool>& stop);
  void handle(const Frame& frame);

  FrameSource& source_;
  Pipeline& pipeline_;
  std::vector<FrameSink*> sinks_;
  Clock& clock_;
  RunStats& stats_;
  RunnerOptions options_;
  TimeNs backoff_ns_;
};

}  // namespace pomnet::edge_camera
