#include "pomnet/edge_camera/stats.hpp"

#include <gtest/gtest.h>

namespace pomnet::edge_camera {
namespace {

TEST(Percentile, NearestRank) {
  std::vector<double> v;
  for (int i = 1; i <= 100; ++i) v.push_back(i);
  EXPECT_EQ(percentile(v, 0.5), 50);
  EXPECT_EQ(percentile(v, 0.99), 99);
  EXPECT_EQ(percentile(v, 1.0), 100);
  EXPECT_EQ(percentile({}, 0.5), 0);
  EXPECT_EQ(percentile({7}, 0.99), 7);
}

TEST(RunStats, CountsRatesWindowAndStall) {
  ManualClock clock(10 * kNsPerSecond);
  RunStats stats(clock, kNsPerSecond);
  stats.set_state(SourceState::kRunning);
  for (int i = 0; i < 25; ++i) {
    stats.frame_in();
    if (i < 5) {
      stats.warmup();
    } else {
      stats.processing_time(i < 24 ? 1.0 : 9.0);
      stats.published(100);
    }
    clock.advance(40 * kNsPerMs);
  }
  stats.dropped(kDropCorrupt);
  stats.dropped(kDropCorrupt);
  stats.lighting_change();
  StatsSnapshot s = stats.snapshot(true);
  EXPECT_EQ(s.lighting_changes, 1u);
  EXPECT_EQ(s.frames_in, 25u);
  EXPECT_EQ(s.warmup, 5u);
  EXPECT_EQ(s.published, 20u);
  EXPECT_EQ(s.bytes_published, 2000u);
  EXPECT_EQ(s.dropped.at(std::string(kDropCorrupt)), 2u);
  EXPECT_EQ(s.dropped_total(), 2u);
  EXPECT_NEAR(s.fps_in, 25, 1.01);
  EXPECT_DOUBLE_EQ(s.processing_ms_p50, 1.0);
  EXPECT_DOUBLE_EQ(s.processing_ms_max, 9.0);
  EXPECT_EQ(s.state, SourceState::kRunning);
  // No frame for 3 s: a live source is reported stalled; rates fall to 0.
  clock.advance(3 * kNsPerSecond);
  s = stats.snapshot(true);
  EXPECT_EQ(s.state, SourceState::kStalled);
  EXPECT_EQ(s.fps_in, 0);
  EXPECT_EQ(s.processing_ms_p99, 0);
  EXPECT_EQ(stats.snapshot(false).state, SourceState::kRunning);
  EXPECT_EQ(to_string(SourceState::kEnded), "source-ended");
}

TEST(RunStats, KeepsTheNewestErrors) {
  ManualClock clock;
  RunStats stats(clock);
  for (int i = 0; i < 20; ++i) stats.error("e" + std::to_string(i));
  StatsSnapshot s = stats.snapshot(false);
  ASSERT_EQ(s.errors.size(), 8u);
  EXPECT_EQ(s.errors.back(), "e19");
  EXPECT_EQ(s.errors_total, 20u);
}

}  // namespace
}  // namespace pomnet::edge_camera
