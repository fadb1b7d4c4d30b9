#include "pomnet/fusion/room_fusion.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "pomnet/rle.hpp"
#include "../support/ideal_mask.hpp"

namespace pomnet::fusion {
namespace {

using pomnet::testing::ideal_mask;

constexpr TimeNs ms(double v) { return static_cast<TimeNs>(v * 1e6); }

// tests/data/test-room.textproto: a 4 x 4 m room, 25 cm cells, cameras "a"
// and "b" in opposite corners with 160x120 views, tags 7 (alice), 8 (bob).
config::Room test_room() {
  auto room = config::load_room(POMNET_SOURCE_DIR "/tests/data/test-room.textproto");
  EXPECT_TRUE(room.ok()) << room.error();
  return *room;
}

struct Feeder {
  RoomFusion& fusion;
  std::vector<std::vector<std::uint8_t>> keep;  // RLE bytes outlive the call

  bool send(const std::string& camera, TimeNs t, const std::vector<std::uint8_t>& mask, int w = 160,
            int h = 120, std::uint64_t frame_number = 0) {
    keep.push_back(rle::encode_mask(mask.data(), w, h, w));
    SilhouetteIn s;
    s.camera = camera;
    s.frame_number = frame_number;
    s.capture_ns = t;
    s.width = w;
    s.height = h;
    s.mask = keep.back();
    return fusion.add_silhouette(s, t + ms(2));
  }
};

class RoomFusionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    room_ = test_room();
    auto f = RoomFusion::create(room_, status_);
    ASSERT_TRUE(f.ok()) << f.error();
    fusion_ = std::move(f).value();
  }

  std::vector<SetResult> one_set(const std::vector<Eigen::Vector2d>& people, TimeNs t) {
    Feeder feed{*fusion_, {}};
    EXPECT_TRUE(feed.send("a", t, ideal_mask(room_, 0, people)));
    EXPECT_TRUE(feed.send("b", t + ms(3), ideal_mask(room_, 1, people)));
    return fusion_->poll(t + ms(5));
  }

  config::Room room_;
  dds::StatusRegistry status_;
  std::unique_ptr<RoomFusion> fusion_;
};

TEST_F(RoomFusionTest, FindsOnePersonWhereTheMasksPutHer) {
  const Eigen::Vector2d alice(1.6, 2.4);
  const auto sets = one_set({alice}, ms(1000));
  ASSERT_EQ(sets.size(), 1u);
  const auto& s = sets[0];
  EXPECT_EQ(s.cameras_used, (std::vector<std::string>{"a", "b"}));
  EXPECT_TRUE(s.cameras_missing.empty());
  ASSERT_EQ(s.detections.size(), 1u);
  const auto& d = s.detections[0].detection;
  EXPECT_LT(std::hypot(d.position.x - alice.x(), d.position.y - alice.y()), 0.25);
  EXPECT_GT(d.peak_probability, 0.5);
  EXPECT_TRUE(s.detections[0].tag.empty());  // no UWB reading
  EXPECT_GT(s.iterations, 0);
  EXPECT_GT(s.solve_cpu_ns, 0);  // the solver's cost, for the server's solve_cpu_ms gauges
  EXPECT_EQ(status_.counter_value("sets_solved"), 1u);
}

TEST_F(RoomFusionTest, AFreshTagReadingNamesTheDetection) {
  const Eigen::Vector2d alice(1.6, 2.4), bob(3.1, 0.9);
  ASSERT_TRUE(fusion_->add_uwb({"7", {}, ms(990), 1.7, 2.3, 1.0, 0.2}));
  ASSERT_TRUE(fusion_->add_uwb({"8", {}, ms(1010), 3.0, 1.0, 1.0, 0.2}));
  const auto sets = one_set({alice, bob}, ms(1000));
  ASSERT_EQ(sets.size(), 1u);
  ASSERT_EQ(sets[0].detections.size(), 2u);
  for (const auto& d : sets[0].detections) {
    const bool is_alice = std::hypot(d.detection.position.x - alice.x(), d.detection.position.y - alice.y()) < 0.3;
    EXPECT_EQ(d.tag, is_alice ? "7" : "8");
    EXPECT_EQ(d.person, is_alice ? "alice" : "bob");
  }
  EXPECT_EQ(sets[0].tags_used.size(), 2u);
}

