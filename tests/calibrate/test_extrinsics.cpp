// pomnet calibrate extrinsics: points synthesised from a known pose give that
// pose back, in the room file, with the same POM rectangles.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "calibrate_test_util.hpp"
#include "pomnet/config/room.hpp"
#include "pomnet/geometry.hpp"

namespace pomnet::testing_calibrate {
namespace {

// points.csv with a header, comments and the exact projections.
std::string points_csv(const KnownCamera& cam, const std::vector<cv::Point3d>& pts) {
  const auto px = cam.project(pts);
  std::string csv = "# measured with a tape, pixels read in frame 0\nx,y,z,u,v\n";
  for (std::size_t i = 0; i < pts.size(); ++i)
    csv += num(pts[i].x) + "," + num(pts[i].y) + "," + num(pts[i].z) + "," + num(px[i].x) + "," +
           num(px[i].y) + (i == 2 ? "  # by the door\n" : "\n");
  return csv;
}

class Extrinsics : public ::testing::Test {
 protected:
  void SetUp() override {
    room_ = dir_ / "room.textproto";
    original_ = room_text(cam_.intrinsics_text() + rough_pose_text());
    write_file(room_, original_);
  }

  void expect_known_pose() {
    auto room = config::load_room(room_);
    ASSERT_TRUE(room.ok()) << room.error();
    const auto& pose = room->cameras(0).pose();
    ASSERT_EQ(pose.rvec_size(), 3);
    ASSERT_EQ(pose.tvec_size(), 3);
    EXPECT_FALSE(pose.has_position());
    EXPECT_FALSE(pose.has_look_at());
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(pose.rvec(i), cam_.rvec[i], 1e-6) << "rvec[" << i << "]";
      EXPECT_NEAR(pose.tvec(i), cam_.tvec[i], 1e-6) << "tvec[" << i << "]";
    }
    // The rectangles of the written room are those of the known pose.
    auto known =
        config::parse_room(room_text(cam_.intrinsics_text() + cam_.rvec_pose_text()), "known");
    ASSERT_TRUE(known.ok()) << known.error();
    EXPECT_EQ(geometry::pom_rectangles(*room), geometry::pom_rectangles(*known));
  }

  TempDir dir_;
  KnownCamera cam_;
  fs::path room_;
  std::string original_;
};

TEST_F(Extrinsics, RecoversTheKnownPoseAndKeepsABackup) {
  const auto pts = survey_points();
  for (const auto& p : cam_.project(pts)) {
    ASSERT_TRUE(p.x > 0 && p.x < 640 && p.y > 0 && p.y < 480)
        << "test bug: a point is out of view: " << p;
  }
  write_file(dir_ / "points.csv", points_csv(cam_, pts));
  const auto r = calibrate({"extrinsics", "--room", room_.string(), "--camera", "cam", "--points",
                            (dir_ / "points.csv").string()});
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  EXPECT_HAS(r.out, "RMS reprojection error: 0.0000 px over 9 points");
  EXPECT_HAS(r.out, "camera centre in the room: (-0.5000, -0.6000, 2.5000) m");
  expect_known_pose();
  EXPECT_EQ(read_file(dir_ / "room.textproto.bak"), original_);
  const std::string written = read_file(room_);
  EXPECT_EQ(written.find("a comment that rewriting drops"), std::string::npos);
  EXPECT_HAS(written, "pomnet calibrate extrinsics");
}

TEST_F(Extrinsics, FourCoplanarPoints) {
  const std::vector<cv::Point3d> pts = {{1, 1, 0}, {3.5, 1, 0}, {1, 3.5, 0}, {4, 4, 0}};
  write_file(dir_ / "points.csv", points_csv(cam_, pts));
  const auto r = calibrate({"extrinsics", "--room", room_.string(), "--camera", "cam", "--points",
                            (dir_ / "points.csv").string()});
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  expect_known_pose();
}

TEST_F(Extrinsics, CheckImageHasTheFrameSize) {
  write_file(dir_ / "points.csv", points_csv(cam_, survey_points()));
  const cv::Mat frame(480, 640, CV_8UC3, cv::Scalar(40, 40, 40));
  ASSERT_TRUE(cv::imwrite((dir_ / "frame.png").string(), frame));
  const auto check = dir_ / "check.png";
  const auto r = calibrate({"extrinsics", "--room", room_.string(), "--camera", "cam", "--points",
                            (dir_ / "points.csv").string(), "--image",
                            (dir_ / "frame.png").string(), "--check", check.string(), "--dry-run"});
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  const cv::Mat img = cv::imread(check.string());
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 640);
  EXPECT_EQ(img.rows, 480);
  // Something was drawn: the grid (yellow-orange) and the points.
  cv::Mat diff;
  cv::absdiff(img, frame, diff);
  EXPECT_GT(cv::countNonZero(diff.reshape(1)), 1000);
  // The measured point 2 (the middle of the floor) is circled in green.
  const auto px = cam_.project({{2, 2, 0}})[0];
  // (On the ring of radius 7, off the arms of the reprojection's '+'.)
  const cv::Vec3b ring = img.at<cv::Vec3b>(static_cast<int>(std::lround(px.y)) + 5,
                                           static_cast<int>(std::lround(px.x)) + 5);
  EXPECT_GT(ring[1], 150) << ring;  // BGR: green, not the grid's orange
  EXPECT_LT(ring[2], 100) << ring;
  // --dry-run: the room is as it was.
  EXPECT_EQ(read_file(room_), original_);
  EXPECT_FALSE(fs::exists(dir_ / "room.textproto.bak"));
}

