#include "pomnet/edge_camera/source.hpp"

#include <cctype>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "pomnet/edge_camera/frame_time.hpp"

namespace pomnet::edge_camera {
namespace {

std::string in_quotes(std::string_view s) { return "\"" + std::string(s) + "\""; }

Status source_error(std::string_view argument, std::string_view what) {
  return Status::error("--source " + in_quotes(argument) + ": " + std::string(what));
}

bool all_digits(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  }
  return true;
}

// A printf pattern with exactly one integer conversion: %d, %0Nd or %Nd.
bool valid_sequence_pattern(std::string_view s) {
  int conversions = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '%') continue;
    if (i + 1 < s.size() && s[i + 1] == '%') {
      ++i;
      continue;
    }
    std::size_t j = i + 1;
    while (j < s.size() && std::isdigit(static_cast<unsigned char>(s[j]))) ++j;
    if (j >= s.size() || s[j] != 'd') return false;
    ++conversions;
    i = j;
  }
  return conversions == 1;
}

Result<SourceSpec> parse_url(std::string_view argument, std::size_t scheme_end) {
  std::string scheme(argument.substr(0, scheme_end));
  for (char& c : scheme) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (scheme != "rtsp" && scheme != "rtsps" && scheme != "http" && scheme != "https") {
    return source_error(argument, "unsupported URL scheme " + in_quotes(scheme) +
                                      " (use rtsp://, rtsps://, http:// or https://)");
  }
  std::string_view rest = argument.substr(scheme_end + 3);
  std::string_view authority = rest.substr(0, rest.find_first_of("/?#"));
  if (auto at = authority.rfind('@'); at != std::string_view::npos) authority.remove_prefix(at + 1);
  std::string_view host = authority;
  std::string_view port;
  if (!authority.empty() && authority.front() == '[') {  // [IPv6]:port
    auto close = authority.find(']');
    if (close == std::string_view::npos) return source_error(argument, "unterminated [IPv6] host");
    host = authority.substr(1, close - 1);
    std::string_view after = authority.substr(close + 1);
    if (!after.empty()) {
      if (after.front() != ':') return source_error(argument, "junk after the [IPv6] host");
      port = after.substr(1);
      if (port.empty()) return source_error(argument, "empty port");
    }
  } else if (auto colon = authority.rfind(':'); colon != std::string_view::npos) {
    host = authority.substr(0, colon);
    port = authority.substr(colon + 1);
    if (port.empty()) return source_error(argument, "empty port");
  }
  if (host.empty()) return source_error(argument, "URL has no host");
  for (char c : host) {
    if (std::isspace(static_cast<unsigned char>(c))) return source_error(argument, "space in the URL host");
  }
  if (!port.empty()) {
    int value = 0;
    auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
    if (ec != std::errc() || end != port.data() + port.size() || value < 1 || value > 65535) {
      return source_error(argument, "bad port " + in_quotes(port) + " (1..65535)");
    }
  }
  return SourceSpec{SourceKind::kNetworkStream, std::string(argument), -1};
}

// ---- Image sequence: our own reader, so that a corrupt file is skipped and
// counted rather than ending the sequence (OpenCV's CAP_IMAGES stops there).
class ImageSequenceSource final : public FrameSource {
 public:
  ImageSequenceSource(std::string pattern, const SourceOptions& options)
      : pattern_(std::move(pattern)), options_(options) {}

