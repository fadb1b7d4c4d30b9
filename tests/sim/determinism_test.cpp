#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "pomnet/metrics/csv.hpp"
#include "pomnet/sim/simulator.hpp"
#include "sim_test_util.hpp"

namespace pomnet::sim {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

Scene short_paper_scene(std::uint64_t seed) {
  auto scene = load_scenario(std::string(POMNET_SOURCE_DIR) + "/deploy/scenarios/paper.textproto");
  EXPECT_TRUE(scene.ok()) << scene.error();
  Scene s = std::move(scene).value();
  s.duration_s = 0.4;  // 10 frames
  s.seed = seed;
  // Two cameras keep the test quick.
  s.cameras.erase(s.cameras.begin() + 2, s.cameras.end());
  while (s.room.cameras_size() > 2) s.room.mutable_cameras()->RemoveLast();
  return s;
}

fs::path run_to(const Scene& scene, const std::string& name) {
  const fs::path dir = fs::path(POMNET_BINARY_DIR) / "test-sim-output" / name;
  fs::remove_all(dir);
  OutputOptions o;
  o.out_dir = dir;
  o.video = true;
  ManualClock clock;
  const Simulator sim(scene);
  auto stats = run_simulation(sim, o, clock);
  EXPECT_TRUE(stats.ok()) << stats.error();
  if (stats.ok()) {
    EXPECT_EQ(stats->frames, 10);
    EXPECT_EQ(stats->cameras, 2u);
  }
  return dir;
}

TEST(Determinism, SameSeedSameBytes) {
  const fs::path a = run_to(short_paper_scene(3), "a");
  const fs::path b = run_to(short_paper_scene(3), "b");
  const fs::path c = run_to(short_paper_scene(4), "c");
  for (const char* f : {"truth.csv", "uwb.csv", "frames.csv", "manifest.txt"}) {
    EXPECT_EQ(slurp(a / f), slurp(b / f)) << f;
    EXPECT_FALSE(slurp(a / f).empty()) << f;
  }
  int masks = 0;
  for (const auto& e : fs::recursive_directory_iterator(a / "masks")) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), a);
    EXPECT_EQ(slurp(e.path()), slurp(b / rel)) << rel;
    ++masks;
  }
  EXPECT_EQ(masks, 20);
  // Another seed: other UWB readings (the walkers follow their lines alike).
  EXPECT_NE(slurp(a / "uwb.csv"), slurp(c / "uwb.csv"));
  EXPECT_EQ(slurp(a / "truth.csv"), slurp(c / "truth.csv"));
}

TEST(Determinism, OutputsReadBackAndShareFrameTimes) {
  const fs::path a = run_to(short_paper_scene(3), "read");
  auto truth = metrics::read_truth_file((a / "truth.csv").string());
  ASSERT_TRUE(truth.ok()) << truth.error();
  ASSERT_EQ(truth->frames.size(), 10u);
  EXPECT_EQ(truth->frames[0].points.size(), 3u);
  EXPECT_EQ(truth->frames[1].time_ns - truth->frames[0].time_ns, 40 * kNsPerMs);
  EXPECT_EQ(truth->frames[0].time_ns, kDefaultStartTimeNs);
  auto uwb = metrics::read_uwb_file((a / "uwb.csv").string());
  ASSERT_TRUE(uwb.ok()) << uwb.error();
  EXPECT_GT(uwb->size(), 5u);  // 3 tags x 8/s x 0.4 s, less losses
  for (const auto& r : *uwb) {
    EXPECT_GE(r.time_ns, kDefaultStartTimeNs);
    EXPECT_LT(r.time_ns, kDefaultStartTimeNs + 400 * kNsPerMs);
  }
  const cv::Mat m = cv::imread((a / "masks" / "cam0" / "000005.png").string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(m.empty());
  EXPECT_EQ(m.size(), cv::Size(320, 240));
  double lo = 0, hi = 0;
  cv::minMaxLoc(m, &lo, &hi);
  EXPECT_EQ(lo, 0);
  EXPECT_EQ(hi, 255);
  EXPECT_EQ(cv::countNonZero(m) , cv::countNonZero(m == 255));  // only 0 and 255
  EXPECT_TRUE(fs::exists(a / "video" / "cam0.avi"));
  EXPECT_GT(fs::file_size(a / "video" / "cam0.avi"), 10000u);
}

Scene hard_scene(std::uint64_t seed, double duration, int cameras = 2) {
  auto scene =
      load_scenario(std::string(POMNET_SOURCE_DIR) + "/deploy/scenarios/paper-hard.textproto");
  EXPECT_TRUE(scene.ok()) << scene.error();
  Scene s = std::move(scene).value();
  s.duration_s = duration;
  s.seed = seed;
  s.cameras.erase(s.cameras.begin() + cameras, s.cameras.end());
  while (s.room.cameras_size() > cameras) s.room.mutable_cameras()->RemoveLast();
  return s;
}

// Lights switching, shadows, pauses and auto-exposure repeat with the seed,
// whatever order the frames are rendered in.
TEST(Determinism, HardScenarioSameSeedSameFrames) {
  const Simulator a(hard_scene(3, 25, 1)), b(hard_scene(3, 25, 1)), c(hard_scene(4, 25, 1));
  // Around the lights going on at t = 20 s (frame 500), bob standing still;
  // b renders them in the reverse order (the relit room is cached per level).
  const std::vector<int> frames = {560, 0, 499, 505, 100, 502};
  std::map<int, cv::Mat> colour_a, colour_b, mask_a, mask_b;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const int fa = frames[i], fb = frames[frames.size() - 1 - i];
    a.render_colour(fa, 0, a.parts(fa), colour_a[fa]);
    a.render_mask(fa, 0, a.parts(fa), mask_a[fa]);
    b.render_colour(fb, 0, b.parts(fb), colour_b[fb]);
    b.render_mask(fb, 0, b.parts(fb), mask_b[fb]);
  }
  for (int f : frames) {
    EXPECT_EQ(cv::norm(colour_a[f], colour_b[f], cv::NORM_INF), 0) << "frame " << f;
    EXPECT_EQ(cv::norm(mask_a[f], mask_b[f], cv::NORM_INF), 0) << "frame " << f;
    EXPECT_EQ(a.exposure_gain(f, 0), b.exposure_gain(f, 0));
    cv::Mat other;
    c.render_colour(f, 0, c.parts(f), other);
    EXPECT_GT(cv::norm(colour_a[f], other, cv::NORM_INF), 0) << "another seed, other noise";
  }
  // The same walkers (stops included) whatever the seed.
  for (int f : frames) {
    const auto ta = a.truth(f), tc = c.truth(f);
    ASSERT_EQ(ta.points.size(), tc.points.size());
    for (std::size_t i = 0; i < ta.points.size(); ++i) {
      EXPECT_EQ(ta.points[i].pos.x, tc.points[i].pos.x);
      EXPECT_EQ(ta.points[i].pos.y, tc.points[i].pos.y);
    }
  }
}

TEST(Determinism, HardScenarioOutputsRepeat) {
  const fs::path a = run_to(hard_scene(3, 0.4), "hard-a");
  const fs::path b = run_to(hard_scene(3, 0.4), "hard-b");
  for (const char* f : {"truth.csv", "uwb.csv", "frames.csv", "manifest.txt"}) {
    EXPECT_EQ(slurp(a / f), slurp(b / f)) << f;
  }
  for (const auto& e : fs::recursive_directory_iterator(a / "masks")) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), a);
    EXPECT_EQ(slurp(e.path()), slurp(b / rel)) << rel;
  }
}

}  // namespace
}  // namespace pomnet::sim
