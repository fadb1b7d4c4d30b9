// bench_edge_camera: per-frame time of the whole edge-camera pipeline
// (undistort, background subtraction or people detector, clean-up, resize,
// RLE encode; capture and decoding excluded: frames are decoded into memory
// first) and the silhouette bytes per frame, for each processing size,
// subtractor and front end; then the same on OpenCV's vtest.avi (768x576 real
// footage, opencv-doc) when it is installed.
// Run pinned to one core: `taskset -c 1 bench_edge_camera ...`.
//
//   bench_edge_camera [--video FILE] [--masks DIR] [--room FILE] [--camera ID]
//                     [--frames N] [--warmup N] [--detector-frames N] [--no-vtest]
//
// --video: 640x480 colour video (the simulator's video/<camera>.avi); default
// a synthetic one (textured background, noise, two moving blobs).
// --masks: the simulator's ideal masks (masks/<camera>/NNNNNN.png) to report
// the mean IoU of each configuration, i.e. what a smaller processing size
// costs in quality.
// --room/--camera: the calibration (default: deploy/rooms/paper-room.textproto, cam0).
// --detector-frames: frames timed for the HOG front ends (slow; default 40).
// "bgsub old" is the background subtraction as it was before selective
// update, gain compensation, the soft-shadow, ghost and lighting tests
// (history 500): the cost of those.

#include <sched.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <Eigen/Core>

#include "pomnet/config/room.hpp"
#include "pomnet/options/options.hpp"
#include "pomnet/edge_camera/pipeline.hpp"
#include "pomnet/edge_camera/stats.hpp"
#include "pomnet/geometry/camera_model.hpp"

using namespace pomnet;
using namespace pomnet::edge_camera;

namespace {

std::vector<cv::Mat> synthetic_video(int n) {
  cv::Mat small(61, 81, CV_8UC3);
  cv::RNG r(7);
  r.fill(small, cv::RNG::UNIFORM, 40, 200);
  cv::Mat background;
  cv::resize(small, background, cv::Size(640, 480), 0, 0, cv::INTER_LINEAR);
  std::vector<cv::Mat> frames;
  for (int i = 0; i < n; ++i) {
    cv::Mat f = background.clone();
    const int x1 = 50 + (i * 3) % 500, x2 = 560 - (i * 2) % 480;
    cv::ellipse(f, cv::Point(x1, 260), cv::Size(25, 110), 0, 0, 360, cv::Scalar(60, 50, 200), cv::FILLED);
    cv::ellipse(f, cv::Point(x2, 240), cv::Size(20, 90), 0, 0, 360, cv::Scalar(200, 180, 30), cv::FILLED);
    cv::Mat noise(f.size(), CV_8UC3);
    r.fill(noise, cv::RNG::NORMAL, 0, 3);
    f += noise;
    frames.push_back(f);
  }
  return frames;
}

double iou(const cv::Mat& a, const cv::Mat& b) {
  const int u = cv::countNonZero((a != 0) | (b != 0));
  return u == 0 ? 1.0 : static_cast<double>(cv::countNonZero((a != 0) & (b != 0))) / u;
}

struct Row {
  std::string name;
  double mean_ms, p50_ms, p99_ms, fps;
  double bytes_mean, bytes_max;
  double iou_mean;  // < 0: no masks
};

// The background subtraction as before this front end's robustness work.
PipelineOptions old_bgsub() {
  PipelineOptions o;
  o.history = 500;
  o.still_seconds = 0;
  o.gain_compensation = false;
  o.shadow_ratio_min = 0.5;
  o.shadow_ratio_max = 0;
  o.lighting_share = 0;
  o.lighting_gain = 0;
  return o;
}

Row run(const std::string& name, const geometry::CameraModel& camera, PipelineOptions options,
        const std::vector<cv::Mat>& frames, const std::vector<cv::Mat>& truth, int warmup,
        std::size_t max_timed = 0) {
  options.warmup_frames = warmup;
  auto p = Pipeline::create(camera, options);
  if (!p) {
    std::fprintf(stderr, "%s\n", p.error().c_str());
    std::exit(1);
  }
  std::vector<double> ms;
  std::vector<double> bytes;
  double iou_sum = 0;
  int iou_n = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (max_timed > 0 && ms.size() >= max_timed) break;
    const auto t0 = std::chrono::steady_clock::now();
    PipelineResult r = p->process(frames[i]);
    const auto t1 = std::chrono::steady_clock::now();
    if (r.error != FrameError::kNone) {
      std::fprintf(stderr, "%s: frame %zu: %s\n", name.c_str(), i, r.detail.c_str());
      std::exit(1);
    }
    if (!r.warm) continue;
    ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    bytes.push_back(static_cast<double>(r.rle.size()));
    if (i < truth.size() && !truth[i].empty() && truth[i].size() == r.view_mask.size()) {
      iou_sum += iou(r.view_mask, truth[i]);
      ++iou_n;
    }
  }
  Row row;
  row.name = name;
  double sum = 0;
  for (double v : ms) sum += v;
  row.mean_ms = ms.empty() ? 0 : sum / static_cast<double>(ms.size());
  row.p50_ms = percentile(ms, 0.5);
  row.p99_ms = percentile(ms, 0.99);
  row.fps = row.mean_ms > 0 ? 1000.0 / row.mean_ms : 0;
  double bsum = 0;
  for (double v : bytes) bsum += v;
  row.bytes_mean = bytes.empty() ? 0 : bsum / static_cast<double>(bytes.size());
  row.bytes_max = bytes.empty() ? 0 : *std::max_element(bytes.begin(), bytes.end());
  row.iou_mean = iou_n > 0 ? iou_sum / iou_n : -1;
  return row;
}