  Status open() override {
    // The first existing index among 0..9 (sequences often start at 0 or 1).
    for (int i = 0; i < 10; ++i) {
      if (std::filesystem::exists(path(i))) {
        first_ = i;
        next_ = 0;
        fps_ = options_.fps > 0 ? options_.fps : options_.fallback_fps;
        return Status::ok_status();
      }
    }
    return Status::error("cannot open image sequence " + in_quotes(pattern_) + ": no file " +
                         in_quotes(path(0)) + " (nor indices 1..9)");
  }
  void close() override {}
  ReadStatus read(Frame& frame) override {
    const std::string file = path(first_ + static_cast<long long>(next_));
    if (!std::filesystem::exists(file)) return ReadStatus::kEnd;
    frame.index = next_;
    frame.capture_time_ns = capture_time(options_.start_time_ns, fps_, next_);
    ++next_;
    frame.image = cv::imread(file, cv::IMREAD_UNCHANGED);
    if (frame.image.empty() || frame.image.depth() != CV_8U) return ReadStatus::kCorrupt;
    return ReadStatus::kFrame;
  }
  bool live() const override { return false; }
  double fps() const override { return fps_; }
  std::string describe() const override { return "image sequence " + in_quotes(pattern_); }

  static TimeNs capture_time(TimeNs start, double fps, std::uint64_t index) {
    return start + static_cast<TimeNs>(std::llround(static_cast<double>(index) * 1e9 / fps));
  }

 private:
  std::string path(long long i) const {
    std::vector<char> buffer(pattern_.size() + 32);
    std::snprintf(buffer.data(), buffer.size(), pattern_.c_str(), static_cast<int>(i));
    return buffer.data();
  }
  std::string pattern_;
  SourceOptions options_;
  int first_ = 0;
  std::uint64_t next_ = 0;
  double fps_ = 25;
};

// ---- Video file, device, network stream: cv::VideoCapture.
class CaptureSource final : public FrameSource {
 public:
  CaptureSource(SourceSpec spec, const SourceOptions& options, Clock& clock)
      : spec_(std::move(spec)), options_(options), clock_(clock) {}

  Status open() override {
    capture_.release();
    bool opened = false;
    switch (spec_.kind) {
      case SourceKind::kVideoFile:
        if (!std::filesystem::is_regular_file(spec_.location)) {
          return Status::error("cannot open video file " + in_quotes(spec_.location) + ": no such file");
        }
        opened = capture_.open(spec_.location, cv::CAP_FFMPEG);
        break;
      case SourceKind::kDevice:
        if (!std::filesystem::exists(spec_.location)) {
          return Status::error("cannot open device " + in_quotes(spec_.location) + ": no such device");
        }
        opened = capture_.open(spec_.device_index, cv::CAP_V4L2);
        break;
      case SourceKind::kNetworkStream:
        opened = capture_.open(spec_.location, cv::CAP_FFMPEG,
                               {cv::CAP_PROP_OPEN_TIMEOUT_MSEC, options_.open_timeout_ms,
                                cv::CAP_PROP_READ_TIMEOUT_MSEC, options_.read_timeout_ms});
        break;
      case SourceKind::kImageSequence:
        break;
    }
    if (!opened || !capture_.isOpened()) {
      return Status::error("cannot open " + describe() +
                           (spec_.kind == SourceKind::kVideoFile ? ": not a video OpenCV's FFmpeg backend reads"
                                                                 : ""));
    }
    double file_fps = capture_.get(cv::CAP_PROP_FPS);
    if (options_.fps > 0) {
      fps_ = options_.fps;
    } else if (std::isfinite(file_fps) && file_fps > 0 && file_fps < 1000) {
      fps_ = file_fps;
    } else {
      fps_ = options_.fallback_fps;
    }
    frame_count_ = spec_.kind == SourceKind::kVideoFile
                       ? static_cast<long long>(capture_.get(cv::CAP_PROP_FRAME_COUNT))
                       : -1;
    return Status::ok_status();
  }
  void close() override { capture_.release(); }

