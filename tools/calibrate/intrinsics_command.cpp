// pomnet calibrate intrinsics: chessboard images (or a video) -> image size,
// camera matrix and distortion of one camera of a room file.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "calibrate.hpp"
#include "pomnet/options/options.hpp"
#include "pomnet/tools/room_edit.hpp"

namespace pomnet::tools::calibrate {
namespace {

namespace fs = std::filesystem;

constexpr const char* kCommand = "intrinsics";
constexpr int kMinViews = 3;
constexpr int kDefaultVideoFrames = 40;

constexpr const char* kUsage = R"(--board COLSxROWS --square METRES --room FILE --camera ID
                                   [options] (IMAGE... | VIDEO))";

constexpr const char* kDescription = R"(Finds a chessboard in each image (or in frames sampled from one video): its
inner corners (cv::findChessboardCorners, refined by cv::cornerSubPix), then
calibrates the camera (cv::calibrateCamera, distortion k1 k2 p1 p2 k3).
Prints the camera matrix, the distortion, the RMS reprojection error, and
which images were used and which rejected (and why). Then writes
image_width, image_height, intrinsics and distortion into the camera's block
of the room file; the rest of the block (pose, view size, fps) is kept.)";

constexpr const char* kNotes = R"(At least 3 images (or frames) must show the whole board; 10 to 20 views, with
the board tilted and in every part of the image, give a good calibration.

The room file is rewritten (protobuf text format) only when the changed room
validates; comments and layout are not kept: the previous file stays as
FILE.bak.)";

struct Options {
  cv::Size board;
  double square = 0;
  std::string room;
  std::string camera;
  std::vector<std::string> inputs;
  int every = 0;  // 0: automatic
  bool fix_aspect_ratio = false;
  bool zero_tangent = false;
  bool dry_run = false;
};

// One image or frame where the board was found.
struct View {
  std::string name;
  std::vector<cv::Point2f> corners;
};

struct Views {
  cv::Size image_size;
  std::vector<View> used;
  std::vector<std::string> rejected;  // "name: why"
  int looked_at = 0;
};

bool is_video(const std::string& path) { return !cv::haveImageReader(path); }

// Looks for the board in one grey image; adds it to `views` as used or rejected.
void add_view(Views& views, const cv::Mat& grey, const std::string& name, cv::Size board) {
  ++views.looked_at;
  if (views.image_size.empty()) views.image_size = grey.size();
  if (grey.size() != views.image_size) {
    views.rejected.push_back(name + ": " + std::to_string(grey.cols) + "x" +
                             std::to_string(grey.rows) + ", not the size of the first image (" +
                             std::to_string(views.image_size.width) + "x" +
                             std::to_string(views.image_size.height) + ")");
    return;
  }
  View v;
  v.name = name;
  const int flags =
      cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK;
  if (!cv::findChessboardCorners(grey, board, v.corners, flags)) {
    views.rejected.push_back(name + ": no " + std::to_string(board.width) + "x" +
                             std::to_string(board.height) + " chessboard found");
    return;
  }
  // The refinement window must stay inside one square: at most 11 (half
  // size, OpenCV's sample), at most 40% of the shortest corner spacing.
  const auto corner = [&](int r, int c) {
    return v.corners[static_cast<std::size_t>(r * board.width + c)];
  };
  double spacing = 1e9;
  for (int r = 0; r < board.height; ++r)
    for (int c = 0; c < board.width; ++c) {
      if (c + 1 < board.width)
        spacing = std::min(spacing, cv::norm(corner(r, c) - corner(r, c + 1)));
      if (r + 1 < board.height)
        spacing = std::min(spacing, cv::norm(corner(r, c) - corner(r + 1, c)));
    }
  const int half = std::clamp(static_cast<int>(spacing * 0.4), 2, 11);
  cv::cornerSubPix(grey, v.corners, cv::Size(half, half), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.0001));
  views.used.push_back(std::move(v));
}

Result<Views> views_from_images(const Options& o) {
  Views views;
  for (const auto& path : o.inputs) {
    const cv::Mat grey = cv::imread(path, cv::IMREAD_GRAYSCALE);
    if (grey.empty()) return Status::error(path + ": cannot read the image");
    add_view(views, grey, fs::path(path).filename().string(), o.board);
  }
  return views;
}

