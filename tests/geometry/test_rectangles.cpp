#include <gtest/gtest.h>

#include "pomnet/config/room.hpp"
#include "pomnet/geometry/rectangles.hpp"

namespace pomnet::geometry {
namespace {

// At (0, 0, 2) looking along +x, fx = fy = 500, principal point (320, 240),
// no distortion. A room point (x, y, z) lands at u = 320 - 500 y / x,
// v = 240 + 500 (2 - z) / x.
CameraModel level_camera(int view_w = 0, int view_h = 0) {
  Eigen::Matrix3d K;
  K << 500, 0, 320, 0, 500, 240, 0, 0, 1;
  auto pose = pose_from_look_at({0, 0, 2}, {1, 0, 2});
  auto cam = CameraModel::from_matrices(K, {}, *pose, 640, 480, view_w, view_h);
  EXPECT_TRUE(cam.ok()) << cam.error();
  return *cam;
}

TEST(PersonRectangle, HandCheckedAtFiveMetres) {
  // Person at (5, 0): the circle samples at (5, +-0.25) give u = 320 -+ 25,
  // the widest (neighbours at 67.5 deg give 22.7 px). Head top circle z = 1.8:
  // smallest v at the far point (5.25, 0): 240 + 500 * 0.2 / 5.25 = 259.05.
  // Feet z = 0: largest v at the near point (4.75, 0): 240 + 500 * 2 / 4.75
  // = 450.53. Pixels overlapped: x 295..345 (295.0 is inside pixel 295, 345.0
  // inside 345), y 259..451 (450.53 reaches into pixel 451 = [450.5, 451.5)).
  const PomRect r = person_rectangle(level_camera(), {5, 0});
  EXPECT_EQ(r, (PomRect{295, 259, 345, 451}));
}

TEST(PersonRectangle, HandCheckedRoundingAtFourMetres) {
  // Person at (4, 0): u = 320 -+ 500 * 0.25 / 4 = 288.75 .. 351.25; 288.75
  // lies in pixel 289 ([288.5, 289.5)), 351.25 in 351. Top: 240 + 100 / 4.25
  // = 263.53, in pixel 264. Feet: 240 + 1000 / 3.75 = 506.7, clipped to 479.
  const PomRect r = person_rectangle(level_camera(), {4, 0});
  EXPECT_EQ(r, (PomRect{289, 264, 351, 479}));
}

TEST(PersonRectangle, HandCheckedInAHalfSizeView) {
  // The same box in a 320x240 view: view = (full + 0.5) / 2 - 0.5.
  // u 295..345 -> 147.25..172.25 -> pixels 147..172;
  // v 259.05..450.53 -> 129.27..225.01 -> pixels 129..225.
  const PomRect r = person_rectangle(level_camera(320, 240), {5, 0});
  EXPECT_EQ(r, (PomRect{147, 129, 172, 225}));
}

TEST(PersonRectangle, HandCheckedCloseUpIsClippedNotDropped) {
  // Person at (1, 0): feet at v = 240 + 1000 / 0.75 far below the image, so
  // the box is clipped to row 479 (as the original POM's boxes at the view
  // edge). Widest samples at 112.5 deg: 0.25 sin / (1 + 0.25 cos) = 0.25541
  // -> u = 320 -+ 127.70 -> pixels 192..448. Top: 240 + 500 * 0.2 / 1.25 =
  // 320 exactly -> pixel 320.
  const PomRect r = person_rectangle(level_camera(), {1, 0});
  EXPECT_EQ(r, (PomRect{192, 320, 448, 479}));
  // Unless the foot point must be in view.
  RectangleOptions strict;
  strict.require_foot_in_view = true;
  EXPECT_FALSE(person_rectangle(level_camera(), {1, 0}, {}, strict).visible());
  EXPECT_TRUE(person_rectangle(level_camera(), {5, 0}, {}, strict).visible());
}

TEST(PersonRectangle, NotVisibleBehindAroundOrOutside) {
  const CameraModel cam = level_camera();
  EXPECT_FALSE(person_rectangle(cam, {-3, 0}).visible());    // behind
  EXPECT_FALSE(person_rectangle(cam, {0.1, 0}).visible());   // standing around the camera
  EXPECT_FALSE(person_rectangle(cam, {5, 10}).visible());    // far to the left, outside
  EXPECT_FALSE(person_rectangle(cam, {5, -10}).visible());   // far to the right
  // Just inside the left edge: u0 < 0 clipped to 0, still visible.
  // Left edge of the image is u = -0.5: y / x = 320.5 / 500 = 0.641.
  const PomRect edge = person_rectangle(cam, {5, 5 * 0.641 + 0.2});
  ASSERT_TRUE(edge.visible());
  EXPECT_EQ(edge.xmin, 0);
  EXPECT_LT(edge.width(), 25);
  EXPECT_FALSE(person_rectangle(cam, {5, 5 * 0.641 + 0.3}).visible());  // wholly left of it
}

TEST(PersonRectangle, PersonModelSetsTheSize) {
  const CameraModel cam = level_camera();
  const PomRect normal = person_rectangle(cam, {5, 0});
  const PomRect wide = person_rectangle(cam, {5, 0}, PersonModel{1.8, 1.0});
  const PomRect short_one = person_rectangle(cam, {5, 0}, PersonModel{1.0, 0.5});
  EXPECT_GT(wide.width(), normal.width() + 40);
  EXPECT_GT(short_one.ymin, normal.ymin + 60);
  EXPECT_EQ(short_one.ymax, normal.ymax);
}

TEST(PomRectangles, OneRowPerCameraOneEntryPerCell) {
  const std::vector<CameraModel> cams{level_camera(), level_camera(320, 240)};
  config::Grid cg;
  cg.set_size_x(4);
  cg.set_size_y(2);
  cg.set_cell_size(0.5);
  cg.set_origin_x(3);
  cg.set_origin_y(-1);
  const Grid g = grid_from_config(cg);
  const auto rects = pom_rectangles(cams, g);
  ASSERT_EQ(rects.size(), 2u);
  ASSERT_EQ(rects[0].size(), static_cast<std::size_t>(g.count()));
  for (int k = 0; k < g.count(); ++k) {
    EXPECT_EQ(rects[0][static_cast<std::size_t>(k)], person_rectangle(cams[0], g.cell_centre(k)));
    EXPECT_TRUE(rects[1][static_cast<std::size_t>(k)].visible());
    EXPECT_LT(rects[1][static_cast<std::size_t>(k)].xmax, 320);
  }
}

TEST(PomRectangles, FromRoomThrowsOnAnInvalidRoom) {
  config::Room room;
  room.mutable_grid()->set_size_x(1);
  room.mutable_grid()->set_size_y(1);
  room.mutable_grid()->set_cell_size(0.5);
  room.add_cameras()->set_id("x");  // no intrinsics, no pose
  EXPECT_THROW(pom_rectangles(room), std::invalid_argument);
}

}  // namespace
}  // namespace pomnet::geometry