// Alice walks with tag 7 for 2 s at 25 sets/s, bob without a tag: two
// confirmed tracks, alice's wearing tag 7 (and named), each one id throughout.
TEST_F(RoomFusionTest, TracksFollowPeopleAndBindTheirTag) {
  std::set<std::uint64_t> alice_ids, bob_ids;
  SetResult last;
  for (int i = 0; i < 50; ++i) {
    const TimeNs t = ms(1000 + 40 * i);
    const Eigen::Vector2d alice(1.0 + 0.02 * i, 2.4), bob(3.1, 0.9 + 0.01 * i);
    if (i % 3 == 0) {
      ASSERT_TRUE(fusion_->add_uwb({"7", {}, t - ms(5), alice.x() + 0.05, alice.y() - 0.05, 1.0, 0.15}));
    }
    auto sets = one_set({alice, bob}, t);
    ASSERT_EQ(sets.size(), 1u);
    last = sets[0];
    if (i < 10) continue;  // births need 3 of 5 sets
    for (const auto& t_out : last.tracks) {
      if (t_out.track.state != track::TrackState::confirmed) continue;
      const bool near_alice = std::hypot(t_out.track.x - alice.x(), t_out.track.y - alice.y()) < 0.3;
      (near_alice ? alice_ids : bob_ids).insert(t_out.track.id);
    }
  }
  EXPECT_EQ(alice_ids.size(), 1u);
  EXPECT_EQ(bob_ids.size(), 1u);
  ASSERT_EQ(last.tracks.size(), 2u);
  for (const auto& t_out : last.tracks) {
    EXPECT_EQ(t_out.track.state, track::TrackState::confirmed);
    if (alice_ids.count(t_out.track.id)) {
      EXPECT_EQ(t_out.track.tag, "7");
      EXPECT_EQ(t_out.person, "alice");
      EXPECT_GT(t_out.track.tag_confidence, 0.5);
      EXPECT_NEAR(t_out.track.vx, 0.5, 0.2) << "alice walks 0.5 m/s along x";
    } else {
      EXPECT_TRUE(t_out.track.tag.empty());
    }
  }
}

// A flood of readings between two sets: the tracker takes 4,096, the rest
// are counted, never silently lost.
TEST_F(RoomFusionTest, ReadingsBeyondTheTrackersBoundAreCounted) {
  for (int i = 0; i < 4100; ++i) ASSERT_TRUE(fusion_->add_uwb({"7", {}, ms(990), 1.6, 2.4, 1.0, 0.2}));
  EXPECT_EQ(status_.counter_value("dropped_tracker_readings"), 4u);
  const auto sets = one_set({{1.6, 2.4}}, ms(1000));
  ASSERT_EQ(sets.size(), 1u);
  ASSERT_TRUE(fusion_->add_uwb({"7", {}, ms(1030), 1.6, 2.4, 1.0, 0.2}));
  EXPECT_EQ(status_.counter_value("dropped_tracker_readings"), 4u) << "the bound is per set";
}

TEST_F(RoomFusionTest, AStaleTagReadingIsNotUsed) {
  ASSERT_TRUE(fusion_->add_uwb({"7", {}, ms(100), 1.6, 2.4, 1.0, 0.2}));  // 0.9 s old
  const auto sets = one_set({{1.6, 2.4}}, ms(1000));
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_TRUE(sets[0].tags_used.empty());
  ASSERT_EQ(sets[0].detections.size(), 1u);
  EXPECT_TRUE(sets[0].detections[0].tag.empty());
}

TEST_F(RoomFusionTest, AMissingCameraIsSolvedAtTheDeadlineAndSaid) {
  Feeder feed{*fusion_, {}};
  ASSERT_TRUE(feed.send("a", ms(1000), ideal_mask(room_, 0, {{1.6, 2.4}})));
  EXPECT_TRUE(fusion_->poll(ms(1050)).empty());
  const auto sets = fusion_->poll(ms(1103));
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_EQ(sets[0].cameras_used, (std::vector<std::string>{"a"}));
  EXPECT_EQ(sets[0].cameras_missing, (std::vector<std::string>{"b"}));
  EXPECT_EQ(status_.counter_value("sets_incomplete"), 1u);
}

