#pragma once
// Where a camera's frames come from, chosen by one --source argument:
//
//   /dev/video0, video0, 0          a live V4L2 device (index N of /dev/videoN)
//   rtsp://host[:port]/path         a network stream (RTSP, or HTTP(S) MJPEG as
//   http://host[:port]/path.mjpg      IP cameras like the Axis 207W serve); live
//   frames/img_%04d.png             an image sequence (printf %d pattern); a file
//   recording.avi                   a video file OpenCV's FFmpeg backend reads; a file
//
// Capture time. Live sources: the host's UTC clock (the injected Clock) right
// after the grab returns. File-like sources: start_time + index / fps, so that
// several files given the same start time replay in step; the index is the
// frame's position in the file (0-based).
//
// Reading. read() returns one of: a frame; the end of a file-like source; a
// corrupt frame (decoded to nothing; skipped by the caller and counted); or,
// for live sources, a lost stream (the caller reconnects with back-off, see
// runner.hpp). Pure: OpenCV only, no DDS, no logging.

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include <opencv2/core.hpp>

#include "pomnet/clock.hpp"
#include "pomnet/status.hpp"

namespace pomnet::edge_camera {

enum class SourceKind { kVideoFile, kImageSequence, kDevice, kNetworkStream };
std::string_view to_string(SourceKind kind);

struct SourceSpec {
  SourceKind kind = SourceKind::kVideoFile;
  std::string location;  // path, pattern, URL, or /dev/videoN
  int device_index = -1; // kDevice only
  bool live() const { return kind == SourceKind::kDevice || kind == SourceKind::kNetworkStream; }
};

// Classifies a --source argument and checks what can be checked without
// opening it: a URL's scheme (rtsp, rtsps, http, https), host and port, a
// device's number, a sequence pattern's single %d conversion. Errors are one
// line naming the argument: `--source "ftp://x": unsupported URL scheme "ftp"
// (use rtsp://, rtsps://, http:// or https://)`.
Result<SourceSpec> parse_source(std::string_view argument);

struct SourceOptions {
  // File-like sources: capture time of frame 0, UTC ns.
  TimeNs start_time_ns = 0;
  // File-like sources: frames per second for the capture times; <= 0 takes
  // the file's own rate (CAP_PROP_FPS), or fallback_fps when it has none.
  double fps = 0;
  double fallback_fps = 25;
  // Live network sources: FFmpeg open and read timeouts.
  int open_timeout_ms = 5000;
  int read_timeout_ms = 2000;
};

struct Frame {
  cv::Mat image;                // as decoded: 8-bit, 1, 3 or 4 channels
  TimeNs capture_time_ns = 0;
  std::uint64_t index = 0;      // position in the source, 0-based, counting skipped frames
};

enum class ReadStatus {
  kFrame,    // `frame` is filled
  kEnd,      // a file-like source has no more frames
  kCorrupt,  // the frame at this index could not be decoded; it is skipped
  kLost,     // a live source stopped delivering (read failed or timed out)
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // Opens (or re-opens) the source; a Status naming it on failure.
  virtual Status open() = 0;
  virtual void close() = 0;
  virtual ReadStatus read(Frame& frame) = 0;
  virtual bool live() const = 0;
  // Frames per second the capture times use (files) or the device reports.
  virtual double fps() const = 0;
  virtual std::string describe() const = 0;
};

// The production source for a spec: OpenCV VideoCapture (FFmpeg backend for
// files and streams, V4L2 for devices, CAP_IMAGES for sequences). `clock`
// stamps live frames and must outlive the source.
std::unique_ptr<FrameSource> make_source(const SourceSpec& spec, const SourceOptions& options,
                                         Clock& clock);

}  // namespace pomnet::edge_camera