void print_rows(const std::vector<Row>& rows, double target) {
  std::printf("  %-16s %8s %8s %8s %9s %7s %10s %10s %8s\n", "config", "mean ms", "p50 ms", "p99 ms", "frames/s",
              "target", "bytes avg", "bytes max", "IoU");
  for (const Row& r : rows) {
    char iou_text[16] = "-";
    if (r.iou_mean >= 0) std::snprintf(iou_text, sizeof iou_text, "%.3f", r.iou_mean);
    std::printf("  %-16s %8.3f %8.3f %8.3f %9.1f %7s %10.0f %10.0f %8s\n", r.name.c_str(), r.mean_ms, r.p50_ms,
                r.p99_ms, r.fps, target <= 0 ? "-" : r.fps >= target ? "ok" : "MISSED", r.bytes_mean, r.bytes_max,
                iou_text);
  }
}

PipelineOptions front_end(FrontEnd f) {
  PipelineOptions o;
  o.front_end = f;
  return o;
}

// vtest.avi (768x576 walkers, no calibration: an ideal camera, view at half size).
void bench_vtest(int warmup, std::size_t detector_frames) {
  const char* const path = "/usr/share/doc/opencv-doc/examples/data/vtest.avi";
  if (!std::filesystem::exists(path)) {
    std::printf("\nvtest.avi: %s absent (apt-get install opencv-doc), skipped\n", path);
    return;
  }
  cv::VideoCapture cap(path, cv::CAP_FFMPEG);
  std::vector<cv::Mat> frames;
  cv::Mat f;
  while (cap.isOpened() && frames.size() < 400 && cap.read(f)) frames.push_back(f.clone());
  if (frames.empty()) {
    std::printf("\nvtest.avi: cannot read %s, skipped\n", path);
    return;
  }
  Eigen::Matrix3d K;
  K << 700, 0, 383.5, 0, 700, 287.5, 0, 0, 1;
  auto camera = geometry::CameraModel::from_matrices(K, {}, geometry::Pose{}, 768, 576, 384, 288, "vtest");
  if (!camera) {
    std::fprintf(stderr, "%s\n", camera.error().c_str());
    std::exit(1);
  }
  std::vector<Row> rows;
  rows.push_back(run("bgsub old", *camera, old_bgsub(), frames, {}, warmup));
  rows.push_back(run("bgsub", *camera, {}, frames, {}, warmup));
  rows.push_back(run("hog", *camera, front_end(FrontEnd::kHog), frames, {}, 0, detector_frames));
  rows.push_back(run("hog+bgsub", *camera, front_end(FrontEnd::kHogBgsub), frames, {}, warmup, detector_frames));
  std::printf("\nvtest.avi, %zu frames 768x576, view 384x288 (processing at view size; HOG on the full image):\n",
              frames.size());
  print_rows(rows, 0);
}

}  // namespace