TEST_F(RoomFusionTest, BadSilhouettesAreDroppedAndCounted) {
  Feeder feed{*fusion_, {}};
  const auto empty = std::vector<std::uint8_t>(160 * 120, 0);
  EXPECT_FALSE(feed.send("nope", ms(1000), empty));
  EXPECT_EQ(status_.counter_value("dropped_unknown_camera"), 1u);

  EXPECT_FALSE(feed.send("a", ms(1000), std::vector<std::uint8_t>(100 * 100, 0), 100, 100));
  EXPECT_EQ(status_.counter_value("dropped_wrong_size"), 1u);

  SilhouetteIn corrupt;
  corrupt.camera = "a";
  corrupt.capture_ns = ms(1000);
  corrupt.width = 160;
  corrupt.height = 120;
  const std::vector<std::uint8_t> garbage{0x00, 0xff, 0xff};  // truncated varint
  corrupt.mask = garbage;
  EXPECT_FALSE(fusion_->add_silhouette(corrupt, ms(1001)));
  EXPECT_EQ(status_.counter_value("dropped_decode_error"), 1u);

  EXPECT_TRUE(feed.send("a", ms(1000), empty));
  EXPECT_FALSE(feed.send("a", ms(1000), empty));
  EXPECT_EQ(status_.counter_value("dropped_duplicate"), 1u);

  // Full-resolution masks are accepted and resampled to the view.
  EXPECT_TRUE(feed.send("b", ms(1000), std::vector<std::uint8_t>(320 * 240, 0), 320, 240));
  EXPECT_EQ(fusion_->poll(ms(1001)).size(), 1u);
  EXPECT_FALSE(feed.send("b", ms(1001), empty));
  EXPECT_EQ(status_.counter_value("dropped_late"), 1u);
}

TEST_F(RoomFusionTest, FramesThatNeverCameAreCounted) {
  Feeder feed{*fusion_, {}};
  const auto empty = ideal_mask(room_, 0, {});
  EXPECT_TRUE(feed.send("a", ms(1000), empty, 160, 120, 10));
  EXPECT_TRUE(feed.send("a", ms(1040), empty, 160, 120, 11));
  EXPECT_TRUE(feed.send("a", ms(1160), empty, 160, 120, 14));  // 12 and 13 lost
  EXPECT_EQ(status_.counter_value("frames_missing"), 2u);
  EXPECT_TRUE(feed.send("b", ms(1160), empty, 160, 120, 3));   // cameras count apart
  EXPECT_TRUE(feed.send("a", ms(1200), empty, 160, 120, 0));   // the edge restarted
  EXPECT_TRUE(feed.send("a", ms(1240), empty, 160, 120, 1));
  EXPECT_EQ(status_.counter_value("frames_missing"), 2u);
}

TEST_F(RoomFusionTest, UwbOutsideTheRoomOrInvalidIsNotUsed) {
  EXPECT_FALSE(fusion_->add_uwb({"7", {}, ms(1000), 9.0, 1.0, 1.0, 0.2}));
  EXPECT_FALSE(fusion_->add_uwb({"7", {}, ms(1000), std::nan(""), 1.0, 1.0, 0.2}));
  EXPECT_FALSE(fusion_->add_uwb({"7", {}, ms(1000), 1.0, 1.0, 1.0, 0.0}));
  EXPECT_EQ(status_.counter_value("dropped_uwb_outside_room"), 1u);
  EXPECT_EQ(status_.counter_value("dropped_uwb_invalid"), 2u);
  EXPECT_TRUE(fusion_->add_uwb({"7", {}, ms(1000), 4.3, -0.3, 1.0, 0.2}));  // inside the margin
}