Result<Views> views_from_video(const Options& o) {
  const std::string& path = o.inputs[0];
  cv::VideoCapture video;
  try {
    video.open(path);
  } catch (const cv::Exception&) {
  }
  if (!video.isOpened())
    return Status::error(path + ": neither an image nor a video OpenCV can read");
  long frames = static_cast<long>(video.get(cv::CAP_PROP_FRAME_COUNT));
  if (frames <= 0 && o.every == 0) {
    // Unknown length: count the frames, then start again.
    frames = 0;
    while (video.grab()) ++frames;
    video.release();
    video.open(path);
  }
  const int every = o.every > 0 ? o.every
                                : static_cast<int>(std::max<long>(
                                      1, (frames + kDefaultVideoFrames - 1) / kDefaultVideoFrames));
  const std::string name = fs::path(path).filename().string();
  Views views;
  cv::Mat frame, grey;
  for (long i = 0; video.grab(); ++i) {
    if (i % every != 0) continue;
    if (!video.retrieve(frame) || frame.empty()) break;
    if (frame.channels() == 1)
      grey = frame;
    else
      cv::cvtColor(frame, grey, frame.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
    add_view(views, grey, name + " frame " + std::to_string(i), o.board);
  }
  if (views.looked_at == 0) return Status::error(path + ": no frame could be read");
  std::printf("%s: looked at %d frames (every %d)\n", path.c_str(), views.looked_at, every);
  return views;
}

Result<Views> find_boards(const Options& o, bool video) {
  try {
    return video ? views_from_video(o) : views_from_images(o);
  } catch (const cv::Exception& e) {
    return Status::error((video ? o.inputs[0] : std::string("pomnet calibrate intrinsics")) +
                         ": OpenCV failed: " + e.msg);
  }
}

struct Calibration {
  cv::Mat K, distortion;
  double rms = 0;
  std::vector<double> per_view;
  std::vector<double> sigma;  // standard deviations of fx, fy, cx, cy, k1, ...
};

Calibration calibrate(const Views& views, const Options& o) {
  std::vector<cv::Point3f> board;
  for (int r = 0; r < o.board.height; ++r)
    for (int c = 0; c < o.board.width; ++c)
      board.emplace_back(static_cast<float>(c * o.square), static_cast<float>(r * o.square), 0.f);
  std::vector<std::vector<cv::Point3f>> object_points(views.used.size(), board);
  std::vector<std::vector<cv::Point2f>> image_points;
  for (const auto& v : views.used) image_points.push_back(v.corners);
  int flags = 0;
  if (o.fix_aspect_ratio) flags |= cv::CALIB_FIX_ASPECT_RATIO;
  if (o.zero_tangent) flags |= cv::CALIB_ZERO_TANGENT_DIST;
  Calibration out;
  out.K = cv::Mat::eye(3, 3, CV_64F);  // fx / fy = 1 for CALIB_FIX_ASPECT_RATIO
  out.distortion = cv::Mat::zeros(1, 5, CV_64F);
  std::vector<cv::Mat> rvecs, tvecs;
  cv::Mat std_intrinsics, std_extrinsics, per_view;
  out.rms =
      cv::calibrateCamera(object_points, image_points, views.image_size, out.K, out.distortion,
                          rvecs, tvecs, std_intrinsics, std_extrinsics, per_view, flags);
  out.distortion = out.distortion.reshape(1, 1);
  for (int i = 0; i < per_view.rows * per_view.cols; ++i)
    out.per_view.push_back(per_view.at<double>(i));
  for (int i = 0; i < std_intrinsics.rows * std_intrinsics.cols; ++i)
    out.sigma.push_back(std_intrinsics.at<double>(i));
  return out;
}

void print(const Views& views, const Calibration& c, bool fix_aspect_ratio) {
  std::printf("images: %zu used, %zu rejected (%dx%d)\n", views.used.size(), views.rejected.size(),
              views.image_size.width, views.image_size.height);
  for (std::size_t i = 0; i < views.used.size(); ++i)
    std::printf("  used %s: %.3f px\n", views.used[i].name.c_str(),
                i < c.per_view.size() ? c.per_view[i] : 0.0);
  for (const auto& r : views.rejected) std::printf("  rejected %s\n", r.c_str());
  const cv::Mat& K = c.K;
  std::printf("camera matrix:\n");
  for (int r = 0; r < 3; ++r)
    std::printf("  [ %12.6f %12.6f %12.6f ]\n", K.at<double>(r, 0), K.at<double>(r, 1),
                K.at<double>(r, 2));
  // With fx / fy fixed OpenCV reports fy's deviation only.
  const auto sigma = [&](std::size_t i) {
    if (i == 0 && fix_aspect_ratio) i = 1;
    return i < c.sigma.size() ? c.sigma[i] : 0.0;
  };
  std::printf("  fx %.6f  fy %.6f  cx %.6f  cy %.6f\n", K.at<double>(0, 0), K.at<double>(1, 1),
              K.at<double>(0, 2), K.at<double>(1, 2));
  std::printf("  standard deviations: fx %.3f  fy %.3f  cx %.3f  cy %.3f px\n", sigma(0), sigma(1),
              sigma(2), sigma(3));
  std::printf("distortion (k1 k2 p1 p2 k3):");
  for (int i = 0; i < c.distortion.cols; ++i) std::printf(" %.9g", c.distortion.at<double>(0, i));
  std::printf("\nRMS reprojection error: %.4f px\n", c.rms);
}

// Parses the arguments; returns an exit code when there is nothing more to do.
std::optional<int> parse(int argc, char** argv, Options& o) {
  bool have_board = false, have_square = false;
  CLI::App app{kDescription, "pomnet calibrate intrinsics"};
  options::setup(app, kUsage, kNotes);
  options::add_parsed(app, "--board", "COLSxROWS",
                      "inner corners of the board along its two sides, e.g. 9x6\nfor a board of 10 x 7 squares",
                      [&](const std::string& v) {
                        const auto x = v.find_first_of("xX");
                        std::string w = v.substr(0, x), h = x == std::string::npos ? "" : v.substr(x + 1);
                        if (x == std::string::npos || !options::whole(2, 100000)(w).empty() ||
                            !options::whole(2, 100000)(h).empty())
                          return Status::error("needs COLSxROWS inner corners, at least 2x2 (e.g. 9x6), got '" + v + "'");
                        o.board = cv::Size(std::stoi(w), std::stoi(h));
                        have_board = true;
                        return Status::ok_status();
                      });
  options::add_parsed(app, "--square", "METRES", "side of one square, metres (e.g. 0.025)",
                      [&](const std::string& v) {
                        std::string t = v;
                        if (!options::positive()(t).empty())
                          return Status::error("needs a length > 0 in metres, got '" + v + "'");
                        o.square = std::stod(v);
                        have_square = true;
                        return Status::ok_status();
                      });
  app.add_option("--room", o.room, "the room description (protobuf text format) to change")->option_text("FILE");
  app.add_option("--camera", o.camera, "the camera: its cameras { id: \"ID\" } block must exist")->option_text("ID");
  app.add_option("inputs", o.inputs,
                 "the photos of the board, all of the same size (any format\n"
                 "OpenCV reads); or one video file (any OpenCV reads) with the\n"
                 "board in view")
      ->option_text("IMAGE... | VIDEO");
  app.add_option("--every", o.every,
                 "with a video: look for the board in every N-th frame\n"
                 "(default: every frame up to 40 frames, else the step\n"
                 "that samples about 40 frames over the whole video)")
      ->option_text("N")
      ->check(options::whole(1, 1000000000));
  app.add_flag("--fix-aspect-ratio", o.fix_aspect_ratio,
               "calibrate with fx = fy (square pixels; OpenCV's\nCALIB_FIX_ASPECT_RATIO with ratio 1)");
  app.add_flag("--zero-tangent", o.zero_tangent, "calibrate without tangential distortion (p1 = p2 = 0)");
  app.add_flag("--dry-run", o.dry_run, "print the result, do not change the room file");
  if (const auto code = options::parse(app, argc, argv)) return code;
  if (!have_board) return usage_error(kCommand, "--board COLSxROWS is required");
  if (!have_square) return usage_error(kCommand, "--square METRES is required");
  if (o.room.empty()) return usage_error(kCommand, "--room FILE is required");
  if (o.camera.empty()) return usage_error(kCommand, "--camera ID is required");
  if (o.inputs.empty()) return usage_error(kCommand, "give the chessboard images, or one video");
  return std::nullopt;
}

}  // namespace

