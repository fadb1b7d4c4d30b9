#include "pomnet/record/playback.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>

namespace pomnet::record {

std::uint64_t TimeSpec::resolve(std::uint64_t first) const {
  if (kind == Kind::kUtc) return ns < 0 ? 0 : static_cast<std::uint64_t>(ns);
  return first + static_cast<std::uint64_t>(std::max<std::int64_t>(ns, 0));
}

namespace {

bool digits(std::string_view s, std::size_t at, std::size_t n, int& out) {
  if (at + n > s.size()) return false;
  out = 0;
  for (std::size_t i = at; i < at + n; ++i) {
    if (s[i] < '0' || s[i] > '9') return false;
    out = out * 10 + (s[i] - '0');
  }
  return true;
}

Result<TimeSpec> parse_utc(std::string_view s) {
  const auto bad = [&] {
    return Status::error("expected a UTC time like 2026-12-13T10:00:00Z (optional .fraction, Z or +HH:MM), got \"" +
                         std::string(s) + "\"");
  };
  int y, mo, d, h, mi, se;
  if (!digits(s, 0, 4, y) || s.size() < 19 || s[4] != '-' || !digits(s, 5, 2, mo) || s[7] != '-' ||
      !digits(s, 8, 2, d) || (s[10] != 'T' && s[10] != 't' && s[10] != ' ') || !digits(s, 11, 2, h) ||
      s[13] != ':' || !digits(s, 14, 2, mi) || s[16] != ':' || !digits(s, 17, 2, se))
    return bad();
  if (mo < 1 || mo > 12 || d < 1 || d > 31 || h > 23 || mi > 59 || se > 60) return bad();
  std::size_t p = 19;
  std::int64_t frac_ns = 0;
  if (p < s.size() && s[p] == '.') {
    ++p;
    std::int64_t scale = 100'000'000;
    const std::size_t start = p;
    while (p < s.size() && s[p] >= '0' && s[p] <= '9') {
      frac_ns += (s[p] - '0') * scale;
      scale /= 10;
      ++p;
    }
    if (p == start) return bad();
  }
  std::int64_t zone_s = 0;
  if (p < s.size() && (s[p] == 'Z' || s[p] == 'z')) {
    ++p;
  } else if (p < s.size() && (s[p] == '+' || s[p] == '-')) {
    int zh, zm;
    const bool colon = p + 3 < s.size() && s[p + 3] == ':';
    if (!digits(s, p + 1, 2, zh) || !digits(s, p + (colon ? 4 : 3), 2, zm) || zh > 23 || zm > 59) return bad();
    zone_s = (s[p] == '+' ? 1 : -1) * (zh * 3600 + zm * 60);
    p += colon ? 6 : 5;
  } else {
    return Status::error("UTC time \"" + std::string(s) + "\" needs a zone: end it with Z (or +HH:MM)");
  }
  if (p != s.size()) return bad();
  std::tm tm{};
  tm.tm_year = y - 1900;
  tm.tm_mon = mo - 1;
  tm.tm_mday = d;
  tm.tm_hour = h;
  tm.tm_min = mi;
  tm.tm_sec = se;
  const std::time_t t = timegm(&tm);
  return TimeSpec{TimeSpec::Kind::kUtc, (static_cast<std::int64_t>(t) - zone_s) * 1'000'000'000LL + frac_ns};
}

}  // namespace

Result<TimeSpec> parse_time_spec(std::string_view text) {
  if (text.size() >= 10 && text[4] == '-') return parse_utc(text);
  const std::string s(text);
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || !std::isfinite(v) || v < 0)
    return Status::error("expected an offset in seconds (12.5, 12.5s, 250ms, 2m, 1h) or a UTC time "
                         "(2026-12-13T10:00:00Z), got \"" + s + "\"");
  const std::string unit(end);
  double scale = 1e9;
  if (unit.empty() || unit == "s") scale = 1e9;
  else if (unit == "ms") scale = 1e6;
  else if (unit == "us") scale = 1e3;
  else if (unit == "m" || unit == "min") scale = 60e9;
  else if (unit == "h") scale = 3600e9;
  else
    return Status::error("unknown unit \"" + unit + "\" in \"" + s + "\" (use s, ms, us, m or h)");
  return TimeSpec{TimeSpec::Kind::kOffset, static_cast<std::int64_t>(std::llround(v * scale))};
}

PlaybackClock::PlaybackClock(double rate, bool start_paused, std::int64_t now_ns)
    : rate_(rate), paused_(start_paused), base_wall_(now_ns) {}

std::optional<std::int64_t> PlaybackClock::deadline(std::int64_t offset_ns, std::int64_t now_ns) const {
  if (step_pending_) return now_ns;
  if (paused_) return std::nullopt;
  return base_wall_ + static_cast<std::int64_t>(static_cast<double>(offset_ns - base_offset_) / rate_);
}

void PlaybackClock::played(std::int64_t offset_ns, std::int64_t now_ns) {
  last_played_ = offset_ns;
  if (step_pending_) {
    step_pending_ = false;
    base_offset_ = offset_ns;
    base_wall_ = now_ns;
  }
}

void PlaybackClock::pause(std::int64_t now_ns) {
  if (paused_) return;
  // Resume continues from here: the position now, not a burst.
  base_offset_ = std::max(position(now_ns), last_played_);
  base_wall_ = now_ns;
  paused_ = true;
}

void PlaybackClock::resume(std::int64_t now_ns) {
  if (!paused_) return;
  paused_ = false;
  step_pending_ = false;
  base_offset_ = std::max(base_offset_, last_played_);
  base_wall_ = now_ns;
}

void PlaybackClock::step(std::int64_t now_ns) {
  if (!paused_) {
    pause(now_ns);
    return;
  }
  step_pending_ = true;
}

void PlaybackClock::restart(std::int64_t now_ns) {
  base_offset_ = 0;
  last_played_ = 0;
  base_wall_ = now_ns;
  step_pending_ = false;
}

std::int64_t PlaybackClock::position(std::int64_t now_ns) const {
  if (paused_) return base_offset_;
  return base_offset_ + static_cast<std::int64_t>(static_cast<double>(now_ns - base_wall_) * rate_);
}

void LatencyHistogram::add(double ms) {
  const double us = std::max(0.0, ms * 1000.0);
  const int bin = us >= kBins * 10.0 ? kBins : static_cast<int>(us / 10.0);
  ++bins_[static_cast<std::size_t>(bin)];
  ++count_;
  max_ = std::max(max_, ms);
}

double LatencyHistogram::percentile(double q) const {
  if (count_ == 0) return 0;
  const auto rank = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_)));
  std::uint64_t seen = 0;
  for (int i = 0; i <= kBins; ++i) {
    seen += bins_[static_cast<std::size_t>(i)];
    if (seen >= std::max<std::uint64_t>(rank, 1)) return i == kBins ? max_ : std::min(max_, (i + 1) * 0.01);
  }
  return max_;
}

std::string progress_line(double position_s, double total_s, double rate, std::uint64_t published, bool paused,
                          int bar_width) {
  const double frac = total_s > 0 ? std::clamp(position_s / total_s, 0.0, 1.0) : 1.0;
  const int filled = static_cast<int>(frac * bar_width + 0.5);
  std::string bar = "[" + std::string(static_cast<std::size_t>(filled), '#') +
                    std::string(static_cast<std::size_t>(bar_width - filled), '.') + "]";
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s %8.2f / %.2f s %5.1f %%  %.2fx  %llu published%s", bar.c_str(), position_s,
                total_s, 100 * frac, rate, static_cast<unsigned long long>(published), paused ? "  PAUSED" : "");
  return buf;
}

}  // namespace pomnet::record
