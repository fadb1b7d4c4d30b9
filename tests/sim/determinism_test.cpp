#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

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

}  // namespace
}  // namespace pomnet::sim