// Sets that waited longer than max_wait for a caller that was busy are
// skipped, but never the newest.
TEST_F(RoomFusionTest, ABehindCallerSkipsTheSetsThatWaitedTooLong) {
  Feeder feed{*fusion_, {}};
  for (int f = 0; f < 3; ++f) {  // ready at 1002, 1042, 1082
    feed.send("a", ms(1000 + 40 * f), ideal_mask(room_, 0, {{1.6, 2.4}}));
    feed.send("b", ms(1000 + 40 * f), ideal_mask(room_, 1, {{1.6, 2.4}}));
  }
  const auto sets = fusion_->poll(ms(1100), ms(40));  // waited 98, 58 and 18 ms
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_EQ(sets[0].set_time_ns, ms(1080));
  EXPECT_EQ(status_.counter_value("sets_skipped_behind"), 2u);
}

// Sets that arrive late together (a stalled network, not a busy solver)
// have not waited: all of them are solved.
TEST_F(RoomFusionTest, SetsArrivingTogetherLateAreAllSolved) {
  std::vector<std::vector<std::uint8_t>> keep;
  auto send = [&](const std::string& camera, TimeNs capture, TimeNs arrival, const std::vector<std::uint8_t>& mask) {
    keep.push_back(rle::encode_mask(mask.data(), 160, 120, 160));
    SilhouetteIn s;
    s.camera = camera;
    s.capture_ns = capture;
    s.width = 160;
    s.height = 120;
    s.mask = keep.back();
    return fusion_->add_silhouette(s, arrival);
  };
  for (int f = 0; f < 3; ++f) {  // captured 1000, 1040, 1080; all arrive at 1150
    ASSERT_TRUE(send("a", ms(1000 + 40 * f), ms(1150), ideal_mask(room_, 0, {{1.6, 2.4}})));
    ASSERT_TRUE(send("b", ms(1000 + 40 * f), ms(1150), ideal_mask(room_, 1, {{1.6, 2.4}})));
  }
  const auto sets = fusion_->poll(ms(1152), ms(40));
  ASSERT_EQ(sets.size(), 3u);
  EXPECT_EQ(sets[0].set_time_ns, ms(1000));
  EXPECT_EQ(status_.counter_value("sets_skipped_behind"), 0u);
}

// Camera b's box runs 250 ms ahead: its frames claim captures 250 ms after
// they happened. The room names it and counts its frames; with the
// correction on, its frames join a's sets again once the offset is learnt.
class SkewedCameraTest : public RoomFusionTest {
 protected:
  std::vector<SetResult> run(dds::StatusRegistry& status, align::ClockCorrection correction, RoomFusion** out) {
    FusionOptions options;
    options.clock.correction = correction;
    auto f = RoomFusion::create(room_, status, options);
    EXPECT_TRUE(f.ok()) << f.error();
    owned_ = std::move(f).value();
    *out = owned_.get();
    std::vector<SetResult> sets;
    std::vector<std::vector<std::uint8_t>> keep;
    for (int i = 0; i < 100; ++i) {
      const TimeNs t = ms(1000 + 40 * i);
      for (int c = 0; c < 2; ++c) {
        keep.push_back(rle::encode_mask(ideal_mask(room_, c, {{1.6, 2.4}}).data(), 160, 120, 160));
        SilhouetteIn s;
        s.camera = c == 0 ? "a" : "b";
        s.frame_number = static_cast<std::uint64_t>(i);
        s.capture_ns = t + (c == 1 ? ms(250) : 0);
        s.width = 160;
        s.height = 120;
        s.mask = keep.back();
        owned_->add_silhouette(s, t + ms(2));
      }
      for (auto& set : owned_->poll(t + ms(5))) sets.push_back(std::move(set));
    }
    return sets;
  }
  std::unique_ptr<RoomFusion> owned_;
};

TEST_F(SkewedCameraTest, TheRoomNamesTheCameraAndCountsItsFrames) {
  dds::StatusRegistry status;
  RoomFusion* fusion = nullptr;
  const auto sets = run(status, align::ClockCorrection::off, &fusion);
  EXPECT_EQ(fusion->clock_problems(), "b runs 0.250 s ahead of the room");
  EXPECT_EQ(status.counter_value("frames_clock_out_of_tolerance"), 51u) << "b's frames from the full window on";
  EXPECT_NEAR(status.gauge_value("clock_offset_ms.b"), 250.0, 1.5);
  EXPECT_NEAR(status.gauge_value("clock_offset_ms.a"), 0.0, 1.5);
  const auto snap = status.snapshot();
  bool named = false;
  for (const auto& e : snap.errors) named |= e == "room 'test-room': b runs 0.250 s ahead of the room";
  EXPECT_TRUE(named);
  for (std::size_t i = sets.size() - 10; i < sets.size(); ++i)
    EXPECT_NE(sets[i].cameras_used.size(), 2u) << "b's frames never meet a's without the correction";
}

