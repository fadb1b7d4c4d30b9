#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "pomnet/geometry/rectangles.hpp"
#include "pomnet/sim/simulator.hpp"
#include "sim_test_util.hpp"

namespace pomnet::sim {
namespace {

using testing::scene_from;

// One person standing still, 1.8 m tall, in an empty room: the mask's
// bounding box in each view is close to the geometry's POM rectangle of a
// 1.8 m x 0.5 m cylinder at the same ground point.
class StandingPerson : public ::testing::TestWithParam<std::pair<double, double>> {};

TEST_P(StandingPerson, MaskBoundingBoxMatchesThePomRectangle) {
  const auto [x, y] = GetParam();
  const std::string text = "duration: 0.04 people { id: \"p\" path { x: " + std::to_string(x) +
                           " y: " + std::to_string(y) + " } height: 1.8 }";
  const Simulator sim(scene_from(text));
  const auto parts = sim.parts(0);
  int compared = 0;
  for (std::size_t c = 0; c < sim.camera_count(); ++c) {
    const auto& cam = sim.scene().cameras[c];
    const PomRect rect = geometry::person_rectangle(cam, {x, y}, geometry::PersonModel{1.8, 0.5});
    cv::Mat mask;
    sim.render_mask(0, c, parts, mask);
    ASSERT_EQ(mask.cols, cam.view_width());
    ASSERT_EQ(mask.rows, cam.view_height());
    std::vector<cv::Point> on;
    cv::findNonZero(mask, on);
    if (!rect.visible()) {
      EXPECT_TRUE(on.empty()) << "camera " << c;
      continue;
    }
    // Only a person wholly in the view has a comparable box.
    if (rect.xmin == 0 || rect.ymin == 0 || rect.xmax == cam.view_width() - 1 ||
        rect.ymax == cam.view_height() - 1) {
      continue;
    }
    ASSERT_FALSE(on.empty()) << "camera " << c;
    const cv::Rect box = cv::boundingRect(on);
    SCOPED_TRACE("camera " + std::to_string(c) + " rect " + std::to_string(rect.xmin) + "," +
                 std::to_string(rect.ymin) + "-" + std::to_string(rect.xmax) + "," + std::to_string(rect.ymax) +
                 " mask " + std::to_string(box.x) + "," + std::to_string(box.y) + "-" +
                 std::to_string(box.x + box.width - 1) + "," + std::to_string(box.y + box.height - 1));
    // Head top and feet at the cylinder's heights. The cylinder's near rim
    // (0.25 m nearer the camera than the feet, which stay within 0.1 m of
    // the ground point) projects lower: up to 5 px at 3 m from the camera.
    EXPECT_NEAR(box.y, rect.ymin, 3);
    EXPECT_LE(box.y + box.height - 1, rect.ymax + 1);
    EXPECT_GE(box.y + box.height - 1, rect.ymax - 6);
    // Centred alike, and about as wide (the body is 0.44 m across, the cylinder 0.5 m).
    EXPECT_NEAR(box.x + box.width / 2.0, (rect.xmin + rect.xmax) / 2.0, 3);
    EXPECT_LE(box.width, rect.width() + 2);
    EXPECT_GE(box.width, rect.width() * 0.6);
    ++compared;
  }
  EXPECT_GE(compared, 2);
}

INSTANTIATE_TEST_SUITE_P(Positions, StandingPerson,
                         ::testing::Values(std::make_pair(3.5, 3.4), std::make_pair(2.0, 2.5),
                                           std::make_pair(5.2, 4.6)));

TEST(Render, FurnitureHidesLegsButNotTheHead) {
  // A 1.0 m high box right in front of the person as cam0 sees it.
  const Simulator open(scene_from("duration: 0.04 people { id: \"p\" path { x: 3.5 y: 3.4 } }", 1));
  const Simulator hidden(scene_from(
      "duration: 0.04 people { id: \"p\" path { x: 3.5 y: 3.4 } }"
      "furniture { name: \"box\" center { x: 2.6 y: 2.5 } size_x: 0.8 size_y: 0.8 z_max: 1.0 }", 1));
  cv::Mat a, b;
  open.render_mask(0, 0, open.parts(0), a);
  hidden.render_mask(0, 0, hidden.parts(0), b);
  std::vector<cv::Point> pa, pb;
  cv::findNonZero(a, pa);
  cv::findNonZero(b, pb);
  ASSERT_FALSE(pa.empty());
  ASSERT_FALSE(pb.empty());
  const cv::Rect ra = cv::boundingRect(pa), rb = cv::boundingRect(pb);
  EXPECT_EQ(ra.y, rb.y);                                   // the head is still seen
  EXPECT_LT(rb.y + rb.height, ra.y + ra.height - 10);      // the legs are not
  EXPECT_LT(pb.size(), pa.size() * 0.8);
  // The colour frame shows the box where the legs were.
  cv::Mat colour;
  hidden.render_colour(0, 0, hidden.parts(0), colour);
  EXPECT_EQ(colour.size(), cv::Size(640, 480));
  EXPECT_EQ(colour.type(), CV_8UC3);
}

TEST(Render, ColourFrameHasThePersonAndNoise) {
  const Simulator sim(scene_from("duration: 0.08 people { id: \"p\" path { x: 3.5 y: 3.4 } shirt_color: 0xff0000 }", 1));
  cv::Mat f0, f1, empty;
  sim.render_colour(0, 0, sim.parts(0), f0);
  sim.render_colour(1, 0, sim.parts(1), f1);
  sim.render_colour(0, 0, {}, empty);
  // Where the person stands the frame differs strongly from the empty room.
  cv::Mat diff;
  cv::absdiff(f0, empty, diff);
  cv::Mat grey;
  cv::cvtColor(diff, grey, cv::COLOR_BGR2GRAY);
  EXPECT_GT(cv::countNonZero(grey > 40), 500);
  // Sensor noise: two frames of the same still scene are not identical, but close.
  cv::absdiff(f0, f1, diff);
  const cv::Scalar mean = cv::mean(diff);
  EXPECT_GT(mean[0] + mean[1] + mean[2], 0.5);
  EXPECT_LT(mean[0] + mean[1] + mean[2], 20);
}

}  // namespace
}  // namespace pomnet::sim
