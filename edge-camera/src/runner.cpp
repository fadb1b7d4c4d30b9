#include "pomnet/edge_camera/runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

namespace pomnet::edge_camera {
namespace {
constexpr TimeNs kSliceNs = 100 * kNsPerMs;
}

Runner::Runner(FrameSource& source, Pipeline& pipeline, std::vector<FrameSink*> sinks, Clock& clock,
               RunStats& stats, RunnerOptions options)
    : source_(source),
      pipeline_(pipeline),
      sinks_(std::move(sinks)),
      clock_(clock),
      stats_(stats),
      options_(options),
      backoff_ns_(options.reconnect_initial_ns) {}

bool Runner::wait_until(TimeNs t, const std::atomic<bool>& stop) {
  for (;;) {
    if (stop.load()) return false;
    const TimeNs now = clock_.now_ns();
    if (now >= t) return true;
    clock_.sleep_until(std::min(t, now + kSliceNs));
  }
}

bool Runner::reconnect(const std::atomic<bool>& stop) {
  stats_.set_state(SourceState::kReconnecting);
  source_.close();
  for (;;) {
    if (!wait_until(clock_.now_ns() + backoff_ns_, stop)) return false;
    backoff_ns_ = std::min(backoff_ns_ * 2, options_.reconnect_max_ns);
    if (Status s = source_.open(); s) {
      stats_.reconnected();
      stats_.set_state(SourceState::kRunning);
      return true;
    } else {
      stats_.error(s.message);
    }
  }
}

void Runner::handle(const Frame& frame) {
  const auto start = std::chrono::steady_clock::now();
  PipelineResult result = pipeline_.process(frame.image, frame.capture_time_ns);
  if (result.error != FrameError::kNone) {
    stats_.dropped(to_string(result.error));
    stats_.error("frame " + std::to_string(frame.index) + ": " + result.detail);
    return;
  }
  // A lighting change is counted once; its frame and the relearning after it
  // are not published (dropped "lighting_change"): the fusion sees this
  // camera as missing for them rather than a room-sized blob.
  if (result.lighting_change) stats_.lighting_change();
  if (result.relearning) {
    stats_.dropped(kDropLightingChange);
    return;
  }
  if (!result.warm) {
    stats_.warmup();
    return;
  }
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  stats_.processing_time(ms);
  SilhouetteFrame out{frame.capture_time_ns,
                      frame.index,
                      pipeline_.view_width(),
                      pipeline_.view_height(),
                      result.rle,
                      result.view_mask,
                      pipeline_.last_undistorted()};
  bool ok = true;
  for (FrameSink* sink : sinks_) ok = sink->publish(out) && ok;
  if (ok) {
    stats_.published(result.rle.size());
  } else {
    stats_.dropped(kDropPublishFailed);
  }
}

RunOutcome Runner::run(const std::atomic<bool>& stop) {
  stats_.set_state(SourceState::kRunning);
  const bool paced = !source_.live() && options_.rate > 0 && source_.fps() > 0;
  const double period_ns = paced ? 1e9 / (source_.fps() * options_.rate) : 0;
  TimeNs pace_start = -1;
  std::uint64_t frames_in = 0;
  RunOutcome outcome = RunOutcome::kStopped;
  Frame frame;
  for (;;) {
    if (stop.load()) {
      outcome = RunOutcome::kStopped;
      break;
    }
    if (options_.max_frames > 0 && frames_in >= options_.max_frames) {
      outcome = RunOutcome::kFrameLimit;
      break;
    }
    const ReadStatus status = source_.read(frame);
    if (status == ReadStatus::kEnd) {
      outcome = RunOutcome::kSourceEnded;
      break;
    }
    if (status == ReadStatus::kLost) {
      stats_.source_lost();
      stats_.error(source_.describe() + ": stopped delivering frames; reconnecting");
      if (!reconnect(stop)) {
        outcome = RunOutcome::kStopped;
        break;
      }
      continue;
    }
    ++frames_in;
    stats_.frame_in();
    if (status == ReadStatus::kCorrupt) {
      stats_.dropped(kDropCorrupt);
      stats_.error("frame " + std::to_string(frame.index) + ": could not be decoded");
      continue;
    }
    if (source_.live()) backoff_ns_ = options_.reconnect_initial_ns;
    if (paced) {
      if (pace_start < 0) pace_start = std::max(clock_.now_ns(), options_.pace_start_ns.value_or(0));
      const TimeNs due = pace_start + static_cast<TimeNs>(std::llround(period_ns * static_cast<double>(frames_in - 1)));
      if (!wait_until(due, stop)) {
        outcome = RunOutcome::kStopped;
        break;
      }
    }
    handle(frame);
  }
  for (FrameSink* sink : sinks_) sink->flush();
  stats_.set_state(outcome == RunOutcome::kSourceEnded ? SourceState::kEnded : SourceState::kStopped);
  return outcome;
}

}  // namespace pomnet::edge_camera
