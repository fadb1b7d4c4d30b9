#include "pomnet/frame_aligner.hpp"

#include <gtest/gtest.h>

#include <string>

namespace pomnet::align {
namespace {

constexpr TimeNs ms(double v) { return static_cast<TimeNs>(v * 1e6); }

AlignerOptions three_cameras() {
  AlignerOptions o;
  o.cameras = {"c0", "c1", "c2"};
  o.tolerance_ns = ms(20);
  o.deadline_ns = ms(100);
  return o;
}

using Aligner = FrameAligner<int>;  // the frame payload: its frame number

TEST(FrameAligner, CompleteSetLeavesAtOnce) {
  Aligner a(three_cameras());
  EXPECT_EQ(a.offer("c0", ms(1000), ms(1001), 1), Admission::accepted);
  EXPECT_EQ(a.offer("c1", ms(1003), ms(1004), 2), Admission::accepted);
  EXPECT_TRUE(a.poll(ms(1005)).empty());
  EXPECT_EQ(a.offer("c2", ms(998), ms(1006), 3), Admission::accepted);
  const auto sets = a.poll(ms(1006));
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_TRUE(sets[0].complete());
  EXPECT_EQ(sets[0].time_ns, ms(1000.333333));  // the mean of 1000, 1003, 998
  EXPECT_EQ(sets[0].latest_capture_ns, ms(1003));
  EXPECT_EQ(*sets[0].frames[0], 1);
  EXPECT_EQ(*sets[0].frames[1], 2);
  EXPECT_EQ(*sets[0].frames[2], 3);
  EXPECT_EQ(a.pending(), 0u);
}

TEST(FrameAligner, MissingCameraWaitsForTheDeadline) {
  Aligner a(three_cameras());
  a.offer("c0", ms(1000), ms(1001), 1);
  a.offer("c1", ms(1000), ms(1002), 2);
  ASSERT_TRUE(a.next_deadline());
  EXPECT_EQ(*a.next_deadline(), ms(1101));
  EXPECT_TRUE(a.poll(ms(1100)).empty());
  const auto sets = a.poll(ms(1101));
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_EQ(sets[0].present(), 2u);
  EXPECT_FALSE(sets[0].frames[2].has_value());
}

TEST(FrameAligner, LateFrameOfALeftSetIsDropped) {
  Aligner a(three_cameras());
  a.offer("c0", ms(1000), ms(1001), 1);
  a.offer("c1", ms(1000), ms(1001), 2);
  ASSERT_EQ(a.poll(ms(1200)).size(), 1u);
  EXPECT_EQ(a.offer("c2", ms(1005), ms(1201), 3), Admission::late);
  // Its next frame is in time for the next set.
  EXPECT_EQ(a.offer("c2", ms(1040), ms(1202), 4), Admission::accepted);
}

TEST(FrameAligner, DuplicateAndOutOfOrderAreDropped) {
  Aligner a(three_cameras());
  EXPECT_EQ(a.offer("c0", ms(1040), ms(1041), 1), Admission::accepted);
  EXPECT_EQ(a.offer("c0", ms(1040), ms(1042), 1), Admission::duplicate);
  EXPECT_EQ(a.offer("c0", ms(1000), ms(1043), 0), Admission::out_of_order);
  EXPECT_EQ(a.offer("cX", ms(1040), ms(1044), 9), Admission::unknown_camera);
}

TEST(FrameAligner, ASecondFrameOfACameraOpensTheNextSet) {
  Aligner a(three_cameras());
  a.offer("c0", ms(1000), ms(1000), 0);
  a.offer("c1", ms(1030), ms(1000), 1);  // spans 30 ms <= 2 x tolerance: joins
  a.offer("c0", ms(1040), ms(1001), 2);  // c0 is taken in the first set
  EXPECT_EQ(a.pending(), 2u);
  const auto sets = a.flush();
  ASSERT_EQ(sets.size(), 2u);
  EXPECT_EQ(*sets[0].frames[0], 0);
  EXPECT_EQ(*sets[0].frames[1], 1);
  EXPECT_EQ(*sets[1].frames[0], 2);
}

TEST(FrameAligner, SkewWithinToleranceIsAbsorbed) {
  Aligner a(three_cameras());
  // c1's clock runs 15 ms ahead, c2's 12 ms behind, over several frames.
  for (int f = 0; f < 5; ++f) {
    const TimeNs t = ms(1000 + 40 * f);
    a.offer("c0", t, t + ms(2), f);
    a.offer("c1", t + ms(15), t + ms(3), f);
    a.offer("c2", t - ms(12), t + ms(4), f);
  }
  const auto sets = a.poll(ms(1000));
  ASSERT_EQ(sets.size(), 5u);
  for (int f = 0; f < 5; ++f) {
    EXPECT_TRUE(sets[f].complete()) << "set " << f;
    EXPECT_EQ(*sets[f].frames[1], f);
  }
}

TEST(FrameAligner, SkewedCamerasGroupWhateverArrivesFirst) {
  Aligner a(three_cameras());
  // c1 runs 15 ms ahead and c2 12 ms behind: 27 ms apart, more than the
  // tolerance, but both within it of the true time, which c0 brings later.
  EXPECT_EQ(a.offer("c1", ms(1015), ms(1001), 1), Admission::accepted);
  EXPECT_EQ(a.offer("c2", ms(988), ms(1002), 2), Admission::accepted);
  EXPECT_EQ(a.offer("c0", ms(1000), ms(1003), 0), Admission::accepted);
  const auto sets = a.poll(ms(1004));
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_TRUE(sets[0].complete());
}

TEST(FrameAligner, ReorderedArrivalsStillGroupAndLeaveInTimeOrder) {
  Aligner a(three_cameras());
  // Frame 2 of c0 arrives before frame 1 of c1 and c2.
  a.offer("c0", ms(1000), ms(1001), 10);
  a.offer("c0", ms(1040), ms(1002), 11);
  a.offer("c1", ms(1040), ms(1003), 21);  // c1 skipped 1000
  a.offer("c2", ms(1001), ms(1004), 30);
  a.offer("c2", ms(1041), ms(1005), 31);
  const auto sets = a.poll(ms(1006));
  // Set 1000 cannot complete any more (c1 has moved past it); set 1040 is complete.
  ASSERT_EQ(sets.size(), 2u);
  EXPECT_EQ(sets[0].time_ns, ms(1000.5));
  EXPECT_EQ(sets[0].present(), 2u);
  EXPECT_EQ(sets[1].time_ns, ms(1040.333333));
  EXPECT_TRUE(sets[1].complete());
}

TEST(FrameAligner, SilentCameraDoesNotStallTheRoom) {
  Aligner a(three_cameras());
  int emitted = 0;
  for (int f = 0; f < 50; ++f) {
    const TimeNs t = ms(1000 + 40 * f);
    a.offer("c0", t, t + ms(5), f);
    a.offer("c1", t, t + ms(5), f);
    emitted += static_cast<int>(a.poll(t + ms(5)).size());
  }
  // Every set but the last few (still inside their deadline) has left.
  EXPECT_GE(emitted, 47);
  EXPECT_LE(a.pending(), 3u);
}

TEST(FrameAligner, TooManyPendingSetsFlushTheOldest) {
  auto o = three_cameras();
  o.max_pending = 2;
  o.deadline_ns = ms(100000);
  Aligner a(o);
  a.offer("c0", ms(1000), ms(1000), 0);
  a.offer("c1", ms(1100), ms(1000), 1);  // opens a second set
  EXPECT_TRUE(a.poll(ms(1000)).empty());
  a.offer("c2", ms(1200), ms(1000), 2);  // a third: over the limit
  const auto sets = a.poll(ms(1000));
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_EQ(sets[0].time_ns, ms(1000));
}

// Each set leaves with the time it became ready: its last frame's arrival
// when complete, when its missing cameras moved past it, or its deadline.
TEST(FrameAligner, SetsLeaveWithTheTimeTheyBecameReady) {
  Aligner a(three_cameras());
  for (const char* c : {"c0", "c1", "c2"}) a.offer(c, ms(1000), ms(1005), 0);
  a.offer("c0", ms(1100), ms(1103), 1);  // lacks c2 ...
  a.offer("c1", ms(1100), ms(1104), 1);
  a.offer("c2", ms(1170), ms(1180), 2);  // ... which moves past it before its deadline
  auto sets = a.poll(ms(1215));
  ASSERT_EQ(sets.size(), 2u);
  EXPECT_EQ(sets[0].ready_ns, ms(1005));
  EXPECT_EQ(sets[1].ready_ns, ms(1180));
  sets = a.poll(ms(1400));  // c2's set of 1170 alone, past its deadline
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_EQ(sets[0].ready_ns, ms(1280));
}

TEST(FrameAligner, FlushReturnsEverythingInOrder) {
  Aligner a(three_cameras());
  a.offer("c0", ms(1080), ms(1000), 0);
  a.offer("c1", ms(1000), ms(1000), 1);
  const auto sets = a.flush();
  ASSERT_EQ(sets.size(), 2u);
  EXPECT_LT(sets[0].time_ns, sets[1].time_ns);
  EXPECT_EQ(a.offer("c2", ms(1050), ms(1001), 2), Admission::late);
}

}  // namespace
}  // namespace pomnet::align
