#include "pomnet/edge_camera/options.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "pomnet/dds/participant_options.hpp"
#include "pomnet/options/options.hpp"

namespace pomnet::edge_camera {

namespace {

constexpr const char* kName = "pomnet-edge-camera";

constexpr const char* kDescription = R"(Reads one camera's frames, undistorts them with the room's calibration,
subtracts the background (and/or detects people: --front-end), cleans the
mask up, scales it to the camera's POM view size, run-length codes it and
publishes a Silhouette (topic
pomnet/silhouettes, keyed by room and camera, partition pomnet.room.<room>)
per frame, and a NodeStatus (topic pomnet/status) every second.)";

constexpr const char* kFooter = R"(Exit codes of pomnet-edge-camera in particular: 0 also when the source
ended (after flushing) or --once N frames are done; 3 also when the camera
is not in the room; 4 when the source cannot be opened (no such file or
device, bad stream).)";

// An option whose value one of the pipeline's parse_* functions reads.
template <typename T, typename Parse>
CLI::Option* add_enum(CLI::App& app, const std::string& name, const std::string& metavar, const std::string& help,
                      T& target, Parse parse) {
  return options::add_parsed(
      app, name, metavar, help,
      [&target, parse](const std::string& v) {
        auto r = parse(v);
        if (!r) return r.status();
        target = *r;
        return Status::ok_status();
      },
      std::string(to_string(target)));
}

