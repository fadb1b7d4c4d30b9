#include <gtest/gtest.h>

#include <cmath>

#include "pomnet/sim/world.hpp"
#include "sim_test_util.hpp"

namespace pomnet::sim {
namespace {

using testing::paper_room;
using testing::scene_from;

TEST(Scenario, ThePaperScenarioLoads) {
  auto scene = load_scenario(std::string(POMNET_SOURCE_DIR) + "/deploy/scenarios/paper.textproto");
  ASSERT_TRUE(scene.ok()) << scene.error();
  EXPECT_EQ(scene->cameras.size(), 4u);
  ASSERT_EQ(scene->people.size(), 3u);
  EXPECT_EQ(scene->people[0].tag, "1001");  // from the room's uwb tags
  EXPECT_EQ(scene->people[2].tag, "1003");
  EXPECT_DOUBLE_EQ(scene->duration_s, 360);
  EXPECT_EQ(scene->frame_count(), 9000);
  EXPECT_EQ(scene->frame_time(25) - scene->frame_time(0), kNsPerSecond);
  int metal = 0;
  for (const auto& s : scene->furniture) metal += s.metal ? 1 : 0;
  EXPECT_GE(metal, 2);
  EXPECT_EQ(scene->uwb_sensors.size(), 4u);  // the camera positions
  // Every path point is inside the room.
  for (const auto& w : scene->people) {
    for (const auto& p : w.path) {
      EXPECT_GT(p.x(), 0.3);
      EXPECT_LT(p.x(), 6.8);
      EXPECT_GT(p.y(), 0.3);
      EXPECT_LT(p.y(), 6.6);
    }
  }
}

TEST(Scenario, ThePaperScenarioHasNoneOfTheHardFeatures) {
  auto scene = load_scenario(std::string(POMNET_SOURCE_DIR) + "/deploy/scenarios/paper.textproto");
  ASSERT_TRUE(scene.ok()) << scene.error();
  EXPECT_TRUE(scene->light_changes.empty());
  EXPECT_FALSE(scene->person_shadows);
  EXPECT_TRUE(scene->exposure.empty());
  for (const auto& w : scene->people) EXPECT_TRUE(w.stops.empty()) << w.id;
  ASSERT_EQ(scene->lamps.size(), 2u);
  EXPECT_NEAR(scene->lamps[0].pos.x(), 2.13, 1e-9);
  EXPECT_NEAR(scene->lamps[1].pos.x(), 4.97, 1e-9);
  EXPECT_NEAR(scene->lamps[1].pos.y(), 3.45, 1e-9);
}

// paper-hard.textproto: the paper scenario's room, furniture, people and
// paths, with lights switching, shadows, pauses and auto-exposure.
TEST(Scenario, TheHardScenarioIsThePaperOneWithTheHardFeatures) {
  auto paper = load_scenario(std::string(POMNET_SOURCE_DIR) + "/deploy/scenarios/paper.textproto");
  auto hard =
      load_scenario(std::string(POMNET_SOURCE_DIR) + "/deploy/scenarios/paper-hard.textproto");
  ASSERT_TRUE(paper.ok()) << paper.error();
  ASSERT_TRUE(hard.ok()) << hard.error();
  EXPECT_EQ(hard->room.SerializeAsString(), paper->room.SerializeAsString());
  EXPECT_EQ(hard->duration_s, paper->duration_s);
  EXPECT_EQ(hard->seed, paper->seed);
  EXPECT_EQ(hard->uwb.SerializeAsString(), paper->uwb.SerializeAsString());
  ASSERT_EQ(hard->furniture.size(), paper->furniture.size());
  for (std::size_t i = 0; i < paper->furniture.size(); ++i) {
    EXPECT_EQ(hard->furniture[i].name, paper->furniture[i].name);
    EXPECT_EQ(hard->furniture[i].center, paper->furniture[i].center);
  }
  ASSERT_EQ(hard->people.size(), paper->people.size());
  for (std::size_t i = 0; i < paper->people.size(); ++i) {
    const auto &h = hard->people[i], &p = paper->people[i];
    EXPECT_EQ(h.id, p.id);
    EXPECT_EQ(h.tag, p.tag);
    EXPECT_EQ(h.path, p.path);
    EXPECT_EQ(h.closed, p.closed);
    EXPECT_EQ(h.speed, p.speed);
    EXPECT_EQ(h.start_offset, p.start_offset);
    EXPECT_EQ(h.height, p.height);
    // Each stands still at least once for 10-15 s, within the run.
    ASSERT_FALSE(h.stops.empty()) << h.id;
    double t = 0, walked = 0;
    for (const auto& s : h.stops) {
      EXPECT_GE(s.duration, 10) << h.id;
      EXPECT_LE(s.duration, 15) << h.id;
      t += (s.at - walked) / h.speed + s.duration;
      walked = s.at;
    }
    EXPECT_LT(t, hard->duration_s) << h.id;
  }
  // The lights switch on once and off once (globally), and a lamp too.
  int on = 0, off = 0;
  for (const auto& c : hard->light_changes) {
    if (c.lamp < 0) (c.level > 1 ? on : off) += 1;
  }
  EXPECT_EQ(on, 1);
  EXPECT_EQ(off, 1);
  ASSERT_EQ(hard->lamps.size(), 3u);
  EXPECT_TRUE(hard->lamps[0].person_shadows && hard->lamps[1].person_shadows);
  EXPECT_FALSE(hard->lamps[2].person_shadows);
  EXPECT_NEAR(hard->lamps[0].pos.x(), paper->lamps[0].pos.x(),
              1e-9);  // where the paper's lights are
  EXPECT_NEAR(hard->lamps[1].pos.x(), paper->lamps[1].pos.x(), 1e-9);
  ASSERT_TRUE(hard->person_shadows);
  EXPECT_TRUE(hard->person_shadows->walls);
  ASSERT_NE(hard->exposure_of("cam0"), nullptr);
  ASSERT_NE(hard->exposure_of("cam3"), nullptr);
  EXPECT_DOUBLE_EQ(hard->exposure_of("cam3")->time_constant, 4.0);
  EXPECT_DOUBLE_EQ(hard->exposure_of("cam1")->time_constant, 2.0);
}

TEST(Scenario, ParseErrorsNameFileAndLine) {
  auto bad = parse_scenario_text("duration: 5\nnot_a_field: 1\n", "s.textproto");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().find("s.textproto:2:"), std::string::npos) << bad.error();
  EXPECT_NE(bad.error().find("not_a_field"), std::string::npos) << bad.error();
}

TEST(Scenario, SceneErrorsNameTheField) {
  auto make = [](const std::string& text) {
    auto p = parse_scenario_text(text, "s");
    EXPECT_TRUE(p.ok()) << p.error();
    return make_scene(p.value(), paper_room(), "s.textproto");
  };
  auto speed = make("people { id: \"a\" path { x: 1 y: 1 } speed: 0 }");
  ASSERT_FALSE(speed.ok());
  EXPECT_EQ(speed.error(), "s.textproto: people[0] (\"a\").speed: must be > 0");
  auto path = make("people { id: \"a\" }");
  ASSERT_FALSE(path.ok());
  EXPECT_NE(path.error().find("path: at least one point"), std::string::npos);
  auto box = make("furniture { name: \"desk\" center { x: 1 y: 1 } size_x: 1 size_y: 1 z_max: 0 }");
  ASSERT_FALSE(box.ok());
  EXPECT_NE(box.error().find("furniture[0] (\"desk\"): z_max must be > z_min"), std::string::npos);
  auto tag = make("people { id: \"a\" tag: \"x1\" path { x: 1 y: 1 } }");
  ASSERT_FALSE(tag.ok());
  EXPECT_NE(tag.error().find("a decimal tag id"), std::string::npos);
  auto twice = make("people { id: \"alice\" path { x: 1 y: 1 } } people { id: \"b\" tag: \"1001\" path { x: 2 y: 2 } }");
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(twice.error().find("already worn by alice"), std::string::npos);
  auto file = load_scenario("/nonexistent/s.textproto");
  ASSERT_FALSE(file.ok());
  EXPECT_EQ(file.error(), "/nonexistent/s.textproto: cannot open for reading");
}

TEST(Walker, ClosedLoopAndBackAndForth) {
  Walker loop;
  loop.path = {{0, 0}, {4, 0}, {4, 2}, {0, 2}};  // 12 m around
  loop.speed = 1;
  auto a = walker_state(loop, 5.0);  // 4 along x, 1 up
  EXPECT_NEAR(a.pos.x(), 4, 1e-12);
  EXPECT_NEAR(a.pos.y(), 1, 1e-12);
  EXPECT_NEAR(a.heading, M_PI / 2, 1e-12);
  auto b = walker_state(loop, 12.5);  // once round, then 0.5
  EXPECT_NEAR(b.pos.x(), 0.5, 1e-9);
  EXPECT_NEAR(b.pos.y(), 0, 1e-9);

  Walker line;
  line.path = {{1, 1}, {4, 1}};
  line.closed = false;
  line.speed = 0.5;
  line.start_offset = 1.0;
  auto c = walker_state(line, 2.0);  // 1 + 1 = 2 m: at x = 3, going +x
  EXPECT_NEAR(c.pos.x(), 3, 1e-12);
  EXPECT_NEAR(c.heading, 0, 1e-12);
  auto d = walker_state(line, 8.0);  // 1 + 4 = 5 m: 3 out, 2 back: x = 2, going -x
  EXPECT_NEAR(d.pos.x(), 2, 1e-12);
  EXPECT_NEAR(std::abs(d.heading), M_PI, 1e-12);

  Walker still;
  still.path = {{2, 3}};
  auto e = walker_state(still, 100);
  EXPECT_FALSE(e.moving);
  EXPECT_EQ(e.pos, Eigen::Vector2d(2, 3));
}

TEST(Walker, BodyStandsOnTheFloorAndReachesItsHeight) {
  Walker w;
  w.path = {{2, 2}, {5, 2}};
  w.height = 1.75;
  for (double t : {0.0, 0.3, 0.77, 1.4}) {
    const auto parts = body_parts(w, walker_state(w, t));
    ASSERT_EQ(parts.size(), 6u);  // 2 legs, torso, 2 arms, head
    double zmin = 1e9, zmax = -1e9;
    for (const auto& p : parts) {
      for (const auto& q : p.points) {
        zmin = std::min(zmin, q.z());
        zmax = std::max(zmax, q.z());
      }
    }
    EXPECT_NEAR(zmin, 0.0, 0.05) << "t " << t;  // feet on the floor (the limb's corners dip a little)
    EXPECT_LE(zmax, 1.75 + 1e-9);
    EXPECT_GT(zmax, 1.75 - 0.1);  // the hips drop a little mid-stride
  }
  Walker still;
  still.path = {{2, 2}};
  still.height = 1.8;
  double top = 0;
  for (const auto& p : body_parts(still, walker_state(still, 3))) {
    for (const auto& q : p.points) top = std::max(top, q.z());
  }
  EXPECT_DOUBLE_EQ(top, 1.8);
}

TEST(Solid, RayAndSegmentTests) {
  Solid s;
  s.center = {2, 0};
  s.half_x = 0.5;
  s.half_y = 0.5;
  s.z_min = 0;
  s.z_max = 1;
  auto h = s.intersect({0, 0, 0.5}, {1, 0, 0});
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->t, 1.5, 1e-12);
  EXPECT_NEAR(h->normal.x(), -1, 1e-12);
  EXPECT_FALSE(s.intersect({0, 0, 1.5}, {1, 0, 0}));
  EXPECT_TRUE(s.blocks({0, 0, 0.5}, {4, 0, 0.5}));
  EXPECT_FALSE(s.blocks({0, 0, 0.5}, {1.2, 0, 0.5}));
  s.set_yaw(M_PI / 4);  // a diamond: corner at x = 2 - 0.707
  auto r = s.intersect({0, 0, 0.5}, {1, 0, 0});
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->t, 2 - std::sqrt(0.5), 1e-9);
}

}  // namespace
}  // namespace pomnet::sim
