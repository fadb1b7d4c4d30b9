#include "pomnet/clock_watch.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <utility>

namespace pomnet::align {

ClockWatch::ClockWatch(const std::vector<std::string>& cameras, ClockWatchOptions options)
    : options_(options) {
  if (options_.window < 2) options_.window = 2;
  for (const auto& c : cameras) {
    add_source(c);
    sources_.back().reference = true;
  }
}

std::size_t ClockWatch::add_source(const std::string& id) {
  SourceClock source;
  source.id = id;
  sources_.push_back(std::move(source));
  delays_.emplace_back();
  min_delay_.emplace_back();
  return sources_.size() - 1;
}

TimeNs ClockWatch::observe(std::size_t source, TimeNs capture_ns, TimeNs arrival_ns) {
  auto& delays = delays_[source];
  delays.push_back(arrival_ns - capture_ns);
  if (delays.size() > options_.window) delays.pop_front();
  if (delays.size() == options_.window) {
    std::vector<TimeNs> sorted(delays.begin(), delays.end());
    std::sort(sorted.begin(), sorted.end());
    min_delay_[source] = sorted.front();
    sources_[source].spread_ns = sorted[sorted.size() * 9 / 10] - sorted.front();
    if (sources_[source].reference) update_reference();
    judge(source);
  }
  return capture_ns - sources_[source].correction_ns;
}

void ClockWatch::update_reference() {
  std::vector<TimeNs> mins;
  for (std::size_t s = 0; s < sources_.size(); ++s)
    if (sources_[s].reference && min_delay_[s]) mins.push_back(*min_delay_[s]);
  if (mins.empty()) return;
  std::nth_element(mins.begin(), mins.begin() + static_cast<std::ptrdiff_t>(mins.size() / 2), mins.end());
  reference_ns_ = mins[mins.size() / 2];
}

void ClockWatch::judge(std::size_t source) {
  auto& s = sources_[source];
  if (!reference_ns_ || !min_delay_[source]) return;
  const TimeNs offset = *reference_ns_ - *min_delay_[source];
  s.offset_ns = offset;
  s.out_of_tolerance = std::llabs(offset) > options_.tolerance_ns;
  if (options_.correction != ClockCorrection::estimate) return;
  // Steady arrivals only; a refused source keeps the correction it had, so
  // that its capture times do not jump back and forth.
  s.correction_refused = s.spread_ns > options_.tolerance_ns;
  if (s.correction_refused) return;
  // Small changes of the estimate are noise: leave the correction alone.
  if (std::llabs(offset - s.correction_ns) > options_.tolerance_ns / 4) s.correction_ns = offset;
}

bool ClockWatch::misaligned(std::size_t source) const {
  const auto& s = sources_[source];
  return s.offset_ns && std::llabs(*s.offset_ns - s.correction_ns) > options_.tolerance_ns;
}

std::string ClockWatch::describe(std::size_t source) const {
  const auto& s = sources_[source];
  if (!s.offset_ns || !s.out_of_tolerance) return {};
  char text[160];
  std::snprintf(text, sizeof text, "%s runs %.3f s %s the room", s.id.c_str(),
                std::fabs(static_cast<double>(*s.offset_ns)) / 1e9, *s.offset_ns > 0 ? "ahead of" : "behind");
  return text;
}

}  // namespace pomnet::align
