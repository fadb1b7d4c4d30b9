#pragma once
// Watches each source's capture-to-arrival delay to find a box whose clock is
// off from the rest of the room.
//
// Each box stamps capture times with its own clock; the server stamps arrival
// with its own. A source's delay (arrival - capture) is its true latency plus
// the clocks' difference. Over a window, the smallest delay is the part that
// does not vary (queueing only adds), so
//     offset(source) = reference - min delay(source),
// where the reference is the median of the cameras' minimum delays: the room,
// not the server's clock, is what the sets are aligned to, and a minority of
// skewed boxes does not move the median. A positive offset is a source whose
// clock runs ahead of the room (its frames claim a later capture).
//
// A source is out of tolerance when |offset| > tolerance over a full window
// (every delay in it was off, so it is consistent, not a hiccup). With the
// correction on, a source's capture times are shifted by its offset, but only
// while its delays are steady (spread within the tolerance): with jittery
// arrivals the estimate is not trustworthy and the correction is refused.
//
// What this cannot tell apart: an edge that is slow to process (its capture
// stamp is right, its arrival late) looks like a clock that runs behind. The
// correction therefore assumes the edges' capture-to-publish times are alike.
//
// Pure: times are parameters, nothing sleeps.

#include <cstddef>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "pomnet/clock.hpp"

namespace pomnet::align {

enum class ClockCorrection { off, estimate };

struct ClockWatchOptions {
  TimeNs tolerance_ns = 10 * kNsPerMs;  // a quarter of a frame period at 25 fps
  std::size_t window = 50;             // delays kept per source: 2 s at 25 fps
  ClockCorrection correction = ClockCorrection::off;
};

struct SourceClock {
  std::string id;
  bool reference = false;             // a camera: counts in the room's reference
  std::optional<TimeNs> offset_ns;    // once the window is full
  TimeNs spread_ns = 0;               // 90th percentile minus minimum delay
  bool out_of_tolerance = false;
  TimeNs correction_ns = 0;           // subtracted from its capture times
  bool correction_refused = false;    // correction on, but arrivals too jittery
};

class ClockWatch {
 public:
  // `cameras` make the room's reference; other sources (the UWB gateway) are
  // added with add_source and judged against it.
  ClockWatch(const std::vector<std::string>& cameras, ClockWatchOptions options);

  std::size_t add_source(const std::string& id);

  // Records one sample and returns the capture time to use: the sample's own,
  // or corrected by the source's offset when the correction is on and allowed.
  TimeNs observe(std::size_t source, TimeNs capture_ns, TimeNs arrival_ns);

  const std::vector<SourceClock>& sources() const { return sources_; }
  const ClockWatchOptions& options() const { return options_; }

  // Whether the source's capture times, as observe() returns them (corrected
  // or not), are more than the tolerance off the room's.
  bool misaligned(std::size_t source) const;

  // "cam2 runs 0.250 s ahead of the room", or "" when in tolerance / unknown.
  std::string describe(std::size_t source) const;

 private:
  void update_reference();
  void judge(std::size_t source);

  ClockWatchOptions options_;
  std::vector<SourceClock> sources_;
  std::vector<std::deque<TimeNs>> delays_;
  std::vector<std::optional<TimeNs>> min_delay_;
  std::optional<TimeNs> reference_ns_;
};

}  // namespace pomnet::align