int main(int argc, char** argv) {
  std::string video, masks, room_file = std::string(POMNET_SOURCE_DIR) + "/deploy/rooms/paper-room.textproto";
  std::string camera_id = "cam0";
  int max_frames = 400, warmup = 25, detector_frames = 40;
  bool vtest = true;
  CLI::App app{"Times the edge camera's silhouette pipeline per front end on simulated video, masks and\n"
               "OpenCV's vtest.avi.", "bench_edge_camera"};
  options::setup(app, "[options]");
  app.add_option("--video", video, "a video to time instead of simulating one (default: simulated)")
      ->option_text("FILE");
  app.add_option("--masks", masks, "the ideal masks of that video (default: none)")->option_text("DIR");
  app.add_option("--room", room_file, "room description")->option_text("FILE");
  app.add_option("--camera", camera_id, "the camera of the room")->option_text("ID");
  app.add_option("--frames", max_frames, "frames to time")->option_text("N")->check(options::whole(1, 1000000));
  app.add_option("--warmup", warmup, "warm-up frames (not timed)")->option_text("N")->check(options::whole(0, 1000000));
  app.add_option("--detector-frames", detector_frames, "frames to time the people detectors on")
      ->option_text("N")
      ->check(options::whole(1, 1000000));
  app.add_flag_callback("--no-vtest", [&vtest] { vtest = false; }, "skip OpenCV's vtest.avi");
  if (const auto code = options::parse(app, argc, argv)) return *code;
  auto room = config::load_room(room_file);
  if (!room) {
    std::fprintf(stderr, "%s\n", room.error().c_str());
    return 1;
  }
  const config::Camera* cfg = nullptr;
  for (const auto& c : room->cameras()) {
    if (c.id() == camera_id) cfg = &c;
  }
  if (cfg == nullptr) {
    std::fprintf(stderr, "no camera %s in %s\n", camera_id.c_str(), room_file.c_str());
    return 1;
  }

  std::vector<cv::Mat> frames;
  std::string input = "synthetic 640x480 moving blobs";
  if (!video.empty()) {
    cv::VideoCapture cap(video, cv::CAP_FFMPEG);
    cv::Mat f;
    while (cap.isOpened() && static_cast<int>(frames.size()) < max_frames && cap.read(f)) frames.push_back(f.clone());
    if (frames.empty()) {
      std::fprintf(stderr, "cannot read %s\n", video.c_str());
      return 1;
    }
    input = video;
  } else {
    frames = synthetic_video(max_frames);
  }
  std::vector<cv::Mat> truth;
  if (!masks.empty()) {
    for (std::size_t i = 0; i < frames.size(); ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "/%06zu.png", i);
      truth.push_back(cv::imread(masks + name, cv::IMREAD_GRAYSCALE));
    }
  }

  cpu_set_t set;
  CPU_ZERO(&set);
  sched_getaffinity(0, sizeof set, &set);
  const int cpus = CPU_COUNT(&set);
  std::printf("bench_edge_camera: %zu frames %dx%d from %s, camera %s of %s, warm-up %d\n", frames.size(),
              frames[0].cols, frames[0].rows, input.c_str(), camera_id.c_str(), room_file.c_str(), warmup);
  std::printf("CPUs allowed: %d%s; OpenCV threads: %d\n", cpus, cpus == 1 ? " (pinned)" : " (NOT pinned: use taskset -c 1)",
              cv::getNumThreads());
  cv::setNumThreads(1);  // one core, whatever the affinity

  auto camera_with_view = [&](int vw, int vh) {
    config::Camera c = *cfg;
    c.set_view_width(static_cast<unsigned>(vw));
    c.set_view_height(static_cast<unsigned>(vh));
    auto m = geometry::CameraModel::from_config(c);
    if (!m) {
      std::fprintf(stderr, "%s\n", m.error().c_str());
      std::exit(1);
    }
    return *m;
  };
  const geometry::CameraModel room_camera = camera_with_view(static_cast<int>(cfg->view_width()),
                                                             static_cast<int>(cfg->view_height()));

  std::vector<Row> rows;
  struct Config {
    const char* name;
    Subtractor s;
    ProcessingSize size;
  };
  {
    PipelineOptions o = old_bgsub();
    rows.push_back(run("bgsub old view", room_camera, o, frames, truth, warmup));
  }
  for (const Config& c : {Config{"mog2 view", Subtractor::kMog2, ProcessingSize::kView},
                          Config{"mog2 half", Subtractor::kMog2, ProcessingSize::kHalf},
                          Config{"mog2 full", Subtractor::kMog2, ProcessingSize::kFull},
                          Config{"knn  view", Subtractor::kKnn, ProcessingSize::kView},
                          Config{"knn  full", Subtractor::kKnn, ProcessingSize::kFull}}) {
    PipelineOptions o;
    o.subtractor = c.s;
    o.processing_size = c.size;
    rows.push_back(run(c.name, room_camera, o, frames, truth, warmup));
  }
  std::printf("\nwhole pipeline, bgsub front end (mog2/knn: the new background model), view %dx%d "
              "(target >= 200 frames/s on one core):\n",
              room_camera.view_width(), room_camera.view_height());
  print_rows(rows, 200);

  std::vector<Row> detectors;
  const auto n_det = static_cast<std::size_t>(std::max(1, detector_frames));
  detectors.push_back(run("hog", room_camera, front_end(FrontEnd::kHog), frames, truth, 0, n_det));
  detectors.push_back(run("hog+bgsub", room_camera, front_end(FrontEnd::kHogBgsub), frames, truth, warmup, n_det));
  {
    PipelineOptions o = front_end(FrontEnd::kHog);
    o.detect_scale = 0.5;
    detectors.push_back(run("hog at half", room_camera, o, frames, truth, 0, n_det));
    o = front_end(FrontEnd::kHogBgsub);
    o.detect_every = 5;
    detectors.push_back(run("hog+bgsub /5", room_camera, o, frames, truth, warmup, n_det * 5));
  }
  std::printf("\npeople-detector front ends, %zu timed frames each (HOG on the undistorted %dx%d image; "
              "\"at half\": --detect-scale 0.5; \"/5\": --detect-every 5):\n",
              n_det, room_camera.image_width(), room_camera.image_height());
  print_rows(detectors, 0);

  std::printf("\nsilhouette bytes per frame by view size (mog2, processing at view size except 640x480 at full):\n");
  struct ViewCase {
    int w, h;
    double limit;
  };
  for (const ViewCase& v : {ViewCase{160, 120, 2048}, ViewCase{320, 240, 0}, ViewCase{640, 480, 8192}}) {
    PipelineOptions o;
    o.processing_size = v.w == 640 ? ProcessingSize::kFull : ProcessingSize::kView;
    const Row r = run("", camera_with_view(v.w, v.h), o, frames, {}, warmup);
    char verdict[48] = "";
    if (v.limit > 0) {
      std::snprintf(verdict, sizeof verdict, "target < %.0f: %s", v.limit, r.bytes_max < v.limit ? "ok" : "MISSED");
    }
    std::printf("  %3dx%-3d  mean %6.0f  max %6.0f bytes  (%.0f frames/s)  %s\n", v.w, v.h, r.bytes_mean,
                r.bytes_max, r.fps, verdict);
  }
  if (vtest) bench_vtest(warmup, n_det);
  return 0;
}
