#pragma once
// Helpers of the calibrate / import --calibration tests: a temporary
// directory per test, running a command in-process with its output captured,
// and a known camera to calibrate.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "pomnet/geometry/camera_model.hpp"
#include "pomnet/tools/commands.hpp"

#define EXPECT_HAS(haystack, needle)                                                         \
  EXPECT_NE((haystack).find(needle), std::string::npos) << "no \"" << (needle) << "\" in:\n" \
                                                        << (haystack)

namespace pomnet::testing_calibrate {

namespace fs = std::filesystem;

// A fresh directory named after the running test, removed at the end.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ =
        fs::temp_directory_path() / ("pomnet-calibrate-" + std::string(info->test_suite_name()) +
                                     "-" + info->name() + "-" + std::to_string(::getpid()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  fs::path operator/(const std::string& name) const { return path_ / name; }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

struct Run {
  int code = -1;
  std::string out, err;
};

// Runs a pomnet subcommand function with argv = {name, args...}.
inline Run run_command(int (*fn)(int, char**), const std::string& name,
                       std::vector<std::string> args) {
  args.insert(args.begin(), name);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  Run r;
  r.code = fn(static_cast<int>(args.size()), argv.data());
  std::fflush(stdout);
  std::fflush(stderr);
  r.out = ::testing::internal::GetCapturedStdout();
  r.err = ::testing::internal::GetCapturedStderr();
  return r;
}

inline Run calibrate(std::vector<std::string> args) {
  return run_command(&tools::run_calibrate, "calibrate", std::move(args));
}
inline Run import(std::vector<std::string> args) {
  return run_command(&tools::run_import, "import", std::move(args));
}

inline void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  ASSERT_TRUE(out.good()) << path;
}

inline std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// A 4 x 4 m room with one camera "cam" whose block is `camera_body`.
inline std::string room_text(const std::string& camera_body) {
  return "# a comment that rewriting drops\n"
         "id: \"calib-room\"\n"
         "grid { size_x: 4 size_y: 4 cell_size: 0.25 }\n"
         "cameras {\n  id: \"cam\"\n" +
         camera_body + "\n}\n";
}

// The camera the tests calibrate: 640x480, distortion k1 k2 p1 p2 k3, in a
// corner of the room at 2.5 m looking at the middle of the floor.
struct KnownCamera {
  cv::Matx33d K{510.0, 0, 322.5, 0, 505.0, 241.25, 0, 0, 1};
  std::vector<double> distortion{-0.21, 0.045, 0.0012, -0.0007, 0.011};
  cv::Vec3d rvec, tvec;
  cv::Size size{640, 480};

  KnownCamera() {
    const auto pose = geometry::pose_from_look_at({-0.5, -0.6, 2.5}, {2.0, 2.1, 0.3}).value();
    cv::Matx33d R;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R(r, c) = pose.R(r, c);
    cv::Rodrigues(R, rvec);
    tvec = cv::Vec3d(pose.t.x(), pose.t.y(), pose.t.z());
  }

  std::vector<cv::Point2d> project(const std::vector<cv::Point3d>& pts,
                                   double tvec_scale = 1.0) const {
    std::vector<cv::Point2d> out;
    cv::projectPoints(pts, rvec, tvec * tvec_scale, cv::Mat(K), distortion, out);
    return out;
  }

  std::string intrinsics_text() const {
    std::string d;
    for (double v : distortion) d += (d.empty() ? "" : ", ") + num(v);
    return "  image_width: 640 image_height: 480\n  intrinsics { fx: " + num(K(0, 0)) +
           " fy: " + num(K(1, 1)) + " cx: " + num(K(0, 2)) + " cy: " + num(K(1, 2)) +
           " }\n  distortion: [" + d + "]\n";
  }
  std::string rvec_pose_text() const {
    return "  pose { rvec: [" + num(rvec[0]) + ", " + num(rvec[1]) + ", " + num(rvec[2]) +
           "] tvec: [" + num(tvec[0]) + ", " + num(tvec[1]) + ", " + num(tvec[2]) + "] }\n";
  }
};

// A rough look-at pose (seeing the grid), for blocks whose pose is replaced.
inline std::string rough_pose_text() {
  return "  pose { position { x: 4.5 y: -0.5 z: 2 } look_at { x: 2 y: 2 z: 0 } }\n";
}

// Room points spread over the view: floor marks and points up on walls.
inline std::vector<cv::Point3d> survey_points() {
  return {{4, 4, 0},   {2, 2, 0},     {1, 1, 0},     {3.5, 1, 0},  {1, 3.5, 0},
          {1, 3, 1.5}, {2, 0.5, 1.0}, {0.5, 2, 0.8}, {3.8, 2, 1.2}};
}

}  // namespace pomnet::testing_calibrate
