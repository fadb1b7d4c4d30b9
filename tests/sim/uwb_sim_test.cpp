#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "pomnet/edge_uwb/core.hpp"
#include "pomnet/sim/uwb_sim.hpp"
#include "sim_test_util.hpp"

namespace pomnet::sim {
namespace {

using testing::scene_from;

const char* kOpenRoom = R"(
  duration: 900 seed: 5
  people { id: "alice" path { x: 1 y: 1 } path { x: 6 y: 1 } path { x: 6 y: 5 } path { x: 1 y: 5 } }
  people { id: "bob" path { x: 2 y: 3.5 } path { x: 5 y: 3.5 } closed: false speed: 0.8 }
)";

TEST(UwbSim, RateNoiseAndDropoutsAsSpecified) {
  const Scene scene = scene_from(kOpenRoom);
  const auto readings = simulate_uwb(scene);
  std::map<std::string, std::vector<const UwbReading*>> by_tag;
  for (const auto& r : readings) by_tag[r.tag].push_back(&r);
  ASSERT_EQ(by_tag.size(), 2u);
  for (const auto& [tag, list] : by_tag) {
    // 8 readings/s less 2 % single losses and the dropouts.
    const double rate = static_cast<double>(list.size()) / scene.duration_s;
    EXPECT_GT(rate, 6.5) << tag;
    EXPECT_LT(rate, 8.0) << tag;
    double sx = 0, sy = 0, mx = 0, my = 0;
    int long_gaps = 0;
    for (std::size_t i = 0; i < list.size(); ++i) {
      const auto& r = *list[i];
      EXPECT_FALSE(r.multipath);  // no metal in this scene
      const double ex = r.rtls.x() - r.truth.x(), ey = r.rtls.y() - r.truth.y();
      mx += ex;
      my += ey;
      sx += ex * ex;
      sy += ey * ey;
      EXPECT_GT(r.sigma, 0);
      if (i > 0 && list[i]->time_ns - list[i - 1]->time_ns > 500 * kNsPerMs) ++long_gaps;
      if (i > 0) {
        EXPECT_GE(list[i]->time_ns, list[i - 1]->time_ns);
      }
    }
    const double n = static_cast<double>(list.size());
    // Per axis: white 0.10 and bias 0.08 -> sqrt(0.0164) = 0.128 m.
    EXPECT_NEAR(std::sqrt(sx / n), 0.128, 0.02) << tag;
    EXPECT_NEAR(std::sqrt(sy / n), 0.128, 0.02) << tag;
    EXPECT_NEAR(mx / n, 0.0, 0.03) << tag;
    EXPECT_NEAR(my / n, 0.0, 0.03) << tag;
    // ~0.006 dropouts per reading over ~7000 readings: dozens of gaps.
    EXPECT_GT(long_gaps, 10) << tag;
    EXPECT_LT(long_gaps, 100) << tag;
  }
}

TEST(UwbSim, ReportedSigmaTracksTheErrorLoosely) {
  const auto readings = simulate_uwb(scene_from(kOpenRoom));
  double se = 0, ss = 0, see = 0, sss = 0, ses = 0;
  for (const auto& r : readings) {
    se += r.error_2d;
    ss += r.sigma;
    see += r.error_2d * r.error_2d;
    sss += r.sigma * r.sigma;
    ses += r.error_2d * r.sigma;
  }
  const double n = static_cast<double>(readings.size());
  const double cov = ses / n - (se / n) * (ss / n);
  const double corr = cov / std::sqrt((see / n - se * se / n / n) * (sss / n - ss * ss / n / n));
  EXPECT_GT(corr, 0.1);
  EXPECT_LT(corr, 0.8);
  EXPECT_NEAR(se / n, 0.16, 0.04);  // mean 2-D error of about 0.15 m
}

TEST(UwbSim, MultipathOutliersBehindMetal) {
  // A tall metal wall between every sensor and the line bob walks.
  const Scene scene = scene_from(R"(
    duration: 600 seed: 9
    furniture { name: "metal wall" center { x: 3.5 y: 2.5 } size_x: 6 size_y: 0.1 z_max: 2.5 metal: true }
    furniture { name: "metal wall 2" center { x: 3.5 y: 4.5 } size_x: 6 size_y: 0.1 z_max: 2.5 metal: true }
    people { id: "bob" path { x: 1.5 y: 3.5 } path { x: 5.5 y: 3.5 } closed: false }
  )");
  const auto readings = simulate_uwb(scene);
  int outliers = 0, episodes = 0;
  for (std::size_t i = 0; i < readings.size(); ++i) {
    const auto& r = readings[i];
    if (!r.multipath) continue;
    if (i == 0 || !readings[i - 1].multipath) ++episodes;
    if (r.error_2d > 0.5) ++outliers;
    EXPECT_LT(r.error_2d, 2.0 + 0.8);
  }
  const double share = static_cast<double>(outliers) / static_cast<double>(readings.size());
  EXPECT_GT(share, 0.1);   // 0.15 per reading to start, 0.3 to end: about a third of the time
  EXPECT_LT(share, 0.6);
  EXPECT_GT(episodes, 50);
}

TEST(UwbSim, DeterministicPerSeed) {
  const auto a = simulate_uwb(scene_from(kOpenRoom));
  const auto b = simulate_uwb(scene_from(kOpenRoom));
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].time_ns, b[i].time_ns);
    EXPECT_EQ(a[i].rtls, b[i].rtls);
  }
  Scene other = scene_from(kOpenRoom);
  other.seed = 6;
  const auto c = simulate_uwb(other);
  EXPECT_TRUE(c.size() != a.size() || c[0].rtls != a[0].rtls);
}

// The simulator's room -> RTLS transform is the inverse of the one edge-uwb
// applies to every reading.
TEST(UwbSim, RtlsTransformIsTheGatewaysInverse) {
  config::Room room = testing::paper_room();
  room.mutable_uwb()->set_yaw_deg(30);
  room.mutable_uwb()->set_scale(1.1);
  room.mutable_uwb()->mutable_translation()->set_x(0.5);
  const auto frame = edge_uwb::RoomFrame::from_room(room);
  ASSERT_TRUE(frame) << frame.error();
  const Eigen::Vector3d p(1.2, 3.4, 1.1);
  const Eigen::Vector3d rtls = room_to_rtls(room, p);
  const auto back = frame->to_room(rtls.x(), rtls.y(), rtls.z());
  EXPECT_NEAR(back[0], p.x(), 1e-12);
  EXPECT_NEAR(back[1], p.y(), 1e-12);
  EXPECT_NEAR(back[2], p.z(), 1e-12);
}

TEST(UwbSim, LocationPacketLayout) {
  UwbReading r;
  r.tag_id = 0x0102030405060708ULL;
  r.time_ns = 0x1122334455667788LL;
  r.rtls = {1.0, -2.0, 0.5};
  r.sigma = 0.5;  // variance 0.25
  const auto p = encode_location_packet(r);
  const std::array<std::uint8_t, 40> expected{
      0xE2, 0x98, 0x02, 0x6B,                          // protocol, message
      0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x07, 0x08,  // tag
      0x00, 0x00, 0x00, 0x01,                          // flags: valid
      0x3F, 0x80, 0x00, 0x00,                          // x = 1.0f
      0xC0, 0x00, 0x00, 0x00,                          // y = -2.0f
      0x3F, 0x00, 0x00, 0x00,                          // z = 0.5f
      0x3E, 0x80, 0x00, 0x00,                          // variance = 0.25f
      0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77, 0x88};  // time
  EXPECT_EQ(p, expected);
}

}  // namespace
}  // namespace pomnet::sim
