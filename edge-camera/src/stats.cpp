#include "pomnet/edge_camera/stats.hpp"

#include <algorithm>
#include <cmath>

namespace pomnet::edge_camera {

std::string_view to_string(SourceState s) {
  switch (s) {
    case SourceState::kStarting: return "starting";
    case SourceState::kRunning: return "running";
    case SourceState::kStalled: return "stalled";
    case SourceState::kReconnecting: return "reconnecting";
    case SourceState::kEnded: return "source-ended";
    case SourceState::kStopped: return "stopped";
  }
  return "unknown";
}

std::uint64_t StatsSnapshot::dropped_total() const {
  std::uint64_t n = 0;
  for (const auto& [reason, count] : dropped) n += count;
  return n;
}

double percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0;
  q = std::clamp(q, 0.0, 1.0);
  // Nearest rank: the smallest value with at least q of the values <= it.
  auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(values.size())));
  rank = std::clamp<std::size_t>(rank, 1, values.size()) - 1;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(rank), values.end());
  return values[rank];
}

RunStats::RunStats(Clock& clock, TimeNs window_ns) : clock_(clock), window_ns_(window_ns) {}

void RunStats::set_state(SourceState s) {
  std::lock_guard lock(mutex_);
  totals_.state = s;
}

void RunStats::frame_in() {
  const TimeNs now = clock_.now_ns();
  std::lock_guard lock(mutex_);
  ++totals_.frames_in;
  last_frame_ns_ = now;
  in_times_.push_back(now);
  trim(now);
}

void RunStats::warmup() {
  std::lock_guard lock(mutex_);
  ++totals_.warmup;
}

void RunStats::published(std::size_t bytes) {
  const TimeNs now = clock_.now_ns();
  std::lock_guard lock(mutex_);
  ++totals_.published;
  totals_.bytes_published += bytes;
  published_times_.push_back(now);
  trim(now);
}

void RunStats::dropped(std::string_view reason) {
  std::lock_guard lock(mutex_);
  ++totals_.dropped[std::string(reason)];
}

void RunStats::processing_time(double ms) {
  const TimeNs now = clock_.now_ns();
  std::lock_guard lock(mutex_);
  processing_.emplace_back(now, ms);
  trim(now);
}

void RunStats::source_lost() {
  std::lock_guard lock(mutex_);
  ++totals_.source_lost;
}

void RunStats::reconnected() {
  std::lock_guard lock(mutex_);
  ++totals_.reconnects;
}

void RunStats::lighting_change() {
  std::lock_guard lock(mutex_);
  ++totals_.lighting_changes;
}

void RunStats::error(std::string message) {
  std::lock_guard lock(mutex_);
  totals_.errors.push_back(std::move(message));
  ++totals_.errors_total;
  if (totals_.errors.size() > 8) totals_.errors.erase(totals_.errors.begin());
}

void RunStats::trim(TimeNs now) const {
  const TimeNs oldest = now - window_ns_;
  while (!in_times_.empty() && in_times_.front() < oldest) in_times_.pop_front();
  while (!published_times_.empty() && published_times_.front() < oldest) published_times_.pop_front();
  while (!processing_.empty() && processing_.front().first < oldest) processing_.pop_front();
  // Bound the memory whatever the rate.
  while (processing_.size() > 4096) processing_.pop_front();
}

StatsSnapshot RunStats::snapshot(bool live, TimeNs stall_after_ns) const {
  const TimeNs now = clock_.now_ns();
  std::lock_guard lock(mutex_);
  trim(now);
  StatsSnapshot s = totals_;
  s.time_ns = now;
  const double window_s = ns_to_seconds(window_ns_);
  s.fps_in = static_cast<double>(in_times_.size()) / window_s;
  s.fps_published = static_cast<double>(published_times_.size()) / window_s;
  std::vector<double> ms;
  ms.reserve(processing_.size());
  for (const auto& [t, v] : processing_) ms.push_back(v);
  s.processing_ms_p50 = percentile(ms, 0.5);
  s.processing_ms_p99 = percentile(ms, 0.99);
  s.processing_ms_max = ms.empty() ? 0 : *std::max_element(ms.begin(), ms.end());
  s.last_frame_age_s = last_frame_ns_ < 0 ? -1 : ns_to_seconds(now - last_frame_ns_);
  if (live && s.state == SourceState::kRunning && last_frame_ns_ >= 0 && now - last_frame_ns_ > stall_after_ns) {
    s.state = SourceState::kStalled;
  }
  return s;
}

}  // namespace pomnet::edge_camera