std::optional<double> number_of(std::string_view text) {
  const std::string s(text);
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || errno != 0 || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::string shortest(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

void add_all(CLI::App& app, AppOptions& o, dds::ParticipantOptions& dds_options) {
  options::setup(app, "--room FILE --camera ID --source SRC [options]", kFooter);
  app.description(kDescription);
  PipelineOptions& p = o.pipeline;

  const std::string req = "Required";
  app.add_option("--room", o.room_file, "room description (protobuf text, deploy/rooms/*.textproto)")
      ->option_text("FILE")
      ->group(req);
  app.add_option("--camera", o.camera_id, "the camera's id in that room")->option_text("ID")->group(req);
  app.add_option("--source", o.source,
                 "where frames come from:\n"
                 "  /dev/videoN (or videoN, or N)  a V4L2 device (live)\n"
                 "  rtsp://host[:port]/path        an RTSP stream (live)\n"
                 "  http(s)://host[:port]/path     an HTTP MJPEG stream (live)\n"
                 "  dir/img_%04d.png               an image sequence (%d pattern)\n"
                 "  file.avi                       a video file (FFmpeg backend)\n"
                 "Capture times (UTC): a device's from its driver's buffer\n"
                 "timestamps; a stream's from its frame timestamps, mapped onto\n"
                 "this host's clock by the fastest-arriving frame; the host clock\n"
                 "at grab when a live source gives none; files and sequences\n"
                 "from --start-time and the frame rate")
      ->option_text("SRC")
      ->group(req);

  dds::add_participant_options(app, dds_options);
  app.add_option("--node", o.node_name, "node name in NodeStatus (default edge-camera/<room>/<camera>)")
      ->option_text("NAME")
      ->group("DDS");
  app.add_flag("--no-publish", o.no_publish, "no DDS at all: only the debugging outputs below")->group("DDS");

  const std::string src = "Source";
  options::add_parsed(
      app, "--start-time", "T",
      "files and sequences: capture time of frame 0, as \"now\"\n"
      "(default), seconds since the Unix epoch (UTC, may have a\n"
      "fraction) or an integer with \"ns\" (e.g. 1700000000000000000ns);\n"
      "give several edge cameras the same T to replay in step:\n"
      "a T in the future also holds frame 0 back until T",
      [&o](const std::string& v) {
        if (v == "now") {
          o.start_time_ns.reset();
          return Status::ok_status();
        }
        auto t = parse_start_time(v);
        if (!t) return t.status();
        o.start_time_ns = *t;
        return Status::ok_status();
      })
      ->group(src);
  app.add_option("--fps", o.fps,
                 "files and sequences: frame rate for the capture times\n"
                 "(default: the file's own, else the room's camera fps)")
      ->option_text("F")
      ->check(options::number(0, 1000, true))
      ->group(src);
  app.add_option("--rate", o.rate, "files and sequences: replay at R times real time (0 = as fast as possible)")
      ->option_text("R")
      ->check(options::non_negative())
      ->group(src);
  options::add_seconds(app, "--reconnect-max", o.reconnect_max_s,
                       "live sources: longest wait between re-open attempts,\n"
                       "seconds (the wait starts at 0.5 s and doubles)",
                       0.5, 3600)
      ->group(src);

  const std::string pl = "Pipeline";
  add_enum(app, "--front-end", "F",
           "where the silhouettes come from:\n"
           "  bgsub      background subtraction (the options below)\n"
           "  hog        OpenCV's HOG people detector: filled boxes\n"
           "  dnn        a YOLO-style ONNX person detector: filled boxes\n"
           "  hog+bgsub  background subtraction AND the HOG boxes\n"
           "  dnn+bgsub  background subtraction AND the DNN boxes\n"
           "(+bgsub: the subtraction's silhouettes inside detected\n"
           "people, so that moved furniture and relearning residue\n"
           "away from people are cut)",
           p.front_end, [](const std::string& v) { return parse_front_end(v); })
      ->group(pl);
  add_enum(app, "--subtractor", "NAME", "mog2 or knn", p.subtractor,
           [](const std::string& v) { return parse_subtractor(v); })
      ->group(pl);
  app.add_option("--history", p.history, "background model history, frames: the learning rate is 1/N")
      ->option_text("N")
      ->check(options::whole(1, 100000))
      ->group(pl);
  app.add_option("--threshold", p.threshold, "MOG2 varThreshold (default 16) or KNN dist2Threshold\n(default 400)")
      ->option_text("X")
      ->check(options::positive())
      ->group(pl);
  app.add_option("--learning-rate", p.learning_rate,
                 "0..1, or negative for automatic: OpenCV's fast schedule\n"
                 "during warm-up, then 1/history")
      ->option_text("X")
      ->check(options::number(-1e300, 1))
      ->group(pl);
  app.add_option("--warmup", p.warmup_frames, "frames that only train the background model, not published")
      ->option_text("N")
      ->check(options::whole(0, 1000000))
      ->group(pl);
  add_enum(app, "--process-size", "S",
           "resolution of background subtraction and clean-up:\n"
           "view (the POM view size), half, or full",
           p.processing_size, [](const std::string& v) { return parse_processing_size(v); })
      ->group(pl);
  app.add_option("--open", p.open_size, "opening kernel size, processing pixels (0 = off)")
      ->option_text("N")
      ->check(options::whole(0, 31))
      ->group(pl);
  app.add_option("--close", p.close_size, "closing kernel size, processing pixels (0 = off)")
      ->option_text("N")
      ->check(options::whole(0, 31))
      ->group(pl);
  app.add_option("--min-blob-area", p.min_blob_area, "erase blobs smaller than N view pixels (0 = off)")
      ->option_text("N")
      ->check(options::whole(0, 100000000))
      ->group(pl);
  app.add_flag_callback("--no-undistort", [&p] { p.undistort = false; }, "frames are already undistorted")
      ->group(pl);
  options::add_parsed(
      app, "--shadow-ratio", "LO,HI",
      "shadows are never foreground: a pixel darker than the\n"
      "background by a ratio in [LO, HI] with nearly its\n"
      "chromaticity is shadow; LO is also MOG2/KNN's own shadow\n"
      "threshold; HI 0: only their test; LO 0: no shadow detection at all",
      [&p](const std::string& v) {
        const auto comma = v.find(',');
        const auto lo = comma == std::string::npos ? std::nullopt : number_of(std::string_view(v).substr(0, comma));
        const auto hi = comma == std::string::npos ? std::nullopt : number_of(std::string_view(v).substr(comma + 1));
        if (!lo || !hi || *lo < 0 || *lo >= 1 || (*hi != 0 && (*hi <= *lo || *hi > 1)))
          return Status::error("bad value \"" + v + "\" (LO,HI with 0 <= LO < HI <= 1, or HI = 0)");
        p.shadow_ratio_min = *lo;
        p.shadow_ratio_max = *hi;
        return Status::ok_status();
      },
      shortest(p.shadow_ratio_min) + "," + shortest(p.shadow_ratio_max))
      ->group(pl);
  app.add_option("--shadow-chroma", p.shadow_chroma,
                 "largest chromaticity ((b,g,r)/(b+g+r)) difference of a\n"
                 "shadow from the background (plus an allowance for sensor\n"
                 "noise on dark pixels)")
      ->option_text("D")
      ->check(options::number(0, 1))
      ->group(pl);
  app.add_flag_callback("--no-gain-compensation", [&p] { p.gain_compensation = false; },
                        "do not divide each frame by its brightness ratio to the\n"
                        "background (which absorbs lighting drift and auto-exposure)")
      ->group(pl);
  options::add_seconds(app, "--still-seconds", p.still_seconds,
                       "the model does not learn the foreground, so that people\n"
                       "who stand still stay in the silhouette; a pixel that has\n"
                       "been foreground for S seconds without a break is learned\n"
                       "(a moved chair becomes background) (0 = learn everything\n"
                       "at the learning rate; MOG2 only, KNN always learns everything)",
                       0, 1e6)
      ->group(pl);
  app.add_option("--lighting-share", p.lighting_share,
                 "a frame whose foreground covers more than X of the view\nis a lighting change (0 = off)")
      ->option_text("X")
      ->check(options::number(0, 1))
      ->group(pl);
  app.add_option("--lighting-gain", p.lighting_gain,
                 "a frame more than 1+X times brighter or darker than the\nbackground is a lighting change (0 = off)")
      ->option_text("X")
      ->check(options::number(0, 100))
      ->group(pl);
  options::add_seconds(app, "--relearn-seconds", p.relearn_seconds,
                       "after a lighting change the background is relearnt from\n"
                       "that frame for S seconds; that frame and these are not\n"
                       "published (the fusion treats the camera as missing) and are\n"
                       "counted in NodeStatus as lighting_changes (events) and\n"
                       "dropped_lighting_change",
                       0, 3600)
      ->group(pl);

  const std::string det = "Detectors (front ends hog, dnn, hog+bgsub, dnn+bgsub)";
  app.add_option("--detect-scale", p.detect_scale,
                 "the detector sees the undistorted frame at F times the\n"
                 "image size (HOG finds people from about 100 px tall: 2 for\n"
                 "small people, at 4x the cost)")
      ->option_text("F")
      ->check(options::number(0.1, 4))
      ->group(det);
  app.add_option("--detect-every", p.detect_every, "run the detector every N frames, boxes kept between")
      ->option_text("N")
      ->check(options::whole(1, 1000))
      ->group(det);
  app.add_option("--box-margin", p.box_margin, "each box grows by F of its size on every side")
      ->option_text("F")
      ->check(options::number(0, 1))
      ->group(det);
  app.add_option("--hog-threshold", p.hog_threshold, "minimum HOG SVM score of a box")
      ->option_text("X")
      ->check(options::number(-1e300, 1e300))
      ->group(det);
  app.add_option("--dnn-model", p.dnn_model,
                 "ONNX person detector (required by dnn front ends), run by\n"
                 "OpenCV's dnn module on the CPU; the frame is letterboxed\n"
                 "(grey 114) into the input as RGB / 255")
      ->option_text("FILE")
      ->group(det);
  options::add_parsed(
      app, "--dnn-size", "WxH", "network input size (N means NxN)",
      [&p](const std::string& v) {
        const auto x = v.find('x');
        auto whole = [](std::string_view t) -> std::optional<int> {
          int n = 0;
          const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), n);
          if (t.empty() || ec != std::errc() || end != t.data() + t.size() || n < 32 || n > 4096) return std::nullopt;
          return n;
        };
        const std::string_view sv(v);
        const auto w = whole(x == std::string::npos ? sv : sv.substr(0, x));
        const auto h = whole(x == std::string::npos ? sv : sv.substr(x + 1));
        if (!w || !h) return Status::error("bad value \"" + v + "\" (WxH or N, each 32..4096)");
        p.dnn_width = *w;
        p.dnn_height = *h;
        return Status::ok_status();
      },
      std::to_string(p.dnn_width) + "x" + std::to_string(p.dnn_height))
      ->group(det);
  add_enum(app, "--dnn-layout", "L",
           "the network's output tensor:\n"
           "  yolov5  [1, N, 4+1+C] or [N, 4+1+C]: cx, cy, w, h,\n"
           "          objectness, C class scores (YOLOv5/v7 exports;\n"
           "          score = objectness x class score)\n"
           "  yolov8  [1, 4+C, N], e.g. [1, 84, 8400]: cx, cy, w, h,\n"
           "          C class scores (YOLOv8/v11 exports)\n"
           "  auto    yolov8 when dims[1] < dims[2], else yolov5\n"
           "boxes in input pixels, or all in 0..1",
           p.dnn_layout, [](const std::string& v) { return parse_dnn_layout(v); })
      ->group(det);
  app.add_option("--dnn-threshold", p.dnn_threshold, "minimum person score, in (0, 1]")
      ->option_text("X")
      ->check(options::number(0, 1, true))
      ->group(det);
  app.add_option("--dnn-nms", p.dnn_nms, "non-maximum suppression IoU, in (0, 1]")
      ->option_text("X")
      ->check(options::number(0, 1, true))
      ->group(det);
  app.add_option("--dnn-class", p.dnn_class, "class index of \"person\" (0 in COCO)")
      ->option_text("N")
      ->check(options::whole(0, 100000))
      ->group(det);

  const std::string dbg = "Debugging";
  app.add_option("--once", o.once, "process N frames, then exit 0 (default: until the source ends)")
      ->option_text("N")
      ->check(options::whole(1, INT64_MAX))
      ->group(dbg);
  app.add_option("--write-masks", o.write_masks, "write each published mask as DIR/mask_<frame>.png")
      ->option_text("DIR")
      ->group(dbg);
  app.add_option("--write-overlay", o.write_overlay, "write the frame with its mask as DIR/overlay_<frame>.png")
      ->option_text("DIR")
      ->group(dbg);
  app.add_option("--log-level", o.log_level, "trace, debug, info, warn, error, critical or off")
      ->option_text("L")
      ->check(options::one_of({"trace", "debug", "info", "warn", "error", "critical", "off"}))
      ->group(dbg);
}

}  // namespace