int run_intrinsics(int argc, char** argv) {
  Options o;
  if (auto done = parse(argc, argv, o)) return *done;
  for (const auto& path : o.inputs) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) return input_error(path + ": no such file");
  }
  const bool video = o.inputs.size() == 1 && is_video(o.inputs[0]);
  if (o.every > 0 && !video)
    return usage_error(kCommand, "--every is for a video; the inputs are images");
  // The room first: a wrong file or id should not wait for the calibration.
  auto edit = open_room_camera(o.room, o.camera);
  if (!edit) return input_error(edit.error());

  auto views = find_boards(o, video);
  if (!views) return input_error(views.error());
  if (static_cast<int>(views->used.size()) < kMinViews) {
    for (const auto& r : views->rejected) std::fprintf(stderr, "  rejected %s\n", r.c_str());
    return input_error("pomnet calibrate intrinsics: the board was found in " +
                       std::to_string(views->used.size()) + " of " +
                       std::to_string(views->looked_at) + " images; at least " +
                       std::to_string(kMinViews) +
                       " are needed (check --board: inner corners, e.g. 9x6)");
  }
  Calibration c;
  try {
    c = calibrate(*views, o);
  } catch (const cv::Exception& e) {
    return input_error("pomnet calibrate intrinsics: cv::calibrateCamera failed: " + e.msg);
  }
  print(*views, c, o.fix_aspect_ratio);

  set_image_size(edit->camera(), views->image_size);
  set_intrinsics(edit->camera(), c.K, c.distortion);
  if (Status s = finish_room_edit(*edit, o.dry_run, "pomnet calibrate intrinsics"); !s)
    return input_error(s.message);
  return 0;
}

}  // namespace pomnet::tools::calibrate