  ReadStatus read(Frame& frame) override {
    if (!capture_.isOpened()) return spec_.live() ? ReadStatus::kLost : ReadStatus::kEnd;
    if (!capture_.grab()) {
      if (spec_.live()) return ReadStatus::kLost;
      // A file: the end, unless the container says frames remain (then this
      // one was undecodable: skip it and go on).
      if (frame_count_ > 0 && static_cast<long long>(next_) + 1 < frame_count_ && failures_ < 16) {
        ++failures_;
        frame.index = next_++;
        return ReadStatus::kCorrupt;
      }
      return ReadStatus::kEnd;
    }
    failures_ = 0;
    frame.index = next_++;
    frame.capture_time_ns = spec_.live()
                                ? live_capture_time()
                                : ImageSequenceSource::capture_time(options_.start_time_ns, fps_, frame.index);
    if (!capture_.retrieve(frame.image) || frame.image.empty() || frame.image.depth() != CV_8U) {
      return ReadStatus::kCorrupt;
    }
    return ReadStatus::kFrame;
  }
  bool live() const override { return spec_.live(); }
  double fps() const override { return fps_; }
  std::string describe() const override {
    switch (spec_.kind) {
      case SourceKind::kDevice:
        return "device " + in_quotes(spec_.location) + " (capture times: its buffer timestamps, else the host clock)";
      case SourceKind::kNetworkStream:
        return "stream " + in_quotes(spec_.location) +
               " (capture times: its frame timestamps mapped to the host clock, else the host clock)";
      default: return "video file " + in_quotes(spec_.location);
    }
  }

 private:
  SourceSpec spec_;
  SourceOptions options_;
  Clock& clock_;
  // Right after grab(): the frame's own timestamp where the source has one
  // (frame_time.hpp), else the host clock now.
  TimeNs live_capture_time() {
    const TimeNs now = clock_.now_ns();
    const double own_ms = capture_.get(cv::CAP_PROP_POS_MSEC);
    if (spec_.kind == SourceKind::kNetworkStream) return stream_time_.map(own_ms, now);
    const TimeNs monotonic_now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                     std::chrono::steady_clock::now().time_since_epoch())
                                     .count();
    return monotonic_ms_to_utc(own_ms, monotonic_now, now).value_or(now);
  }

  cv::VideoCapture capture_;
  StreamTimeMapper stream_time_;
  double fps_ = 25;
  long long frame_count_ = -1;
  std::uint64_t next_ = 0;
  int failures_ = 0;
};

}  // namespace

std::string_view to_string(SourceKind kind) {
  switch (kind) {
    case SourceKind::kVideoFile: return "video-file";
    case SourceKind::kImageSequence: return "image-sequence";
    case SourceKind::kDevice: return "device";
    case SourceKind::kNetworkStream: return "network-stream";
  }
  return "unknown";
}

Result<SourceSpec> parse_source(std::string_view argument) {
  if (argument.empty()) return Status::error("--source: empty argument");
  if (auto scheme_end = argument.find("://"); scheme_end != std::string_view::npos) {
    if (scheme_end == 0) return source_error(argument, "URL has no scheme");
    return parse_url(argument, scheme_end);
  }
  std::string_view device = argument;
  if (device.starts_with("/dev/")) device.remove_prefix(5);
  if (device.starts_with("video")) {
    std::string_view number = device.substr(5);
    if (!all_digits(number) || number.size() > 4) {
      return source_error(argument, "not a video device (expected /dev/videoN)");
    }
    return SourceSpec{SourceKind::kDevice, "/dev/video" + std::string(number), std::stoi(std::string(number))};
  }
  if (all_digits(argument) && argument.size() <= 4) {
    return SourceSpec{SourceKind::kDevice, "/dev/video" + std::string(argument), std::stoi(std::string(argument))};
  }
  if (argument.find('%') != std::string_view::npos) {
    if (!valid_sequence_pattern(argument)) {
      return source_error(argument, "an image sequence pattern needs exactly one %d (or %0Nd) conversion");
    }
    return SourceSpec{SourceKind::kImageSequence, std::string(argument), -1};
  }
  return SourceSpec{SourceKind::kVideoFile, std::string(argument), -1};
}

std::unique_ptr<FrameSource> make_source(const SourceSpec& spec, const SourceOptions& options,
                                         Clock& clock) {
  if (spec.kind == SourceKind::kImageSequence) {
    return std::make_unique<ImageSequenceSource>(spec.location, options);
  }
  return std::make_unique<CaptureSource>(spec, options, clock);
}

}  // namespace pomnet::edge_camera
