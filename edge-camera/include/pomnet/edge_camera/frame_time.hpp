#pragma once
// Capture times from a live source's own frame timestamps, on the host's UTC
// clock (what every box in a room stamps with).
//
// - V4L2 devices stamp each buffer with CLOCK_MONOTONIC when the driver
//   filled it (OpenCV's CAP_PROP_POS_MSEC): converted exactly, by the
//   host's current UTC - monotonic difference. That is when the sensor
//   delivered the frame, before any queueing in the driver or in this process.
// - Network streams (RTSP, HTTP) carry presentation times in the camera's own
//   clock and epoch (CAP_PROP_POS_MSEC from FFmpeg). They are mapped by the
//   smallest host-minus-stream difference seen over the last frames: the
//   frame that came through fastest fixes the offset, and network or decoder
//   delays of later frames do not move their capture times. A window (not all
//   time) lets the mapping follow a camera clock that drifts against the host.
// - Anything else, or a timestamp that is missing or implausible: the host
//   clock at grab.
//
// Pure: times are parameters.

#include <cstddef>
#include <deque>
#include <optional>

#include "pomnet/clock.hpp"

namespace pomnet::edge_camera {

// A V4L2 buffer time (ms of CLOCK_MONOTONIC) as UTC ns, given the host's
// clocks now; nullopt when the time is not one (zero, or not within 5 s
// before now: a driver that does not stamp, or one on another clock).
std::optional<TimeNs> monotonic_ms_to_utc(double buffer_ms, TimeNs monotonic_now_ns, TimeNs utc_now_ns);

class StreamTimeMapper {
 public:
  explicit StreamTimeMapper(std::size_t window = 250) : window_(window) {}

  // The capture time of a frame whose stream time is `stream_ms`, grabbed at
  // `host_now_ns`; the host time when the stream has no usable timestamp (not
  // finite). A time that does not increase is a restart: the mapping starts
  // over from that frame.
  TimeNs map(double stream_ms, TimeNs host_now_ns);

 private:
  std::size_t window_;
  std::optional<double> last_stream_ms_;
  std::deque<TimeNs> differences_;  // host - stream, newest last
};

}  // namespace pomnet::edge_camera
