#include "pomnet/clock_watch.hpp"

#include <gtest/gtest.h>

#include <random>

namespace pomnet::align {
namespace {

constexpr TimeNs ms(double v) { return static_cast<TimeNs>(v * 1e6); }

// Four cameras at 25 fps for `seconds`; cam2's clock runs `skew` ahead of the
// others; every delay is 5 ms plus up to `jitter` of queueing.
void feed(ClockWatch& w, double seconds, TimeNs skew, TimeNs jitter, std::vector<TimeNs>* cam2_used = nullptr) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<TimeNs> queueing(0, jitter);
  for (int f = 0; f < static_cast<int>(seconds * 25); ++f) {
    const TimeNs t = ms(1000) + f * ms(40);
    for (std::size_t c = 0; c < 4; ++c) {
      const TimeNs stamped = t + (c == 2 ? skew : 0);
      const TimeNs used = w.observe(c, stamped, t + ms(5) + queueing(rng));
      if (c == 2 && cam2_used) cam2_used->push_back(used - t);
    }
  }
}

const std::vector<std::string> kCameras{"cam0", "cam1", "cam2", "cam3"};

TEST(ClockWatch, NamesTheCameraThatRunsAheadAndByHowMuch) {
  ClockWatch w(kCameras, {});
  feed(w, 4, ms(250), ms(3));
  const auto& s = w.sources();
  ASSERT_TRUE(s[2].offset_ns);
  EXPECT_NEAR(static_cast<double>(*s[2].offset_ns), static_cast<double>(ms(250)), static_cast<double>(ms(3)));
  EXPECT_TRUE(s[2].out_of_tolerance);
  EXPECT_EQ(w.describe(2), "cam2 runs 0.250 s ahead of the room");
  for (std::size_t c : {0u, 1u, 3u}) {
    EXPECT_FALSE(s[c].out_of_tolerance) << s[c].id;
    EXPECT_EQ(w.describe(c), "");
  }
}

TEST(ClockWatch, ABehindClockAndOneWithoutAFullWindowYet) {
  ClockWatch w(kCameras, {});
  feed(w, 1, ms(-120), ms(2));  // 25 frames: half a window
  EXPECT_FALSE(w.sources()[2].offset_ns) << "no estimate before the window is full";
  feed(w, 3, ms(-120), ms(2));
  EXPECT_EQ(w.describe(2), "cam2 runs 0.120 s behind the room");
}

TEST(ClockWatch, QueueingAloneIsNotSkew) {
  // Up to 30 ms of queueing on every camera: the minimum ignores it.
  ClockWatch w(kCameras, {});
  feed(w, 4, 0, ms(30));
  for (const auto& s : w.sources()) EXPECT_FALSE(s.out_of_tolerance) << s.id << " " << *s.offset_ns;
}

TEST(ClockWatch, CorrectionShiftsTheSkewedCameraBackOntoTheRoom) {
  ClockWatch w(kCameras, {.correction = ClockCorrection::estimate});
  std::vector<TimeNs> used;
  feed(w, 4, ms(250), ms(3), &used);
  EXPECT_EQ(used.front(), ms(250)) << "nothing is corrected before the estimate";
  EXPECT_LT(std::llabs(used.back()), ms(4)) << "corrected onto the room's time";
  EXPECT_FALSE(w.sources()[2].correction_refused);
}

TEST(ClockWatch, CorrectionIsRefusedWhenArrivalsAreTooJittery) {
  ClockWatch w(kCameras, {.correction = ClockCorrection::estimate});
  std::vector<TimeNs> used;
  feed(w, 4, ms(250), ms(60), &used);
  EXPECT_TRUE(w.sources()[2].correction_refused);
  EXPECT_EQ(used.back(), ms(250)) << "a refused correction changes nothing";
  EXPECT_TRUE(w.sources()[2].out_of_tolerance) << "still reported";
}

TEST(ClockWatch, OtherSourcesAreJudgedAgainstTheCameras) {
  ClockWatch w(kCameras, {});
  const std::size_t uwb = w.add_source("uwb");
  for (int f = 0; f < 100; ++f) {
    const TimeNs t = ms(1000) + f * ms(40);
    for (std::size_t c = 0; c < 4; ++c) w.observe(c, t, t + ms(5));
    w.observe(uwb, t + ms(80), t + ms(6));
  }
  EXPECT_EQ(w.describe(uwb), "uwb runs 0.079 s ahead of the room");
}

}  // namespace
}  // namespace pomnet::align
