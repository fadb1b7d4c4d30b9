// pomnet calibrate intrinsics: OpenCV's own chessboard photos (Debian's
// opencv-doc) against OpenCV's own result for them, a video made of them,
// rendered boards of a known camera, and the errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <optional>
#include <string>
#include <vector>

#include "calibrate_test_util.hpp"
#include "pomnet/config/room.hpp"

namespace pomnet::testing_calibrate {
namespace {

// A camera block whose intrinsics the tests replace.
std::string placeholder_room() {
  return room_text(
      "  image_width: 640 image_height: 480\n  intrinsics { fx: 400 fy: 400 cx: 320 cy: 240 }\n" +
      rough_pose_text());
}

double rms_of(const std::string& out) {
  const auto at = out.find("RMS reprojection error: ");
  if (at == std::string::npos) return -1;
  return std::atof(out.c_str() + at + 24);
}

// OpenCV's sample data: left01.jpg .. left14.jpg (no left10) and
// left_intrinsics.yml, OpenCV's calibration of them. Found as installed by
// opencv-doc, decompressed into `dir` when installed gzip-compressed.
struct Samples {
  std::vector<std::string> images;
  std::string reference;  // left_intrinsics.yml
};

std::optional<Samples> find_samples(const TempDir& dir) {
  for (const char* base :
       {"/usr/share/doc/opencv-doc/examples/data", "/usr/share/opencv4/samples/data"}) {
    Samples s;
    for (int i = 1; i <= 14; ++i) {
      char name[16];
      std::snprintf(name, sizeof name, "left%02d.jpg", i);
      const fs::path plain = fs::path(base) / name;
      const fs::path gz = fs::path(base) / (std::string(name) + ".gz");
      if (fs::exists(plain)) {
        s.images.push_back(plain.string());
      } else if (fs::exists(gz)) {
        const auto out = dir / name;
        const std::string cmd = "gzip -dc '" + gz.string() + "' > '" + out.string() + "'";
        if (std::system(cmd.c_str()) != 0) return std::nullopt;
        s.images.push_back(out.string());
      }
    }
    for (const char* ref :
         {"left_intrinsics.yml", "left_intrinsics.yml.gz"})  // FileStorage reads .gz itself
      if (fs::exists(fs::path(base) / ref)) s.reference = (fs::path(base) / ref).string();
    if (s.images.size() >= 10 && !s.reference.empty()) return s;
  }
  return std::nullopt;
}

#define SKIP_WITHOUT_SAMPLES(samples)                                                             \
  if (!(samples))                                                                                 \
  GTEST_SKIP() << "OpenCV's sample chessboards (left01.jpg ... and left_intrinsics.yml) are not " \
                  "installed: "                                                                   \
                  "install Debian's opencv-doc (deploy/install-deps.sh does)"

struct Reference {
  double fx, fy, cx, cy, rms;
};

Reference read_reference(const std::string& path) {
  cv::FileStorage fs(path, cv::FileStorage::READ);
  cv::Mat K;
  fs["camera_matrix"] >> K;
  EXPECT_EQ(static_cast<int>(fs["board_width"]), 9);
  EXPECT_EQ(static_cast<int>(fs["board_height"]), 6);
  EXPECT_NEAR(static_cast<double>(fs["square_size"]), 0.025, 1e-6);
  EXPECT_EQ(static_cast<int>(fs["flags"]), cv::CALIB_FIX_ASPECT_RATIO);
  return {K.at<double>(0, 0), K.at<double>(1, 1), K.at<double>(0, 2), K.at<double>(1, 2),
          static_cast<double>(fs["avg_reprojection_error"])};
}

config::Intrinsics written_intrinsics(const fs::path& room) {
  auto r = config::load_room(room);
  EXPECT_TRUE(r.ok()) << r.error();
  return r.ok() ? r->cameras(0).intrinsics() : config::Intrinsics();
}

std::vector<std::string> board_args(const fs::path& room) {
  return {"intrinsics", "--board",     "9x6",      "--square", "0.025",
          "--room",     room.string(), "--camera", "cam"};
}

// Same flags as OpenCV's result (CALIB_FIX_ASPECT_RATIO, the same 13 views,
// the same cornerSubPix window). The corners differ, though: OpenCV's file
// has an RMS of 0.39 px with one view (left02) at 1.18 px, where this
// calibration finds 0.18 px overall and 0.17 px for left02: their corners
// (from an older OpenCV) differ from these, most in that view.
// Measured: fx 533.26 against 535.92 (0.5%, about 4.5 of the 0.59 px
// standard deviation calibrateCamera reports), cx 0.16 px, cy 1.6 px apart.
// Tolerance: 1% on fx and fy, 3 px on cx and cy (about 5 standard deviations).
TEST(IntrinsicsOpenCvSamples, FixedAspectRatioMatchesOpenCvsResult) {
  TempDir dir;
  const auto samples = find_samples(dir);
  SKIP_WITHOUT_SAMPLES(samples);
  const Reference ref = read_reference(samples->reference);
  const auto room = dir / "room.textproto";
  write_file(room, placeholder_room());
  auto args = board_args(room);
  args.push_back("--fix-aspect-ratio");
  args.insert(args.end(), samples->images.begin(), samples->images.end());
  const auto r = calibrate(args);
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  const auto in = written_intrinsics(room);
  std::printf(
      "fixed aspect: fx %.3f fy %.3f cx %.3f cy %.3f rms %.4f | OpenCV: fx %.3f fy %.3f cx %.3f cy "
      "%.3f rms %.4f\n",
      in.fx(), in.fy(), in.cx(), in.cy(), rms_of(r.out), ref.fx, ref.fy, ref.cx, ref.cy, ref.rms);
  EXPECT_EQ(in.fx(), in.fy());
  EXPECT_NEAR(in.fx(), ref.fx, 0.01 * ref.fx);
  EXPECT_NEAR(in.fy(), ref.fy, 0.01 * ref.fy);
  EXPECT_NEAR(in.cx(), ref.cx, 3.0);
  EXPECT_NEAR(in.cy(), ref.cy, 3.0);
  EXPECT_GT(rms_of(r.out), 0);
  EXPECT_LT(rms_of(r.out), 1.0);
  EXPECT_HAS(r.out, "images: 13 used, 0 rejected (640x480)");
}

// Default flags (fx and fy free): one more parameter than OpenCV's model, so
// a little more room than above: 1.5% and 4 px (measured: fx 533.30, fy
// 533.36, cx 342.13, cy 234.04). A blank image is rejected by name.
TEST(IntrinsicsOpenCvSamples, DefaultFlagsAndARejectedImage) {
  TempDir dir;
  const auto samples = find_samples(dir);
  SKIP_WITHOUT_SAMPLES(samples);
  const Reference ref = read_reference(samples->reference);
  const auto room = dir / "room.textproto";
  write_file(room, placeholder_room());
  const auto blank = dir / "blank.png";
  ASSERT_TRUE(cv::imwrite(blank.string(), cv::Mat(480, 640, CV_8UC1, cv::Scalar(200))));
  auto args = board_args(room);
  args.insert(args.end(), samples->images.begin(), samples->images.end());
  args.push_back(blank.string());
  const auto r = calibrate(args);
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  const auto in = written_intrinsics(room);
  std::printf("free aspect:  fx %.3f fy %.3f cx %.3f cy %.3f rms %.4f\n", in.fx(), in.fy(), in.cx(),
              in.cy(), rms_of(r.out));
  EXPECT_NEAR(in.fx(), ref.fx, 0.015 * ref.fx);
  EXPECT_NEAR(in.fy(), ref.fy, 0.015 * ref.fy);
  EXPECT_NEAR(in.cx(), ref.cx, 4.0);
  EXPECT_NEAR(in.cy(), ref.cy, 4.0);
  EXPECT_LT(rms_of(r.out), 1.0);
  EXPECT_HAS(r.out, "images: 13 used, 1 rejected");
  EXPECT_HAS(r.out, "rejected blank.png: no 9x6 chessboard found");
  auto loaded = config::load_room(room);
  ASSERT_TRUE(loaded.ok()) << loaded.error();
  EXPECT_EQ(loaded->cameras(0).distortion_size(), 5);
  EXPECT_EQ(loaded->cameras(0).image_width(), 640u);
  EXPECT_TRUE(loaded->cameras(0).pose().has_position()) << "the pose is kept";
  EXPECT_EQ(read_file(dir / "room.textproto.bak"), placeholder_room());
}

// A video of the same photos, each shown for 5 frames (65 frames): the
// default step samples about 40 of them (every 2nd: 33 frames).
TEST(IntrinsicsOpenCvSamples, Video) {
  TempDir dir;
  const auto samples = find_samples(dir);
  SKIP_WITHOUT_SAMPLES(samples);
  const Reference ref = read_reference(samples->reference);
  const auto video_path = dir / "board.avi";
  {
    cv::VideoWriter video(video_path.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25,
                          cv::Size(640, 480));
    if (!video.isOpened()) GTEST_SKIP() << "this OpenCV cannot write MJPG .avi files";
    for (const auto& image : samples->images) {
      const cv::Mat grey = cv::imread(image, cv::IMREAD_GRAYSCALE);
      cv::Mat bgr;
      cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
      for (int k = 0; k < 5; ++k) video.write(bgr);
    }
  }
  const auto room = dir / "room.textproto";
  write_file(room, placeholder_room());
  auto args = board_args(room);
  args.push_back("--dry-run");
  args.push_back(video_path.string());
  const auto r = calibrate(args);
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  EXPECT_HAS(r.out, "looked at 33 frames (every 2)");
  EXPECT_HAS(r.out, "used board.avi frame 0:");
  EXPECT_HAS(r.out, "--dry-run: " + room.string() + " not changed");
  EXPECT_EQ(read_file(room), placeholder_room());
  EXPECT_LT(rms_of(r.out), 1.0);
  const auto at = r.out.find("fx ");
  ASSERT_NE(at, std::string::npos);
  // As the photos (measured fx 533.29): MJPG keeps the corners.
  EXPECT_NEAR(std::atof(r.out.c_str() + at + 3), ref.fx, 0.015 * ref.fx);
}

// Boards rendered through a known pinhole camera (no distortion): the
// calibration finds it again.
TEST(Intrinsics, RenderedBoardsOfAKnownCamera) {
  TempDir dir;
  const cv::Matx33d K(600, 0, 330, 0, 605, 235, 0, 0, 1);
  const int P = 40;       // texture pixels per square
  const double s = 0.03;  // square, metres
  const cv::Size inner(9, 6);
  // 10 x 7 squares inside a one-square white margin.
  cv::Mat texture(cv::Size((inner.width + 3) * P, (inner.height + 3) * P), CV_8UC1,
                  cv::Scalar(255));
  for (int j = 0; j <= inner.height; ++j)
    for (int i = 0; i <= inner.width; ++i)
      if ((i + j) % 2 == 0) texture(cv::Rect((i + 1) * P, (j + 1) * P, P, P)).setTo(0);
  // Texture pixel -> board metres: inner corner (c, r) at texture ((c + 2) P - 0.5, ...) -> (c s, r
  // s).
  const cv::Matx33d A(s / P, 0, (0.5 / P - 2) * s, 0, s / P, (0.5 / P - 2) * s, 0, 0, 1);
  const double angles[][3] = {{0.3, 0.1, 0.0},   {-0.3, 0.2, 0.1}, {0.1, -0.35, -0.1},
                              {-0.2, -0.3, 0.2}, {0.4, 0.0, 0.05}, {0.0, 0.4, -0.05},
                              {-0.35, 0.0, 0.3}, {0.25, 0.3, -0.2}};
  const double shifts[][2] = {{-0.05, -0.03}, {0.05, -0.04}, {-0.06, 0.05}, {0.04, 0.04},
                              {0.0, 0.0},     {-0.02, 0.01}, {0.03, -0.02}, {0.0, 0.03}};
  std::vector<std::string> images;
  for (int v = 0; v < 8; ++v) {
    cv::Matx33d R;
    cv::Rodrigues(cv::Vec3d(angles[v][0], angles[v][1], angles[v][2]), R);
    // The board's centre at (shift, 0.75 m) in front of the camera.
    const cv::Vec3d centre_board(4 * s, 2.5 * s, 0);
    const cv::Vec3d t = cv::Vec3d(shifts[v][0], shifts[v][1], 0.75) - R * centre_board;
    const cv::Matx33d Rt(R(0, 0), R(0, 1), t[0], R(1, 0), R(1, 1), t[1], R(2, 0), R(2, 1), t[2]);
    cv::Mat img;
    cv::warpPerspective(texture, img, cv::Mat(K * Rt * A), cv::Size(640, 480), cv::INTER_LINEAR,
                        cv::BORDER_CONSTANT, cv::Scalar(128));
    cv::GaussianBlur(img, img, cv::Size(3, 3), 0.7);
    images.push_back((dir / ("view" + std::to_string(v) + ".png")).string());
    ASSERT_TRUE(cv::imwrite(images.back(), img));
  }
  const auto room = dir / "room.textproto";
  write_file(room, placeholder_room());
  std::vector<std::string> args = {"intrinsics", "--board",     "9x6",      "--square", "0.03",
                                   "--room",     room.string(), "--camera", "cam"};
  args.insert(args.end(), images.begin(), images.end());
  const auto r = calibrate(args);
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  const auto in = written_intrinsics(room);
  std::printf("rendered:     fx %.3f fy %.3f cx %.3f cy %.3f rms %.4f (true 600 605 330 235)\n",
              in.fx(), in.fy(), in.cx(), in.cy(), rms_of(r.out));
  EXPECT_NEAR(in.fx(), 600, 6);
  EXPECT_NEAR(in.fy(), 605, 6);
  EXPECT_NEAR(in.cx(), 330, 3);
  EXPECT_NEAR(in.cy(), 235, 3);
  EXPECT_LT(rms_of(r.out), 0.5);
}

TEST(Intrinsics, Errors) {
  TempDir dir;
  const auto room = dir / "room.textproto";
  write_file(room, placeholder_room());
  const auto blank = dir / "blank.png";
  ASSERT_TRUE(cv::imwrite(blank.string(), cv::Mat(480, 640, CV_8UC1, cv::Scalar(200))));

  auto args = board_args(room);
  args[8] = "door";
  args.push_back(blank.string());
  auto r = calibrate(args);
  EXPECT_EQ(r.code, 1);
  EXPECT_HAS(r.err, room.string() + ": no camera with id \"door\"");

  args = board_args(room);
  args.insert(args.end(), {blank.string(), blank.string()});
  r = calibrate(args);
  EXPECT_EQ(r.code, 1);
  EXPECT_HAS(r.err, "the board was found in 0 of 2 images; at least 3 are needed");
  EXPECT_HAS(r.err, "rejected blank.png: no 9x6 chessboard found");
  EXPECT_EQ(read_file(room), placeholder_room());

  args = board_args(room);
  args.push_back((dir / "missing.png").string());
  r = calibrate(args);
  EXPECT_EQ(r.code, 1);
  EXPECT_HAS(r.err, "missing.png: no such file");

  r = calibrate({"intrinsics", "--board", "9", "--square", "0.025", "--room", room.string(),
                 "--camera", "cam", blank.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_HAS(r.err, "--board: needs COLSxROWS");
  r = calibrate(
      {"intrinsics", "--board", "9x6", "--room", room.string(), "--camera", "cam", blank.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_HAS(r.err, "--square METRES is required");
  r = calibrate({"intrinsics", "--board", "9x6", "--square", "0.025", "--room", room.string(),
                 "--camera", "cam", "--every", "3", blank.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_HAS(r.err, "--every is for a video");
  r = calibrate({"focus"});
  EXPECT_EQ(r.code, 2);

  r = calibrate({"intrinsics", "--help"});
  EXPECT_EQ(r.code, 0);
  for (const char* option :
       {"--board", "--square", "--room", "--camera", "--every", "--fix-aspect-ratio",
        "--zero-tangent", "--dry-run", "comments", "FILE.bak"})
    EXPECT_HAS(r.out, option);
  r = calibrate({"--help"});
  EXPECT_EQ(r.code, 0);
  EXPECT_HAS(r.out, "extrinsics");
}

}  // namespace
}  // namespace pomnet::testing_calibrate
