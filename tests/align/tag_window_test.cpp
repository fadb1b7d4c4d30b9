#include "pomnet/tag_window.hpp"

#include <gtest/gtest.h>

namespace pomnet::align {
namespace {

constexpr TimeNs ms(double v) { return static_cast<TimeNs>(v * 1e6); }

TagReading reading(const std::string& tag, TimeNs t, double x) {
  TagReading r;
  r.tag = tag;
  r.time_ns = t;
  r.x = x;
  r.sigma = 0.2;
  return r;
}

TEST(TagWindow, PicksTheNearestReadingPerTag) {
  TagWindow w(ms(500));
  w.add(reading("a", ms(1000), 1.0));
  w.add(reading("a", ms(1200), 2.0));
  w.add(reading("a", ms(1100), 1.5));  // out of order insertion
  w.add(reading("b", ms(900), 7.0));
  const auto near = w.nearest(ms(1160));
  ASSERT_EQ(near.size(), 2u);
  EXPECT_EQ(near[0].tag, "a");
  EXPECT_DOUBLE_EQ(near[0].x, 2.0);  // 1200 is 40 ms away, 1100 is 60 ms
  EXPECT_EQ(near[1].tag, "b");
  EXPECT_DOUBLE_EQ(near[1].x, 7.0);  // 260 ms away, inside the window
}

TEST(TagWindow, StaleReadingsAreNotUsed) {
  TagWindow w(ms(500));
  w.add(reading("a", ms(1000), 1.0));
  EXPECT_EQ(w.nearest(ms(1500)).size(), 1u);  // exactly at the window edge
  EXPECT_TRUE(w.nearest(ms(1501)).empty());
  EXPECT_TRUE(w.nearest(ms(499)).empty());  // too far ahead as well
}

TEST(TagWindow, PruneForgetsOldReadings) {
  TagWindow w(ms(500), ms(2000));
  w.add(reading("a", ms(1000), 1.0));
  w.add(reading("a", ms(4000), 2.0));
  w.add(reading("b", ms(1500), 3.0));
  w.prune(ms(5000));
  EXPECT_EQ(w.size(), 1u);
  const auto near = w.nearest(ms(4000));
  ASSERT_EQ(near.size(), 1u);
  EXPECT_EQ(near[0].tag, "a");
}

}  // namespace
}  // namespace pomnet::align