TEST_F(SkewedCameraTest, WithTheCorrectionItsFramesJoinTheRoomAgain) {
  dds::StatusRegistry status;
  RoomFusion* fusion = nullptr;
  const auto sets = run(status, align::ClockCorrection::estimate, &fusion);
  EXPECT_EQ(fusion->clock_problems(), "") << "corrected";
  EXPECT_NEAR(status.gauge_value("clock_correction_ms.b"), 250.0, 1.5);
  ASSERT_GT(sets.size(), 30u);
  for (std::size_t i = sets.size() - 30; i < sets.size(); ++i) {
    EXPECT_EQ(sets[i].cameras_used, (std::vector<std::string>{"a", "b"})) << "set " << i;
    ASSERT_EQ(sets[i].detections.size(), 1u);
  }
}

TEST(RoomTracking, DefaultsAreTheTrackersAndBadValuesNameTheField) {
  const auto room = test_room();
  const track::TrackerParams from_room = tracker_params(room.tracking()), defaults;
  EXPECT_EQ(from_room.accel_noise, defaults.accel_noise);
  EXPECT_EQ(from_room.detection_sigma_m, defaults.detection_sigma_m);
  EXPECT_EQ(from_room.gate_chi2, defaults.gate_chi2);
  EXPECT_EQ(from_room.gate_max_m, defaults.gate_max_m);
  EXPECT_EQ(from_room.confirm_hits, defaults.confirm_hits);
  EXPECT_EQ(from_room.confirm_window, defaults.confirm_window);
  EXPECT_EQ(from_room.lost_after_s, defaults.lost_after_s);
  EXPECT_EQ(from_room.delete_after_s, defaults.delete_after_s);
  EXPECT_EQ(from_room.tag_max_age_s, defaults.tag_max_age_s);
  EXPECT_EQ(from_room.tag_updates_position, defaults.tag_updates_position);

  std::string text = R"(id: "r" grid { size_x: 4 size_y: 4 cell_size: 0.25 }
    cameras { id: "a" image_width: 160 image_height: 120 view_width: 160 view_height: 120
      intrinsics { fx: 150 fy: 150 cx: 80 cy: 60 }
      pose { position { x: 0 y: 0 z: 2.5 } look_at { x: 2 y: 2 z: 0 } } }
    tracking { confirm_hits: 6 confirm_window: 5 delete_after: 0.1 })";
  auto bad = config::parse_room(text, "bad.textproto");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().find("tracking.confirm_hits: must be at most confirm_window"), std::string::npos)
      << bad.error();
  EXPECT_NE(bad.error().find("tracking.delete_after: must be at least lost_after"), std::string::npos)
      << bad.error();
}

TEST_F(RoomFusionTest, FusionOffIgnoresTags) {
  dds::StatusRegistry status;
  FusionOptions options;
  options.uwb_enabled = false;
  auto f = RoomFusion::create(room_, status, options);
  ASSERT_TRUE(f.ok());
  (*f)->add_uwb({"7", {}, ms(1000), 1.6, 2.4, 1.0, 0.2});
  Feeder feed{**f, {}};
  feed.send("a", ms(1000), ideal_mask(room_, 0, {{1.6, 2.4}}));
  feed.send("b", ms(1000), ideal_mask(room_, 1, {{1.6, 2.4}}));
  const auto sets = (*f)->poll(ms(1001));
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_TRUE(sets[0].tags_used.empty());
  ASSERT_EQ(sets[0].detections.size(), 1u);
  EXPECT_TRUE(sets[0].detections[0].tag.empty());
}

}  // namespace
}  // namespace pomnet::fusion
