// The pure parts of pomnet replay, driven by a manual clock: --start/--end
// time specs, the playback clock (rate, pause, resume, steps, loop
// restarts), the lateness histogram, the progress line; and the shared
// option parser of record and replay.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "pomnet/record/playback.hpp"

namespace pomnet::record {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kS = 1'000'000'000;

TEST(TimeSpec, OffsetsWithUnits) {
  EXPECT_EQ(parse_time_spec("12.5")->ns, 12'500 * kMs);
  EXPECT_EQ(parse_time_spec("12.5s")->ns, 12'500 * kMs);
  EXPECT_EQ(parse_time_spec("250ms")->ns, 250 * kMs);
  EXPECT_EQ(parse_time_spec("2m")->ns, 120 * kS);
  EXPECT_EQ(parse_time_spec("1h")->ns, 3600 * kS);
  EXPECT_EQ(parse_time_spec("0")->kind, TimeSpec::Kind::kOffset);
  EXPECT_FALSE(parse_time_spec("-3").ok());
  EXPECT_FALSE(parse_time_spec("abc").ok());
  auto bad_unit = parse_time_spec("3days");
  ASSERT_FALSE(bad_unit.ok());
  EXPECT_NE(bad_unit.error().find("unit"), std::string::npos);
}

TEST(TimeSpec, UtcIso8601) {
  auto t = parse_time_spec("2026-12-13T10:00:00Z");
  ASSERT_TRUE(t.ok()) << t.error();
  EXPECT_EQ(t->kind, TimeSpec::Kind::kUtc);
  EXPECT_EQ(t->ns, 1'797'156'000LL * kS);  // date -u -d 2026-12-13T10:00:00Z +%s
  auto frac = parse_time_spec("2026-12-13T10:00:00.25Z");
  ASSERT_TRUE(frac.ok());
  EXPECT_EQ(frac->ns, t->ns + 250 * kMs);
  auto zoned = parse_time_spec("2026-12-13T11:00:00+01:00");
  ASSERT_TRUE(zoned.ok()) << zoned.error();
  EXPECT_EQ(zoned->ns, t->ns);
  auto no_zone = parse_time_spec("2026-12-13T10:00:00");
  ASSERT_FALSE(no_zone.ok());
  EXPECT_NE(no_zone.error().find("zone"), std::string::npos);
  EXPECT_FALSE(parse_time_spec("2026-13-13T10:00:00Z").ok());
  EXPECT_FALSE(parse_time_spec("2026-12-13T10:00Z").ok());
}

TEST(TimeSpec, ResolvesAgainstTheFirstMessage) {
  const std::uint64_t first = 1'797'155'990ULL * kS;
  EXPECT_EQ(parse_time_spec("12.5s")->resolve(first), first + 12'500 * kMs);
  EXPECT_EQ(parse_time_spec("2026-12-13T10:00:00Z")->resolve(first), first + 10 * kS);
}

TEST(PlaybackClock, RateScalesDeadlines) {
  PlaybackClock c(2.0, false, 1000 * kS);
  EXPECT_EQ(*c.deadline(0, 1000 * kS), 1000 * kS);
  EXPECT_EQ(*c.deadline(4 * kS, 1000 * kS), 1002 * kS);
  EXPECT_EQ(c.position(1001 * kS), 2 * kS);
}

TEST(PlaybackClock, PauseHoldsAndResumeContinuesWithoutABurst) {
  PlaybackClock c(1.0, false, 0);
  c.played(1 * kS, 1 * kS);
  c.pause(1500 * kMs);  // 1.5 s into the recording
  EXPECT_TRUE(c.paused());
  EXPECT_FALSE(c.deadline(2 * kS, 5 * kS).has_value());
  EXPECT_EQ(c.position(9 * kS), 1500 * kMs);
  c.resume(10 * kS);  // ten seconds later
  // The message at 2 s is due 0.5 s after resuming, not at once.
  EXPECT_EQ(*c.deadline(2 * kS, 10 * kS), 10500 * kMs);
  EXPECT_EQ(c.position(10 * kS), 1500 * kMs);
}

TEST(PlaybackClock, StartPausedThenStepOneMessageAtATime) {
  PlaybackClock c(1.0, true, 0);
  EXPECT_FALSE(c.deadline(0, 0).has_value());
  c.step(5 * kS);
  EXPECT_TRUE(c.step_pending());
  EXPECT_EQ(*c.deadline(3 * kS, 5 * kS), 5 * kS);  // the next message goes now
  c.played(3 * kS, 5 * kS);
  EXPECT_FALSE(c.step_pending());
  EXPECT_TRUE(c.paused());
  EXPECT_FALSE(c.deadline(4 * kS, 6 * kS).has_value());  // one step, one message
  EXPECT_EQ(c.position(99 * kS), 3 * kS);
  c.resume(20 * kS);  // from the stepped message on, at the recorded pace
  EXPECT_EQ(*c.deadline(4 * kS, 20 * kS), 21 * kS);
}

TEST(PlaybackClock, StepWhilePlayingPauses) {
  PlaybackClock c(1.0, false, 0);
  c.step(2 * kS);
  EXPECT_TRUE(c.paused());
  EXPECT_FALSE(c.step_pending());
  c.toggle(3 * kS);
  EXPECT_FALSE(c.paused());
}

TEST(PlaybackClock, RestartBeginsTheLoopAgain) {
  PlaybackClock c(1.0, false, 0);
  c.played(9 * kS, 9 * kS);
  c.restart(10 * kS);
  EXPECT_EQ(*c.deadline(0, 10 * kS), 10 * kS);
  EXPECT_EQ(*c.deadline(1 * kS, 10 * kS), 11 * kS);
}

TEST(LatencyHistogram, Percentiles) {
  LatencyHistogram h;
  for (int i = 0; i < 99; ++i) h.add(0.1);
  h.add(5.0);
  EXPECT_EQ(h.count(), 100u);
  EXPECT_NEAR(h.percentile(0.5), 0.11, 0.011);
  EXPECT_NEAR(h.percentile(0.99), 0.11, 0.011);
  EXPECT_NEAR(h.percentile(1.0), 5.0, 0.011);
  EXPECT_DOUBLE_EQ(h.max(), 5.0);
  h.add(5000);  // beyond the bins: counted, max kept
  EXPECT_DOUBLE_EQ(h.percentile(1.0), 5000);
}

TEST(ProgressLine, ShowsTimePercentRateAndPause) {
  const auto line = progress_line(15, 60, 2, 123, true, 10);
  EXPECT_NE(line.find("[###......."), std::string::npos) << line;
  EXPECT_NE(line.find("15.00 / 60.00 s"), std::string::npos) << line;
  EXPECT_NE(line.find("25.0 %"), std::string::npos) << line;
  EXPECT_NE(line.find("2.00x"), std::string::npos) << line;
  EXPECT_NE(line.find("PAUSED"), std::string::npos) << line;
}

}  // namespace
}  // namespace pomnet::record
