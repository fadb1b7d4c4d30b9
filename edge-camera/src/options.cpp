#include "pomnet/edge_camera/options.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <string_view>

namespace pomnet::edge_camera {

const char* const kHelpText = R"(usage: pomnet-edge-camera --room FILE --camera ID --source SRC [options]

Reads one camera's frames, undistorts them with the room's calibration,
subtracts the background (and/or detects people: --front-end), cleans the
mask up, scales it to the camera's POM view size, run-length codes it and
publishes a Silhouette (topic
pomnet/silhouettes, keyed by room and camera, partition pomnet.room.<room>)
per frame, and a NodeStatus (topic pomnet/status) every second.

Required:
  --room FILE            room description (protobuf text, deploy/rooms/*.textproto)
  --camera ID            the camera's id in that room
  --source SRC           where frames come from:
                           /dev/videoN (or videoN, or N)  a V4L2 device (live)
                           rtsp://host[:port]/path        an RTSP stream (live)
                           http(s)://host[:port]/path     an HTTP MJPEG stream (live)
                           dir/img_%04d.png               an image sequence (%d pattern)
                           file.avi                       a video file (FFmpeg backend)

DDS:
  --profile FILE         Fast DDS XML profile (default: $FASTRTPS_DEFAULT_PROFILES_FILE,
                         else Fast DDS defaults)
  --profile-name NAME    participant profile in that file (default: its default profile)
  --domain N             DDS domain id, 0..232 (default 0)
  --node NAME            node name in NodeStatus (default edge-camera/<room>/<camera>)
  --no-publish           no DDS at all: only the debugging outputs below

Source:
  --start-time T         files and sequences: capture time of frame 0, as "now"
                         (default), seconds since the Unix epoch (UTC, may have a
                         fraction) or an integer with "ns" (e.g. 1700000000000000000ns);
                         give several edge cameras the same T to replay in step:
                         a T in the future also holds frame 0 back until T
  --fps F                files and sequences: frame rate for the capture times
                         (default: the file's own, else the room's camera fps)
  --rate R               files and sequences: replay at R times real time
                         (default 1; 0 = as fast as possible)
  --reconnect-max S      live sources: longest wait between re-open attempts,
                         seconds (default 8; the wait starts at 0.5 s and doubles)

Pipeline:
  --front-end F          where the silhouettes come from (default bgsub):
                           bgsub      background subtraction (the options below)
                           hog        OpenCV's HOG people detector: filled boxes
                           dnn        a YOLO-style ONNX person detector: filled boxes
                           hog+bgsub  background subtraction AND the HOG boxes
                           dnn+bgsub  background subtraction AND the DNN boxes
                         (+bgsub: the subtraction's silhouettes inside detected
                         people, so that moved furniture and relearning residue
                         away from people are cut)
  --subtractor NAME      mog2 (default) or knn
  --history N            background model history, frames: the learning rate is
                         1/N (default 100)
  --threshold X          MOG2 varThreshold (default 16) or KNN dist2Threshold
                         (default 400)
  --learning-rate X      0..1, or negative for automatic (default -1): OpenCV's
                         fast schedule during warm-up, then 1/history
  --warmup N             frames that only train the background model, not
                         published (default 25)
  --process-size S       resolution of background subtraction and clean-up:
                         view (default: the POM view size), half, or full
  --open N               opening kernel size, processing pixels (default 3, 0 = off)
  --close N              closing kernel size, processing pixels (default 5, 0 = off)
  --min-blob-area N      erase blobs smaller than N view pixels (default 0 = off)
  --no-undistort         frames are already undistorted
  --shadow-ratio LO,HI   shadows are never foreground: a pixel darker than the
                         background by a ratio in [LO, HI] with nearly its
                         chromaticity is shadow (default 0.5,0.95); LO is also
                         MOG2/KNN's own shadow threshold; HI 0: only their test;
                         LO 0: no shadow detection at all
  --shadow-chroma D      largest chromaticity ((b,g,r)/(b+g+r)) difference of a
                         shadow from the background (default 0.03, plus an
                         allowance for sensor noise on dark pixels)
  --no-gain-compensation do not divide each frame by its brightness ratio to the
                         background (which absorbs lighting drift and auto-exposure)
  --still-seconds S      the model does not learn the foreground, so that people
                         who stand still stay in the silhouette; a pixel that has
                         been foreground for S seconds without a break is learned
                         (a moved chair becomes background) (default 60;
                         0 = learn everything at the learning rate; MOG2 only,
                         KNN always learns everything)
  --lighting-share X     a frame whose foreground covers more than X of the view
                         is a lighting change (default 0.4; 0 = off)
  --lighting-gain X      a frame more than 1+X times brighter or darker than the
                         background is a lighting change (default 0.25; 0 = off)
  --relearn-seconds S    after a lighting change the background is relearnt from
                         that frame for S seconds (default 1); that frame and
                         these are not published (the fusion treats the camera
                         as missing) and are counted in NodeStatus as
                         lighting_changes (events) and dropped_lighting_change

Detectors (front ends hog, dnn, hog+bgsub, dnn+bgsub):
  --detect-scale F       the detector sees the undistorted frame at F times the
                         image size (default 1; HOG finds people from about 100 px
                         tall: 2 for small people, at 4x the cost)
  --detect-every N       run the detector every N frames, boxes kept between
                         (default 1)
  --box-margin F         each box grows by F of its size on every side (default 0.1)
  --hog-threshold X      minimum HOG SVM score of a box (default 0.3)
  --dnn-model FILE       ONNX person detector (required by dnn front ends), run by
                         OpenCV's dnn module on the CPU; the frame is letterboxed
                         (grey 114) into the input as RGB / 255
  --dnn-size WxH         network input size (default 640x640; N means NxN)
  --dnn-layout L         the network's output tensor:
                           yolov5  [1, N, 4+1+C] or [N, 4+1+C]: cx, cy, w, h,
                                   objectness, C class scores (YOLOv5/v7 exports;
                                   score = objectness x class score)
                           yolov8  [1, 4+C, N], e.g. [1, 84, 8400]: cx, cy, w, h,
                                   C class scores (YOLOv8/v11 exports)
                           auto    (default) yolov8 when dims[1] < dims[2], else yolov5
                         boxes in input pixels, or all in 0..1
  --dnn-threshold X      minimum person score (default 0.4)
  --dnn-nms X            non-maximum suppression IoU (default 0.45)
  --dnn-class N          class index of "person" (default 0, as in COCO)

Debugging:
  --once N               process N frames, then exit 0
  --write-masks DIR      write each published mask as DIR/mask_<frame>.png
  --write-overlay DIR    write the frame with its mask as DIR/overlay_<frame>.png
  --log-level L          trace, debug, info (default), warn, error, critical, off
  --help                 this text

Exit codes:
  0  the source ended (after flushing), --once N frames done, or SIGINT/SIGTERM
  1  failure while running (DDS participant, debug output)
  2  bad command line
  3  room file unreadable or invalid, or camera not in it
  4  the source cannot be opened (no such file or device, bad stream)
Errors are one line on stderr.
)";

namespace {

Status bad_value(std::string_view option, std::string_view value, std::string_view want) {
  return Status::error(std::string(option) + ": bad value \"" + std::string(value) + "\" (" +
                       std::string(want) + ")");
}

Result<long long> to_integer(std::string_view option, std::string_view text, long long lo, long long hi) {
  long long v = 0;
  auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || v < lo || v > hi) {
    return bad_value(option, text, "an integer in " + std::to_string(lo) + ".." + std::to_string(hi));
  }
  return v;
}

Result<double> to_number(std::string_view option, std::string_view text) {
  std::string s(text);
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || errno != 0 || !std::isfinite(v)) {
    return bad_value(option, text, "a number");
  }
  return v;
}

}  // namespace

Result<TimeNs> parse_start_time(std::string_view text) {
  if (text.ends_with("ns")) {
    auto v = to_integer("--start-time", text.substr(0, text.size() - 2), 0, INT64_MAX);
    if (!v) return v.status();
    return static_cast<TimeNs>(*v);
  }
  auto s = to_number("--start-time", text);
  if (!s) return Status::error("--start-time: bad value \"" + std::string(text) +
                               "\" (now, seconds since the epoch, or an integer with ns)");
  if (*s < 0 || *s > 9.2e9) return Status::error("--start-time: out of range");
  return static_cast<TimeNs>(std::llround(*s * 1e9));
}

Result<AppOptions> parse_args(int argc, const char* const* argv) {
  AppOptions o;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    auto value = [&]() -> Result<std::string_view> {
      if (i + 1 >= argc) return Status::error(std::string(arg) + ": missing value");
      return std::string_view(argv[++i]);
    };
#define POMNET_VALUE(var)            \
  auto var##_r = value();            \
  if (!var##_r) return var##_r.status(); \
  const std::string_view var = *var##_r
    if (arg == "--help" || arg == "-h") {
      o.help = true;
      return o;
    } else if (arg == "--room") {
      POMNET_VALUE(v);
      o.room_file = v;
    } else if (arg == "--camera") {
      POMNET_VALUE(v);
      o.camera_id = v;
    } else if (arg == "--source") {
      POMNET_VALUE(v);
      o.source = v;
    } else if (arg == "--profile") {
      POMNET_VALUE(v);
      o.profile_file = v;
    } else if (arg == "--profile-name") {
      POMNET_VALUE(v);
      o.profile_name = v;
    } else if (arg == "--domain") {
      POMNET_VALUE(v);
      auto n = to_integer(arg, v, 0, 232);
      if (!n) return n.status();
      o.domain_id = static_cast<int>(*n);
    } else if (arg == "--node") {
      POMNET_VALUE(v);
      o.node_name = v;
    } else if (arg == "--no-publish") {
      o.no_publish = true;
    } else if (arg == "--start-time") {
      POMNET_VALUE(v);
      if (v == "now") {
        o.start_time_ns.reset();
      } else {
        auto t = parse_start_time(v);
        if (!t) return t.status();
        o.start_time_ns = *t;
      }
    } else if (arg == "--fps") {
      POMNET_VALUE(v);
      auto f = to_number(arg, v);
      if (!f || *f <= 0 || *f > 1000) return bad_value(arg, v, "frames per second, 0 < F <= 1000");
      o.fps = *f;
    } else if (arg == "--rate") {
      POMNET_VALUE(v);
      auto f = to_number(arg, v);
      if (!f || *f < 0) return bad_value(arg, v, "a factor >= 0");
      o.rate = *f;
    } else if (arg == "--reconnect-max") {
      POMNET_VALUE(v);
      auto f = to_number(arg, v);
      if (!f || *f < 0.5 || *f > 3600) return bad_value(arg, v, "seconds, 0.5..3600");
      o.reconnect_max_s = *f;
    } else if (arg == "--subtractor") {
      POMNET_VALUE(v);
      auto s = parse_subtractor(v);
      if (!s) return s.status();
      o.pipeline.subtractor = *s;
    } else if (arg == "--history") {
      POMNET_VALUE(v);
      auto n = to_integer(arg, v, 1, 100000);
      if (!n) return n.status();
      o.pipeline.history = static_cast<int>(*n);
    } else if (arg == "--threshold") {
      POMNET_VALUE(v);
      auto f = to_number(arg, v);
      if (!f || *f <= 0) return bad_value(arg, v, "a number > 0");
      o.pipeline.threshold = *f;
    } else if (arg == "--learning-rate") {
      POMNET_VALUE(v);
      auto f = to_number(arg, v);
      if (!f || *f > 1) return bad_value(arg, v, "0..1, or negative for automatic");
      o.pipeline.learning_rate = *f;
    } else if (arg == "--warmup") {
      POMNET_VALUE(v);
      auto n = to_integer(arg, v, 0, 1000000);
      if (!n) return n.status();
      o.pipeline.warmup_frames = static_cast<int>(*n);
    } else if (arg == "--process-size") {
      POMNET_VALUE(v);
      auto s = parse_processing_size(v);
      if (!s) return s.status();
      o.pipeline.processing_size = *s;
    } else if (arg == "--open") {
      POMNET_VALUE(v);
      auto n = to_integer(arg, v, 0, 31);
      if (!n) return n.status();
      o.pipeline.open_size = static_cast<int>(*n);
    } else if (arg == "--close") {
      POMNET_VALUE(v);
      auto n = to_integer(arg, v, 0, 31);
      if (!n) return n.status();
      o.pipeline.close_size = static_cast<int>(*n);
    } else if (arg == "--min-blob-area") {
      POMNET_VALUE(v);
      auto n = to_integer(arg, v, 0, 100000000);
      if (!n) return n.status();
      o.pipeline.min_blob_area = static_cast<int>(*n);
    } else if (arg == "--no-undistort") {
      o.pipeline.undistort = false;
    } else if (arg == "--front-end") {
      POMNET_VALUE(v);
      auto f = parse_front_end(v);
      if (!f) return f.status();
      o.pipeline.front_end = *f;
    } else if (arg == "--shadow-ratio") {
      POMNET_VALUE(v);
      const auto comma = v.find(',');
      auto lo = comma == std::string_view::npos ? to_number(arg, v) : to_number(arg, v.substr(0, comma));
      auto hi = comma == std::string_view::npos ? to_number(arg, v) : to_number(arg, v.substr(comma + 1));
      if (comma == std::string_view::npos || !lo || !hi || *lo < 0 || *lo >= 1 ||
          (*hi != 0 && (*hi <= *lo || *hi > 1))) {
        return bad_value(arg, v, "LO,HI with 0 <= LO < HI <= 1, or HI = 0");
      }
      o.pipeline.shadow_ratio_min = *lo;
      o.pipeline.shadow_ratio_max = *hi;
    } else if (arg == "--shadow-chroma") {
      POMNET_VALUE(v);
      auto f = to_number(arg, v);
      if (!f || *f < 0 || *f > 1) return bad_value(arg, v, "0..1");
      o.pipeline.shadow_chroma = *f;
    } else if (arg == "--no-gain-compensation") {
      o.pipeline.gain_compensation = false;
    } else if (arg == "--still-seconds") {
      POMNET_VALUE(v);
      auto f = to_number(arg, v);
      if (!f || *f < 0 || *f > 1e6) return bad_value(arg, v, "seconds, 0..1e6 (0 = off)");
      o.pipeline.still_seconds = *f;
    } else if (arg == "--lighting-share") {
      POMNET_VALUE(v);
      auto f = to_number(arg, v);
      if (!f || *f < 0 || *f > 1) return bad_value(arg, v, "a share 0..1 (0 = off)");
      o.pipeline.lighting_share = *f;
    } else if (arg == "--lighting-gain") {
      POMNET_VALUE(v);
      auto f = to_number(arg, v);
      if (!f || *f < 0 || *f > 100) return bad_value(arg, v, "0..100 (0 = off)");
      o.pipeline.lighting_gain = *f;
    } else if (arg == "--relearn-seconds") {
      POMNET_VALUE(v);
      auto f = to_number(arg, v);
      if (!f || *f < 0 || *f > 3600) return bad_value(arg, v, "seconds, 0..3600");
      o.pipeline.relearn_seconds = *f;
    } else if (arg == "--detect-scale") {
      POMNET_VALUE(v);
      auto f = to_number(arg, v);
      if (!f || *f < 0.1 || *f > 4) return bad_value(arg, v, "a factor 0.1..4");
      o.pipeline.detect_scale = *f;
    } else if (arg == "--detect-every") {
      POMNET_VALUE(v);
      auto n = to_integer(arg, v, 1, 1000);
      if (!n) return n.status();
      o.pipeline.detect_every = static_cast<int>(*n);
    } else if (arg == "--box-margin") {
      POMNET_VALUE(v);
      auto f = to_number(arg, v);
      if (!f || *f < 0 || *f > 1) return bad_value(arg, v, "a share 0..1");
      o.pipeline.box_margin = *f;
    } else if (arg == "--hog-threshold") {
      POMNET_VALUE(v);
      auto f = to_number(arg, v);
      if (!f) return f.status();
      o.pipeline.hog_threshold = *f;
    } else if (arg == "--dnn-model") {
      POMNET_VALUE(v);
      o.pipeline.dnn_model = v;
    } else if (arg == "--dnn-size") {
      POMNET_VALUE(v);
      const auto x = v.find('x');
      auto w = to_integer(arg, x == std::string_view::npos ? v : v.substr(0, x), 32, 4096);
      auto h = to_integer(arg, x == std::string_view::npos ? v : v.substr(x + 1), 32, 4096);
      if (!w || !h) return bad_value(arg, v, "WxH or N, each 32..4096");
      o.pipeline.dnn_width = static_cast<int>(*w);
      o.pipeline.dnn_height = static_cast<int>(*h);
    } else if (arg == "--dnn-layout") {
      POMNET_VALUE(v);
      auto l = parse_dnn_layout(v);
      if (!l) return l.status();
      o.pipeline.dnn_layout = *l;
    } else if (arg == "--dnn-threshold") {
      POMNET_VALUE(v);
      auto f = to_number(arg, v);
      if (!f || *f <= 0 || *f > 1) return bad_value(arg, v, "a score in (0, 1]");
      o.pipeline.dnn_threshold = *f;
    } else if (arg == "--dnn-nms") {
      POMNET_VALUE(v);
      auto f = to_number(arg, v);
      if (!f || *f <= 0 || *f > 1) return bad_value(arg, v, "an IoU in (0, 1]");
      o.pipeline.dnn_nms = *f;
    } else if (arg == "--dnn-class") {
      POMNET_VALUE(v);
      auto n = to_integer(arg, v, 0, 100000);
      if (!n) return n.status();
      o.pipeline.dnn_class = static_cast<int>(*n);
    } else if (arg == "--once") {
      POMNET_VALUE(v);
      auto n = to_integer(arg, v, 1, INT64_MAX);
      if (!n) return n.status();
      o.once = static_cast<std::uint64_t>(*n);
    } else if (arg == "--write-masks") {
      POMNET_VALUE(v);
      o.write_masks = v;
    } else if (arg == "--write-overlay") {
      POMNET_VALUE(v);
      o.write_overlay = v;
    } else if (arg == "--log-level") {
      POMNET_VALUE(v);
      if (v != "trace" && v != "debug" && v != "info" && v != "warn" && v != "error" &&
          v != "critical" && v != "off") {
        return bad_value(arg, v, "trace, debug, info, warn, error, critical or off");
      }
      o.log_level = v;
    } else {
      return Status::error("unknown option \"" + std::string(arg) + "\" (see --help)");
    }
#undef POMNET_VALUE
  }
  if (o.room_file.empty()) return Status::error("--room FILE is required (see --help)");
  if (o.camera_id.empty()) return Status::error("--camera ID is required (see --help)");
  if (o.source.empty()) return Status::error("--source SRC is required (see --help)");
  auto spec = parse_source(o.source);
  if (!spec) return spec.status();
  o.source_spec = *spec;
  if ((o.pipeline.front_end == FrontEnd::kDnn || o.pipeline.front_end == FrontEnd::kDnnBgsub) &&
      o.pipeline.dnn_model.empty()) {
    return Status::error("--front-end " + std::string(to_string(o.pipeline.front_end)) +
                         ": needs --dnn-model FILE.onnx (see --help)");
  }
  if (o.no_publish && o.write_masks.empty() && o.write_overlay.empty() && o.once == 0) {
    return Status::error("--no-publish: give --write-masks, --write-overlay or --once, or nothing would come out");
  }
  return o;
}

}  // namespace pomnet::edge_camera