Result<TimeNs> parse_start_time(std::string_view text) {
  if (text.ends_with("ns")) {
    const std::string_view digits = text.substr(0, text.size() - 2);
    long long v = 0;
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
    if (digits.empty() || ec != std::errc() || end != digits.data() + digits.size() || v < 0)
      return Status::error("--start-time: bad value \"" + std::string(text) + "\" (an integer >= 0 with ns)");
    return static_cast<TimeNs>(v);
  }
  const auto s = number_of(text);
  if (!s) return Status::error("--start-time: bad value \"" + std::string(text) +
                               "\" (now, seconds since the epoch, or an integer with ns)");
  if (*s < 0 || *s > 9.2e9) return Status::error("--start-time: out of range");
  return static_cast<TimeNs>(std::llround(*s * 1e9));
}

std::string help_text() {
  AppOptions o;
  dds::ParticipantOptions d;
  CLI::App app{"", kName};
  add_all(app, o, d);
  return options::help(app);
}

Result<AppOptions> parse_args(int argc, const char* const* argv) {
  AppOptions o;
  dds::ParticipantOptions d;
  CLI::App app{"", kName};
  add_all(app, o, d);
  const auto outcome = options::try_parse(app, argc, argv);
  if (outcome.kind == options::Outcome::Kind::kError) return Status::error(outcome.text);
  if (outcome.kind != options::Outcome::Kind::kGoOn) {
    o.help = true;
    o.help_output = outcome.text;
    return o;
  }
  o.profile_file = d.profile_file;
  o.profile_name = d.profile_name;
  o.domain_id = d.domain_id;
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
