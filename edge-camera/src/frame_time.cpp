#include "pomnet/edge_camera/frame_time.hpp"

#include <algorithm>
#include <cmath>

namespace pomnet::edge_camera {

std::optional<TimeNs> monotonic_ms_to_utc(double buffer_ms, TimeNs monotonic_now_ns, TimeNs utc_now_ns) {
  if (!std::isfinite(buffer_ms) || buffer_ms <= 0) return std::nullopt;
  const auto buffer_ns = static_cast<TimeNs>(std::llround(buffer_ms * 1e6));
  const TimeNs age = monotonic_now_ns - buffer_ns;
  if (age < 0 || age > 5 * kNsPerSecond) return std::nullopt;
  return utc_now_ns - age;
}

TimeNs StreamTimeMapper::map(double stream_ms, TimeNs host_now_ns) {
  if (!std::isfinite(stream_ms)) {
    differences_.clear();
    last_stream_ms_.reset();
    return host_now_ns;
  }
  if (last_stream_ms_ && stream_ms <= *last_stream_ms_) differences_.clear();  // restarted: map anew
  last_stream_ms_ = stream_ms;
  const auto stream_ns = static_cast<TimeNs>(std::llround(stream_ms * 1e6));
  differences_.push_back(host_now_ns - stream_ns);
  if (differences_.size() > window_) differences_.pop_front();
  return stream_ns + *std::min_element(differences_.begin(), differences_.end());
}

}  // namespace pomnet::edge_camera
