#pragma once
// The pure parts of pomnet replay, without DDS or a real clock, so that they
// are tested with a manual clock:
//   TimeSpec      --start/--end values: an offset ("12.5", "12.5s", "250ms",
//                 "2m", "1h") from the first message, or a UTC time in
//                 ISO 8601 ("2026-12-13T10:00:00Z", "...T10:00:00.25+01:00");
//   PlaybackClock recording time <-> wall time with a rate, pause, resume and
//                 single steps;
//   LatencyHistogram  bounded-memory percentiles of the publish lateness.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pomnet/status.hpp"

namespace pomnet::record {

struct TimeSpec {
  enum class Kind { kOffset, kUtc };
  Kind kind = Kind::kOffset;
  std::int64_t ns = 0;  // offset in ns, or UTC ns since the epoch
  // The log time it names in a recording whose first message is at `first`.
  std::uint64_t resolve(std::uint64_t first) const;
};

// Errors say what was expected; the caller adds the option's name.
Result<TimeSpec> parse_time_spec(std::string_view text);

// Maps recording offsets (ns of log time since the start of the played
// window) to wall deadlines (ns of a steady clock), for a rate factor.
// While paused no deadline is given; step() lets exactly one message go at
// once, and resuming continues from the last message played, so a pause or
// a step never makes the following messages rush to catch up.
class PlaybackClock {
 public:
  PlaybackClock(double rate, bool start_paused, std::int64_t now_ns);

  // The wall time at which the message at `offset_ns` is due; nullopt while
  // paused (unless a step is pending: then now).
  std::optional<std::int64_t> deadline(std::int64_t offset_ns, std::int64_t now_ns) const;
  // Tells the clock that the message at offset_ns was published at now_ns
  // (consumes a pending step).
  void played(std::int64_t offset_ns, std::int64_t now_ns);

  void pause(std::int64_t now_ns);
  void resume(std::int64_t now_ns);
  void toggle(std::int64_t now_ns) { paused_ ? resume(now_ns) : pause(now_ns); }
  // Paused: the next message goes now. Running: pauses (the next step plays one).
  void step(std::int64_t now_ns);
  // Restarts at offset 0 (a --loop round), keeping the paused state.
  void restart(std::int64_t now_ns);

  bool paused() const { return paused_; }
  bool step_pending() const { return step_pending_; }
  double rate() const { return rate_; }
  // Recording offset that corresponds to now (the progress bar's position).
  std::int64_t position(std::int64_t now_ns) const;

 private:
  double rate_;
  bool paused_;
  bool step_pending_ = false;
  std::int64_t base_wall_;    // wall time at which base_offset_ is due
  std::int64_t base_offset_ = 0;
  std::int64_t last_played_ = 0;
};

// Lateness in 10 us bins up to 1 s (then one overflow bin).
class LatencyHistogram {
 public:
  void add(double ms);
  std::uint64_t count() const { return count_; }
  double percentile(double q) const;  // ms, upper edge of the bin
  double max() const { return max_; }

 private:
  static constexpr int kBins = 100'000;
  std::vector<std::uint32_t> bins_ = std::vector<std::uint32_t>(kBins + 1, 0);
  std::uint64_t count_ = 0;
  double max_ = 0;
};

// One terminal line: "[#####.....]  12.3 / 60.0 s  20.5 %  1.00x  paused".
std::string progress_line(double position_s, double total_s, double rate, std::uint64_t published, bool paused,
                          int bar_width = 30);

}  // namespace pomnet::record
