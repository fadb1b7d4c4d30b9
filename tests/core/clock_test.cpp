#include <gtest/gtest.h>

#include "pomnet/clock.hpp"

namespace pomnet {
namespace {

TEST(ManualClock, MovesOnlyWhenTold) {
  ManualClock clock(5 * kNsPerSecond);
  EXPECT_EQ(clock.now_ns(), 5 * kNsPerSecond);
  clock.advance(kNsPerMs);
  EXPECT_EQ(clock.now_ns(), 5 * kNsPerSecond + kNsPerMs);
  clock.sleep_until(7 * kNsPerSecond);
  EXPECT_EQ(clock.now_ns(), 7 * kNsPerSecond);
  clock.sleep_until(6 * kNsPerSecond);  // the past: no change
  EXPECT_EQ(clock.now_ns(), 7 * kNsPerSecond);
}

TEST(SystemClock, IsUtcNanoseconds) {
  const TimeNs now = SystemClock::instance().now_ns();
  EXPECT_GT(now, seconds_to_ns(1.7e9));  // after 2023
  EXPECT_LT(now, seconds_to_ns(4.1e9));  // before 2100
}

}  // namespace
}  // namespace pomnet
