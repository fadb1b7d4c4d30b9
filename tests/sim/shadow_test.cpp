// Person shadows: darker floor away from the light, never in the mask.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "pomnet/sim/shadows.hpp"
#include "pomnet/sim/simulator.hpp"
#include "sim_test_util.hpp"

namespace pomnet::sim {
namespace {

using testing::scene_from;

// One person standing at (3.5, 3.4), one lamp at x = 1.0 (to the person's
// -x side), noise and drift off; with or without shadows.
Scene one_lamp(bool shadows) {
  return scene_from(std::string("duration: 0.04 people { id: \"p\" path { x: 3.5 y: 3.4 } }"
                                " render { noise_sigma: 0 lighting_drift: 0"
                                "  lights { name: \"lamp\" position { x: 1.0 y: 3.4 } }") +
                    (shadows ? " person_shadows { factor: 0.5 softness: 0.03 }" : "") + " }");
}

double grey_at(const cv::Mat& colour, const Eigen::Vector2d& px) {
  const cv::Rect r(static_cast<int>(std::lround(px.x())) - 1,
                   static_cast<int>(std::lround(px.y())) - 1, 3, 3);
  cv::Mat g;
  cv::cvtColor(colour(r), g, cv::COLOR_BGR2GRAY);
  return cv::mean(g)[0];
}

TEST(Shadows, DarkenTheFloorAwayFromTheLightAndStayOutOfTheMask) {
  const Simulator lit(one_lamp(false));
  const Simulator shaded(one_lamp(true));
  const auto parts = shaded.parts(0);
  // 0.4 m from the feet: away from the lamp (+x, behind the left leg), and toward it (-x).
  const Eigen::Vector3d away(3.9, 3.49, 0), toward(3.1, 3.4, 0);
  int checked = 0;
  for (std::size_t c = 0; c < shaded.camera_count(); ++c) {
    const auto& cam = shaded.scene().cameras[c];
    cv::Mat a, b, mask_a, mask_b;
    lit.render_colour(0, c, parts, a);
    shaded.render_colour(0, c, parts, b);
    lit.render_mask(0, c, parts, mask_a);
    shaded.render_mask(0, c, parts, mask_b);
    // The masks hold the person only: the same with and without shadows.
    EXPECT_EQ(cv::norm(mask_a, mask_b, cv::NORM_INF), 0) << "camera " << c;
    const auto px_away = cam.project(away), px_toward = cam.project(toward);
    ASSERT_TRUE(px_away && px_toward);
    const auto view_away = cam.to_view(*cam.project_undistorted(away));
    const cv::Point va(static_cast<int>(std::lround(view_away.x())),
                       static_cast<int>(std::lround(view_away.y())));
    ASSERT_TRUE(cv::Rect(0, 0, mask_b.cols, mask_b.rows).contains(va));
    // Where the person hides the floor point this camera cannot show its shadow.
    if (mask_b.at<unsigned char>(va) != 0) continue;
    const cv::Point ia(static_cast<int>(std::lround(px_away->x())),
                       static_cast<int>(std::lround(px_away->y())));
    ASSERT_EQ(shaded.renderer(c).surface().at<unsigned char>(ia), kFloor);
    EXPECT_LT(grey_at(b, *px_away), 0.7 * grey_at(a, *px_away)) << "camera " << c;
    EXPECT_NEAR(grey_at(b, *px_toward), grey_at(a, *px_toward), 1.0) << "camera " << c;
    ++checked;
  }
  EXPECT_GE(checked, 2);
}

TEST(Shadows, AnOffLampCastsNoneAndTheDefaultSceneHasNone) {
  const Scene plain = scene_from("people { id: \"p\" path { x: 3.5 y: 3.4 } }");
  EXPECT_FALSE(plain.person_shadows);
  ASSERT_EQ(plain.lamps.size(), 2u);  // the two default ceiling lights
  EXPECT_EQ(plain.lamps[0].name, "light1");
  EXPECT_DOUBLE_EQ(plain.lamps[0].pos.z(), 2.65);
  // A lamp at level 0 lights nothing and casts no shadow.
  const auto off = [](bool shadows) {
    return Simulator(
        scene_from(std::string("duration: 0.04 people { id: \"p\" path { x: 3.5 y: 3.4 } }"
                               " render { noise_sigma: 0 lighting_drift: 0"
                               "  lights { name: \"a\" position { x: 1.0 y: 3.4 } }"
                               "  lights { name: \"b\" position { x: 6.0 y: 3.4 } level: 0 }") +
                       (shadows ? " person_shadows { }" : "") + " }",
                   1));
  };
  const Simulator with = off(true), without = off(false);
  cv::Mat a, b;
  with.render_colour(0, 0, with.parts(0), a);
  without.render_colour(0, 0, without.parts(0), b);
  // Only lamp a's shadow (on the +x side) differs; the -x side, where b's would fall, does not.
  const auto& cam = with.scene().cameras[0];
  const auto toward_a = cam.project(Eigen::Vector3d(3.1, 3.4, 0));
  ASSERT_TRUE(toward_a);
  EXPECT_NEAR(grey_at(a, *toward_a), grey_at(b, *toward_a), 1.0);
  EXPECT_GT(cv::norm(a, b, cv::NORM_INF), 10);
}

TEST(Shadows, OutlinesLieOnTheFloorBehindThePart) {
  const Scene scene = one_lamp(true);
  const auto& cam = scene.cameras[0];
  ShadowProjector proj(cam, RoomBox{0, 0, 7.1, 6.9, 2.7}, 1.0, 0.8);
  BodyPart post;  // a 1 m post, 0.2 m square, at (3.5, 3.4)
  for (double z : {0.0, 1.0}) {
    for (double dx : {-0.1, 0.1}) {
      for (double dy : {-0.1, 0.1}) post.points.emplace_back(3.5 + dx, 3.4 + dy, z);
    }
  }
  std::vector<std::vector<cv::Point2d>> out;
  // Light 2 m up above x = 1.5: the top's shadow from x = 1.5 + 2 * 1.9 = 5.3 to 1.5 + 2 * 2.1
  // = 5.7.
  proj.outlines(post, Eigen::Vector3d(1.5, 3.4, 2.0), false, out);
  ASSERT_EQ(out.size(), 1u);
  std::vector<cv::Point2f> poly;
  for (const auto& q : out[0]) poly.emplace_back(static_cast<float>(q.x), static_cast<float>(q.y));
  auto inside = [&](const Eigen::Vector3d& p) {
    const auto px = cam.project(p);
    return cv::pointPolygonTest(
               poly, cv::Point2f(static_cast<float>(px->x()), static_cast<float>(px->y())), false) >
           0;
  };
  EXPECT_TRUE(inside({4.5, 3.4, 0}));
  EXPECT_TRUE(inside({5.5, 3.4, 0}));
  EXPECT_FALSE(inside({5.8, 3.4, 0}));
  EXPECT_FALSE(inside({3.2, 3.4, 0}));  // the light's side
  EXPECT_FALSE(inside({4.5, 3.9, 0}));
}

}  // namespace
}  // namespace pomnet::sim