TEST_F(Extrinsics, CheckFrameOfAnotherSizeIsAnError) {
  write_file(dir_ / "points.csv", points_csv(cam_, survey_points()));
  ASSERT_TRUE(
      cv::imwrite((dir_ / "frame.png").string(), cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(0))));
  const auto r =
      calibrate({"extrinsics", "--room", room_.string(), "--camera", "cam", "--points",
                 (dir_ / "points.csv").string(), "--image", (dir_ / "frame.png").string(),
                 "--check", (dir_ / "check.png").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_HAS(r.err, "frame.png: the frame is 320x240, camera \"cam\" captures 640x480");
  EXPECT_EQ(read_file(room_), original_);
}

TEST_F(Extrinsics, ThreePointsAreTooFew) {
  const std::vector<cv::Point3d> pts = {{1, 1, 0}, {3.5, 1, 0}, {1, 3.5, 0}};
  write_file(dir_ / "points.csv", points_csv(cam_, pts));
  const auto r = calibrate({"extrinsics", "--room", room_.string(), "--camera", "cam", "--points",
                            (dir_ / "points.csv").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_HAS(r.err, "points.csv: needs at least 4 points, got 3");
  EXPECT_EQ(read_file(room_), original_);
}

TEST_F(Extrinsics, MalformedLineNamesFileAndLine) {
  write_file(dir_ / "points.csv", "x,y,z,u,v\n1,1,0,300,400\n\n# note\n2,2,0,310\n");
  auto r = calibrate({"extrinsics", "--room", room_.string(), "--camera", "cam", "--points",
                      (dir_ / "points.csv").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_HAS(r.err, "points.csv:5: expected 5 values x,y,z,u,v");
  write_file(dir_ / "points.csv", "1,1,0,300,400\n2,2,zero,310,200\n");
  r = calibrate({"extrinsics", "--room", room_.string(), "--camera", "cam", "--points",
                 (dir_ / "points.csv").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_HAS(r.err, "points.csv:2: z is not a number: \"zero\"");
}

TEST_F(Extrinsics, UnknownCameraAndUsage) {
  write_file(dir_ / "points.csv", points_csv(cam_, survey_points()));
  auto r = calibrate({"extrinsics", "--room", room_.string(), "--camera", "door", "--points",
                      (dir_ / "points.csv").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_HAS(r.err, "room.textproto: no camera with id \"door\" (the room has cameras \"cam\")");
  r = calibrate(
      {"extrinsics", "--room", room_.string(), "--points", (dir_ / "points.csv").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_HAS(r.err, "--camera ID is required");
  r = calibrate({"extrinsics", "--room", room_.string(), "--camera", "cam", "--points", "p.csv",
                 "--check", "x.png"});
  EXPECT_EQ(r.code, 2);
  r = calibrate({"extrinsics", "--help"});
  EXPECT_EQ(r.code, 0);
  for (const char* option :
       {"--room", "--camera", "--points", "--image", "--check", "--dry-run", "FILE.bak"})
    EXPECT_HAS(r.out, option);
}

TEST_F(Extrinsics, CameraWithoutIntrinsicsIsAnError) {
  write_file(room_, room_text("  image_width: 640 image_height: 480\n" + rough_pose_text()));
  write_file(dir_ / "points.csv", points_csv(cam_, survey_points()));
  const auto r = calibrate({"extrinsics", "--room", room_.string(), "--camera", "cam", "--points",
                            (dir_ / "points.csv").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_HAS(r.err, "room.textproto: camera \"cam\" has no intrinsics");
}

}  // namespace
}  // namespace pomnet::testing_calibrate
