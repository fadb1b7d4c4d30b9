// Lights switching (Render.light_events, lamps) and auto-exposure.
#include "pomnet/sim/lighting.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "pomnet/sim/simulator.hpp"
#include "sim_test_util.hpp"

namespace pomnet::sim {
namespace {

using testing::paper_room;
using testing::scene_from;

double frame_mean(const Simulator& sim, int frame, std::size_t camera) {
  cv::Mat colour, grey;
  sim.render_colour(frame, camera, sim.parts(frame), colour);
  cv::cvtColor(colour, grey, cv::COLOR_BGR2GRAY);
  return cv::mean(grey)[0];
}

// The mean of a 5 x 5 patch of the colour frame around a floor point.
double patch_mean(const cv::Mat& colour, const geometry::CameraModel& cam,
                  const Eigen::Vector3d& p) {
  const auto px = cam.project(p);
  EXPECT_TRUE(px);
  const cv::Rect r(static_cast<int>(std::lround(px->x())) - 2,
                   static_cast<int>(std::lround(px->y())) - 2, 5, 5);
  EXPECT_EQ(r & cv::Rect(0, 0, colour.cols, colour.rows), r);
  cv::Mat grey;
  cv::cvtColor(colour(r), grey, cv::COLOR_BGR2GRAY);
  return cv::mean(grey)[0];
}

TEST(LightLevel, StepsRampsAndRampsCutShort) {
  const std::vector<LightChange> changes = {
      {1.0, 2.0, 0.0, -1}, {2.0, 0.0, 1.0, 0}, {3.0, 1.0, 2.0, -1}, {3.5, 0.5, 0.0, 0}};
  EXPECT_DOUBLE_EQ(light_level(changes, -1, 1.0, 0.5), 1.0);
  EXPECT_DOUBLE_EQ(light_level(changes, -1, 1.0, 1.0), 2.0);  // a step at its time
  EXPECT_DOUBLE_EQ(light_level(changes, -1, 1.0, 2.9), 2.0);
  EXPECT_DOUBLE_EQ(light_level(changes, -1, 1.0, 4.0), 1.5);  // half way down the 2 s ramp
  EXPECT_DOUBLE_EQ(light_level(changes, -1, 1.0, 9.0), 1.0);
  // Lamp 0: from 1 down to 0 over 1 s from t = 2, cut short at 3.5 (already at 0) by a step.
  EXPECT_DOUBLE_EQ(light_level(changes, 0, 1.0, 2.25), 0.75);
  EXPECT_DOUBLE_EQ(light_level(changes, 0, 1.0, 3.2), 0.0);
  EXPECT_DOUBLE_EQ(light_level(changes, 0, 1.0, 3.5), 0.5);
  // A ramp that a later change interrupts starts the next one where it had got to.
  const std::vector<LightChange> cut = {{0.0, 3.0, 2.0, -1}, {1.0, 1.0, 1.0, -1}};
  EXPECT_DOUBLE_EQ(light_level(cut, -1, 1.0, 1.0), 2.0);
  EXPECT_DOUBLE_EQ(light_level(cut, -1, 1.0, 1.5), 1.5);
}

TEST(LightsSwitching, ALightsOnEventBrightensTheFramesAfterItAndNotBefore) {
  // 10 frames at 25 fps; the lights go on (+40 %) at t = 0.18 s, between frames 4 and 5.
  const Simulator sim(
      scene_from("duration: 0.4 people { id: \"p\" path { x: 3.5 y: 3.4 } }"
                 " render { lighting_drift: 0 light_events { time: 0.18 level: 1.4 } }",
                 2));
  for (std::size_t c = 0; c < sim.camera_count(); ++c) {
    const double m0 = frame_mean(sim, 0, c);
    for (int f = 1; f <= 4; ++f)
      EXPECT_NEAR(frame_mean(sim, f, c), m0, 0.3) << "camera " << c << " frame " << f;
    // Less than +40 %: the brightest walls saturate.
    for (int f = 5; f <= 9; ++f)
      EXPECT_GT(frame_mean(sim, f, c), 1.15 * m0) << "camera " << c << " frame " << f;
  }
  // Without the event nothing changes.
  const Simulator plain(scene_from(
      "duration: 0.4 people { id: \"p\" path { x: 3.5 y: 3.4 } } render { lighting_drift: 0 }", 1));
  EXPECT_NEAR(frame_mean(plain, 9, 0), frame_mean(plain, 0, 0), 0.3);
  EXPECT_NEAR(frame_mean(plain, 0, 0), frame_mean(sim, 0, 0), 1e-9);
}

TEST(LightsSwitching, OneLampBrightensItsRegion) {
  const Simulator sim(
      scene_from("duration: 0.4 render { lighting_drift: 0 noise_sigma: 0"
                 "  lights { name: \"west\" position { x: 1.5 y: 3.45 } }"
                 "  lights { name: \"east\" position { x: 5.6 y: 3.45 } }"
                 "  light_events { time: 0.1 light: \"east\" level: 2.5 } }",
                 1));
  cv::Mat before, after;
  sim.render_colour(0, 0, {}, before);
  sim.render_colour(5, 0, {}, after);
  const auto& cam = sim.scene().cameras[0];
  const Eigen::Vector3d under_west(1.5, 3.45, 0), under_east(5.6, 3.45, 0);
  const double west = patch_mean(after, cam, under_west) / patch_mean(before, cam, under_west);
  const double east = patch_mean(after, cam, under_east) / patch_mean(before, cam, under_east);
  EXPECT_GT(east, 1.4);
  EXPECT_LT(west, 1.2);
  EXPECT_GT(east, west + 0.3);
  // Switching back gives the time-0 frame again (the relit room is cached per level).
  const Simulator back(
      scene_from("duration: 0.4 render { lighting_drift: 0 noise_sigma: 0"
                 "  lights { name: \"west\" position { x: 1.5 y: 3.45 } }"
                 "  lights { name: \"east\" position { x: 5.6 y: 3.45 } }"
                 "  light_events { time: 0.1 light: \"east\" level: 2.5 } light_events { time: 0.2 "
                 "light: \"east\" level: 1 } }",
                 1));
  cv::Mat a, b, c, b2;
  back.render_colour(0, 0, {}, a);
  back.render_colour(3, 0, {}, b);
  back.render_colour(7, 0, {}, c);
  back.render_colour(3, 0, {}, b2);
  EXPECT_EQ(cv::norm(a, c, cv::NORM_INF), 0);
  EXPECT_GT(cv::norm(a, b, cv::NORM_INF), 20);
  EXPECT_EQ(cv::norm(b, b2, cv::NORM_INF), 0);
  cv::Mat fresh;  // a renderer that never saw frame 3 before
  const Simulator again(back.scene());
  again.render_colour(3, 0, {}, fresh);
  EXPECT_EQ(cv::norm(b, fresh, cv::NORM_INF), 0);
}

TEST(AutoExposure, GainsFollowAFirstOrderLag) {
  ExposureSettings s;
  s.time_constant = 0.5;
  std::vector<double> mean(50, 100.0);
  for (std::size_t f = 10; f < mean.size(); ++f) mean[f] = 200.0;
  const auto g = exposure_gains(s, mean, 100.0, 0.04);
  for (int f = 0; f < 10; ++f) EXPECT_DOUBLE_EQ(g[f], 1.0);
  const double a = 1.0 - std::exp(-0.04 / 0.5);
  for (int f = 10; f < 50; ++f) {
    const double expect = std::log(0.5) * (1.0 - std::pow(1.0 - a, f - 9));
    EXPECT_NEAR(std::log(g[f]), expect, 1e-12) << f;
  }
  // Limits hold, and a start off target starts settled.
  s.min_gain = 0.8;
  const auto clamped = exposure_gains(s, mean, 100.0, 0.04);
  EXPECT_DOUBLE_EQ(clamped.back(), 0.8);
  const auto settled = exposure_gains(s, std::vector<double>(5, 50.0), 100.0, 0.04);
  EXPECT_DOUBLE_EQ(settled[0], 2.0);
  EXPECT_DOUBLE_EQ(settled[4], 2.0);
}

TEST(AutoExposure, BringsTheMeanBackTowardItsTargetAfterAStep) {
  // Lights +40 % at t = 0.98 s; cam1 adapts with a 0.5 s time constant, the others not at all.
  const Simulator sim(
      scene_from("duration: 4 render { lighting_drift: 0 noise_sigma: 0"
                 "  light_events { time: 0.98 level: 1.4 }"
                 "  auto_exposure { camera: \"cam1\" time_constant: 0.5 } }",
                 2));
  const double target = sim.renderer(1).mean_grey();
  const double before = frame_mean(sim, 20, 1);
  const double step = frame_mean(sim, 25, 1);
  const double later = frame_mean(sim, 99, 1);  // 6 time constants on
  EXPECT_NEAR(before, target, 0.01 * target);
  EXPECT_GT(step, 1.15 * before);
  EXPECT_LT(std::abs(later - target), 0.1 * (step - target))
      << before << " " << step << " " << later;
  // Monotonic drift back: each frame's gain at most the previous one's.
  for (int f = 26; f < 100; ++f)
    EXPECT_LE(sim.exposure_gain(f, 1), sim.exposure_gain(f - 1, 1)) << f;
  EXPECT_NEAR(sim.exposure_gain(99, 1), 1.0 / 1.4, 0.01);
  // cam0 has no auto-exposure: its frames stay bright.
  EXPECT_DOUBLE_EQ(sim.exposure_gain(99, 0), 1.0);
  EXPECT_GT(frame_mean(sim, 99, 0), 1.15 * frame_mean(sim, 20, 0));
}

TEST(Lighting, BadValuesNameFileLineAndField) {
  auto make = [](const std::string& text) {
    auto p = parse_scenario_with_lines(text, "s.textproto");
    EXPECT_TRUE(p.ok()) << p.error();
    return make_scene(p->scenario, paper_room(), "s.textproto", p->lines);
  };
  auto lamp = make(
      "render {\n  light_events { time: 1 level: 1.4 }\n  light_events { time: 2\n    light: "
      "\"desk\" level: 1 }\n}\n");
  ASSERT_FALSE(lamp.ok());
  EXPECT_EQ(
      lamp.error(),
      "s.textproto:4: render.light_events[1].light: no lamp named 'desk' (lamps: light1, light2)");
  auto order = make(
      "render {\n  light_events { time: 5 level: 1.4 }\n  light_events { time: 2 level: 1 }\n}\n");
  ASSERT_FALSE(order.ok());
  EXPECT_NE(
      order.error().find("s.textproto:3: render.light_events[1].time: before an earlier event"),
      std::string::npos)
      << order.error();
  auto high = make("render {\n  lights { name: \"a\"\n    position { x: 1 y: 1 z: 3.5 } }\n}\n");
  ASSERT_FALSE(high.ok());
  EXPECT_EQ(
      high.error(),
      "s.textproto:3: render.lights[0] (\"a\").position.z: must be in (0.5, ceiling_height = 2.7]");
  auto cam = make("render {\n  auto_exposure { camera: \"cam9\" }\n}\n");
  ASSERT_FALSE(cam.ok());
  EXPECT_EQ(cam.error(),
            "s.textproto:2: render.auto_exposure[0].camera: no camera 'cam9' in the room");
  auto tau = make("render { auto_exposure {\n time_constant: 0 } }\n");
  ASSERT_FALSE(tau.ok());
  EXPECT_EQ(tau.error(), "s.textproto:2: render.auto_exposure[0].time_constant: must be > 0");
  auto factor = make("render {\n  person_shadows { factor: 1.5 }\n}\n");
  ASSERT_FALSE(factor.ok());
  EXPECT_EQ(factor.error(), "s.textproto:2: render.person_shadows.factor: must be in [0, 1]");
  auto low = make(
      "people { id: \"a\" path { x: 1 y: 1 } height: 2.21 }\nrender {\n  ceiling_height: 2.3\n"
      "  person_shadows { }\n}\n");
  ASSERT_FALSE(low.ok());
  EXPECT_NE(
      low.error().find(
          "s.textproto:4: render.person_shadows: lamp 'light1' at 2.25 m is not above a's head"),
      std::string::npos)
      << low.error();
  auto level = make("render { light_events { time: 1 } }");
  ASSERT_FALSE(level.ok());
  EXPECT_EQ(level.error(), "s.textproto:1: render.light_events[0].level: required");
}

}  // namespace
}  // namespace pomnet::sim
