// People standing still: Person.pauses in walker_state, the truth, the
// masks and the scenario checks.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>

#include "pomnet/sim/simulator.hpp"
#include "pomnet/sim/world.hpp"
#include "sim_test_util.hpp"

namespace pomnet::sim {
namespace {

using testing::paper_room;
using testing::scene_from;

Walker line_walker() {
  Walker w;
  w.path = {{1, 1}, {5, 1}};  // 4 m, walked back and forth
  w.closed = false;
  w.speed = 1.0;
  return w;
}

TEST(Pause, TheWalkerStandsForTheDurationThenWalksOn) {
  Walker w = line_walker();
  w.stops = {Stop{2.0, 12.0, 0.0, 4.0}};  // at x = 3 from t = 2 s to 14 s
  const auto before = walker_state(w, 1.0);
  EXPECT_NEAR(before.pos.x(), 2.0, 1e-12);
  EXPECT_TRUE(before.moving);
  for (double t : {2.0, 2.5, 8.0, 13.99}) {
    const auto st = walker_state(w, t);
    EXPECT_TRUE(st.paused) << t;
    EXPECT_FALSE(st.moving) << t;
    EXPECT_NEAR(st.pos.x(), 3.0, 1e-12) << t;
    EXPECT_NEAR(st.pos.y(), 1.0, 1e-12) << t;
    EXPECT_NEAR(st.heading, 0.0, 1e-12) << t;  // still facing the way they walked
  }
  const auto after = walker_state(w, 15.0);  // 1 s of walking after the stop
  EXPECT_FALSE(after.paused);
  EXPECT_NEAR(after.pos.x(), 4.0, 1e-12);
  EXPECT_NEAR(after.distance, 3.0, 1e-12);
  // The stride eases out before the stop and in after it.
  EXPECT_NEAR(walker_state(w, 1.8).gait, 0.5, 1e-9);
  EXPECT_NEAR(walker_state(w, 14.2).gait, 0.5, 1e-9);
  EXPECT_DOUBLE_EQ(walker_state(w, 1.0).gait, 1.0);
  // Without stops the walk is unchanged.
  const Walker plain = line_walker();
  EXPECT_NEAR(walker_state(plain, 3.0).pos.x(), 4.0, 1e-12);
  EXPECT_DOUBLE_EQ(walker_state(plain, 3.0).gait, 1.0);
}

TEST(Pause, SwayLeansTheBodyButNotTheFeet) {
  Walker w = line_walker();
  w.stops = {Stop{2.0, 12.0, 0.03, 4.0}};
  const auto st = walker_state(w, 2.0 + 3.0);  // 3 s in: sin(2 pi 3 / 4) = -1, envelope 1
  EXPECT_NEAR(st.lean, -0.03, 1e-9);
  EXPECT_NEAR(st.pos.x(), 3.0, 1e-12);
  WalkerState upright = st;
  upright.lean = 0;
  const auto leaning = body_parts(w, st);
  const auto straight = body_parts(w, upright);
  ASSERT_EQ(leaning.size(), straight.size());
  for (std::size_t i = 0; i < leaning.size(); ++i) {
    for (std::size_t k = 0; k < leaning[i].points.size(); ++k) {
      const Eigen::Vector3d& a = leaning[i].points[k];
      const Eigen::Vector3d& b = straight[i].points[k];
      // Heading +x, so left is +y: shifted by lean * z / height, feet not at all.
      EXPECT_NEAR(a.y() - b.y(), -0.03 * b.z() / w.height, 1e-12);
      EXPECT_NEAR(a.x(), b.x(), 1e-12);
      EXPECT_NEAR(a.z(), b.z(), 1e-12);
    }
  }
  EXPECT_NEAR(walker_state(w, 2.0).lean, 0.0, 1e-12);  // it fades in
}

TEST(Pause, DistanceToAPathPoint) {
  Walker loop;
  loop.path = {{0, 0}, {4, 0}, {4, 2}, {0, 2}};               // 12 m round
  loop.start_offset = 5.0;                                    // starts 1 m up the x = 4 side
  EXPECT_NEAR(distance_to_point(loop, 2, 0.0), 1.0, 1e-12);   // (4, 2) at arc 6
  EXPECT_NEAR(distance_to_point(loop, 0, 0.0), 7.0, 1e-12);   // (0, 0) at arc 0 = 12
  EXPECT_NEAR(distance_to_point(loop, 2, 1.5), 13.0, 1e-12);  // the next lap
  Walker line = line_walker();  // 4 m out and back: point 1 at 4, point 0 at 8
  EXPECT_NEAR(distance_to_point(line, 1, 0.0), 4.0, 1e-12);
  EXPECT_NEAR(distance_to_point(line, 0, 0.5), 8.0, 1e-12);
  EXPECT_NEAR(distance_to_point(line, 0, 0.0), 0.0, 1e-12);
}

// The paused person in the simulator: truth constant, mask present.
TEST(Pause, TruthIsConstantAndTheMaskPresentDuringThePause) {
  const Simulator sim(scene_from(
      "duration: 16 render { noise_sigma: 0 }"
      " people { id: \"alice\" path { x: 1.5 y: 3.4 } path { x: 5.5 y: 3.4 } closed: false speed: 1"
      "  pauses { at: 2 duration: 12 } }"));
  const double fps = sim.scene().fps();
  const auto at = [&](double t) { return static_cast<int>(std::lround(t * fps)); };
  const auto p0 = sim.truth(at(2.0)).points.at(0).pos;
  EXPECT_NEAR(p0.x, 3.5, 1e-9);
  for (int f = at(2.0); f < at(14.0); f += 5) {
    const auto p = sim.truth(f).points.at(0).pos;
    EXPECT_EQ(p.x, p0.x) << "frame " << f;
    EXPECT_EQ(p.y, p0.y) << "frame " << f;
  }
  EXPECT_GT(sim.truth(at(15.0)).points.at(0).pos.x, p0.x + 0.5);
  EXPECT_LT(sim.truth(at(1.0)).points.at(0).pos.x, p0.x - 0.5);
  for (double t : {2.5, 8.0, 13.5}) {
    const auto parts = sim.parts(at(t));
    for (std::size_t c = 0; c < sim.camera_count(); ++c) {
      cv::Mat mask;
      sim.render_mask(at(t), c, parts, mask);
      EXPECT_GT(cv::countNonZero(mask), 200) << "camera " << c << " t " << t;
    }
  }
  // The UWB tag's truth stands still too.
  ASSERT_FALSE(sim.uwb().empty());
  for (const auto& r : sim.uwb()) {
    const double t = ns_to_seconds(r.time_ns - sim.scene().start_time_ns);
    if (t > 2.05 && t < 13.95) {
      EXPECT_NEAR(r.truth.x(), 3.5, 1e-9);
    }
  }
}

TEST(Pause, ScenarioPausesResolveAndBadOnesNameFileLineAndField) {
  const Scene s = scene_from(
      "people { id: \"a\" path { x: 1 y: 1 } path { x: 5 y: 1 } closed: false"
      "  pauses { at_point: 1 duration: 10 } pauses { at: 6 duration: 11 sway: 0 } }");
  ASSERT_EQ(s.people.size(), 1u);
  ASSERT_EQ(s.people[0].stops.size(), 2u);
  EXPECT_NEAR(s.people[0].stops[0].at, 4.0, 1e-12);
  EXPECT_DOUBLE_EQ(s.people[0].stops[0].duration, 10);
  EXPECT_DOUBLE_EQ(s.people[0].stops[1].at, 6);
  EXPECT_DOUBLE_EQ(s.people[0].stops[1].sway, 0);

  auto make = [](const std::string& text) {
    auto p = parse_scenario_with_lines(text, "s.textproto");
    EXPECT_TRUE(p.ok()) << p.error();
    return make_scene(p->scenario, paper_room(), "s.textproto", p->lines);
  };
  const std::string person = "people {\n  id: \"a\"\n  path { x: 1 y: 1 } path { x: 5 y: 1 }\n";
  auto both = make(person + "  pauses { at: 1 at_point: 0 duration: 10 }\n}\n");
  ASSERT_FALSE(both.ok());
  EXPECT_EQ(both.error(),
            "s.textproto:4: people[0] (\"a\").pauses[0]: give exactly one of at and at_point");
  auto dur = make(person + "  pauses { at: 1 }\n  pauses { at: 2\n    duration: -1 }\n}\n");
  ASSERT_FALSE(dur.ok());
  EXPECT_EQ(dur.error(), "s.textproto:4: people[0] (\"a\").pauses[0].duration: required");
  auto neg =
      make(person + "  pauses { at: 1 duration: 3 }\n  pauses { at: 2\n    duration: -1 }\n}\n");
  ASSERT_FALSE(neg.ok());
  EXPECT_EQ(neg.error(), "s.textproto:6: people[0] (\"a\").pauses[1].duration: must be > 0");
  auto order = make(person + "  pauses { at: 5 duration: 3 }\n  pauses { at: 2 duration: 3 }\n}\n");
  ASSERT_FALSE(order.ok());
  EXPECT_NE(
      order.error().find(
          "s.textproto:5: people[0] (\"a\").pauses[1].at: must be >= the previous pause's (5 m)"),
      std::string::npos)
      << order.error();
  auto index = make(person + "  pauses { at_point: 2 duration: 3 }\n}\n");
  ASSERT_FALSE(index.ok());
  EXPECT_NE(
      index.error().find(
          "s.textproto:4: people[0] (\"a\").pauses[0].at_point: must be a path index in [0, 1]"),
      std::string::npos)
      << index.error();
  auto still = make("people { id: \"a\" path { x: 1 y: 1 } pauses { at: 1 duration: 3 } }");
  ASSERT_FALSE(still.ok());
  EXPECT_NE(still.error().find("stands still already"), std::string::npos);
  // Existing checks name the line too when it is known.
  auto speed = make("duration: 3\npeople {\n  id: \"a\"\n  path { x: 1 y: 1 }\n  speed: 0\n}\n");
  ASSERT_FALSE(speed.ok());
  EXPECT_EQ(speed.error(), "s.textproto:5: people[0] (\"a\").speed: must be > 0");
}

}  // namespace
}  // namespace pomnet::sim
