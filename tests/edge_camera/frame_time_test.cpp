#include "pomnet/edge_camera/frame_time.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace pomnet::edge_camera {
namespace {

constexpr TimeNs ms(double v) { return static_cast<TimeNs>(v * 1e6); }

TEST(FrameTime, DeviceBufferTimesAreConvertedToUtc) {
  // The buffer was filled 12 ms before now on the monotonic clock.
  const TimeNs mono_now = ms(5'000'000), utc_now = ms(1'766'000'000'000);
  const auto t = monotonic_ms_to_utc(5'000'000 - 12, mono_now, utc_now);
  ASSERT_TRUE(t);
  EXPECT_EQ(*t, utc_now - ms(12));
}

TEST(FrameTime, ImplausibleDeviceTimesFallBackToTheHost) {
  const TimeNs mono_now = ms(5'000'000), utc_now = ms(1'766'000'000'000);
  EXPECT_FALSE(monotonic_ms_to_utc(0, mono_now, utc_now)) << "a driver that does not stamp";
  EXPECT_FALSE(monotonic_ms_to_utc(std::nan(""), mono_now, utc_now));
  EXPECT_FALSE(monotonic_ms_to_utc(5'000'100, mono_now, utc_now)) << "in the future";
  EXPECT_FALSE(monotonic_ms_to_utc(1'766'000'000'000.0, mono_now, utc_now)) << "another clock (realtime)";
}

TEST(FrameTime, StreamTimesKeepTheCamerasSpacingWhateverTheNetworkDelay) {
  // A 25 fps stream whose frames arrive 20..80 ms after capture: capture
  // times follow the stream's 40 ms spacing, offset by the fastest delivery.
  StreamTimeMapper mapper;
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> delay_ms(20, 80);
  const TimeNs t0 = ms(1'766'000'000'000);
  TimeNs last = 0;
  int fast_seen = 0;
  for (int f = 0; f < 200; ++f) {
    const int d = f == 10 ? 20 : delay_ms(rng);
    fast_seen += d == 20;
    const TimeNs captured = t0 + f * ms(40);
    const TimeNs mapped = mapper.map(1000.0 + 40.0 * f, captured + ms(d));
    if (f > 10) {
      EXPECT_EQ(mapped - last, ms(40)) << "frame " << f;
      EXPECT_EQ(mapped, captured + ms(20)) << "frame " << f;
    }
    last = mapped;
  }
  EXPECT_GT(fast_seen, 0);
}

TEST(FrameTime, AStreamThatRestartsStartsTheMappingOver) {
  StreamTimeMapper mapper;
  const TimeNs t0 = ms(1'000'000);
  for (int f = 0; f < 5; ++f) mapper.map(40.0 * f, t0 + f * ms(40) + ms(30));
  EXPECT_EQ(mapper.map(0.0, t0 + ms(500)), t0 + ms(500)) << "the host clock for the restart frame";
  EXPECT_EQ(mapper.map(40.0, t0 + ms(545)), t0 + ms(540)) << "then mapped from the new start";
  EXPECT_EQ(mapper.map(std::nan(""), t0 + ms(600)), t0 + ms(600));
}

}  // namespace
}  // namespace pomnet::edge_camera
