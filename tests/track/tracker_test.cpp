// The online tracker on synthetic sequences: walkers at 25 sets/s, POM-like
// detections with noise, misses and merges, UWB readings at 10 Hz.
#include "pomnet/track/tracker.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace pomnet::track {
namespace {

constexpr std::int64_t kSetNs = 40'000'000;  // 25 sets/s

std::int64_t set_time(int k) { return static_cast<std::int64_t>(k) * kSetNs; }
double set_seconds(int k) { return static_cast<double>(k) * 0.04; }

struct Noise {
  explicit Noise(unsigned seed) : rng(seed) {}
  double gauss(double sigma) { return std::normal_distribution<double>(0.0, sigma)(rng); }
  bool chance(double p) { return std::uniform_real_distribution<double>(0.0, 1.0)(rng) < p; }
  std::mt19937 rng;
};

// The confirmed or lost track nearest p within max_m; 0 when none.
std::uint64_t track_at(const std::vector<Track>& tracks, Vec2 p, double max_m = 0.5) {
  std::uint64_t best = 0;
  double best_d = max_m;
  for (const auto& t : tracks) {
    if (t.state == TrackState::tentative) continue;
    const double d = std::hypot(t.x - p.x(), t.y - p.y());
    if (d <= best_d) {
      best_d = d;
      best = t.id;
    }
  }
  return best;
}

const Track* find(const std::vector<Track>& tracks, std::uint64_t id) {
  for (const auto& t : tracks) {
    if (t.id == id) return &t;
  }
  return nullptr;
}

TEST(Tracker, StraightWalkersWithNoiseAndMissesAreOneTrackEachWithoutIdSwitch) {
  Noise noise(11);
  Tracker tracker;
  const int walkers = 5;
  auto pos = [](int i, double t) {
    return Vec2(0.5 + (1.0 + 0.1 * i) * t, 1.0 + 1.5 * i + 0.05 * (i % 2 ? 1 : -1) * t);
  };
  std::vector<std::set<std::uint64_t>> ids(walkers);
  int unmatched = 0;
  const int sets = 175;  // 7 s
  for (int k = 0; k < sets; ++k) {
    std::vector<Observation> obs;
    for (int i = 0; i < walkers; ++i) {
      if (noise.chance(0.10)) continue;  // POM missed the person
      const Vec2 p = pos(i, set_seconds(k));
      obs.push_back({p.x() + noise.gauss(0.1), p.y() + noise.gauss(0.1), 0.9});
    }
    const auto& tracks = tracker.update(set_time(k), obs, {});
    if (k < 10) continue;
    for (int i = 0; i < walkers; ++i) {
      const auto id = track_at(tracks, pos(i, set_seconds(k)));
      if (id == 0) {
        ++unmatched;
      } else {
        ids[i].insert(id);
      }
    }
  }
  std::set<std::uint64_t> all;
  for (int i = 0; i < walkers; ++i) {
    EXPECT_EQ(ids[i].size(), 1u) << "walker " << i;
    all.insert(ids[i].begin(), ids[i].end());
  }
  EXPECT_EQ(all.size(), static_cast<std::size_t>(walkers));
  EXPECT_LE(unmatched, 5);
  EXPECT_EQ(tracker.stats().confirmations, static_cast<std::uint64_t>(walkers));
  EXPECT_EQ(tracker.stats().births, static_cast<std::uint64_t>(walkers));
}

// Two people walking at 1.2 m/s along x and +-vy across, meeting at 3 s;
// closer than merge_m POM sees one blob (a detection at their midpoint).
// Returns each person's track ids, and the tags on their tracks at the end.
struct CrossingResult {
  std::set<std::uint64_t> ids_a, ids_b;
  std::string tag_a, tag_b;  // the tags on their tracks at the end
};
CrossingResult cross(bool with_tags, unsigned seed, double vy, double merge_m) {
  Noise noise(seed);
  Tracker tracker;
  auto a = [vy](double t) { return Vec2(1.0 + 1.2 * t, 3.0 + vy * (t - 3.0)); };
  auto b = [vy](double t) { return Vec2(1.0 + 1.2 * t, 3.0 - vy * (t - 3.0)); };
  CrossingResult r;
  const int sets = 150;  // 6 s; they meet at 3 s
  for (int k = 0; k < sets; ++k) {
    const double t = set_seconds(k);
    const Vec2 pa = a(t), pb = b(t);
    std::vector<Observation> obs;
    if ((pa - pb).norm() < merge_m) {
      const Vec2 mid = 0.5 * (pa + pb);
      obs.push_back({mid.x() + noise.gauss(0.05), mid.y() + noise.gauss(0.05), 1.8});
    } else {
      for (const Vec2& p : {pa, pb}) {
        if (!noise.chance(0.05))
          obs.push_back({p.x() + noise.gauss(0.08), p.y() + noise.gauss(0.08), 0.95});
      }
    }
    std::vector<TagObservation> readings;
    if (with_tags) {
      // 10 Hz each, a little late (readings arrive between sets).
      if (k % 5 == 0 || k % 5 == 2) {
        const Vec2 p = a(t - 0.01);
        readings.push_back({"tag-a", p.x() + noise.gauss(0.15), p.y() + noise.gauss(0.15), 0.15,
                            set_time(k) - 10'000'000});
      }
      if (k % 5 == 1 || k % 5 == 3) {
        const Vec2 p = b(t - 0.01);
        readings.push_back({"tag-b", p.x() + noise.gauss(0.15), p.y() + noise.gauss(0.15), 0.15,
                            set_time(k) - 10'000'000});
      }
    }
    const auto& tracks = tracker.update(set_time(k), obs, readings);
    // Identities are judged where the two are apart (> 1 m): closer, either
    // track is near either person.
    if (k < 10 || (pa - pb).norm() < 1.0) continue;
    if (const auto id = track_at(tracks, pa)) r.ids_a.insert(id);
    if (const auto id = track_at(tracks, pb)) r.ids_b.insert(id);
    if (k == sets - 1) {
      if (const Track* ta = find(tracks, track_at(tracks, pa))) r.tag_a = ta->tag;
      if (const Track* tb = find(tracks, track_at(tracks, pb))) r.tag_b = tb->tag;
    }
  }
  return r;
}

TEST(Tracker, TwoPeopleCrossingKeepTheirIdsWithTags) {
  // 45 degrees, one blob for 1 s; 28 degrees, one blob for 1.2 s. Without
  // tags (motion only) the blob's track leaves it on either person: on 40
  // seeds 5 and 26 of the runs swap identities; with tags none does.
  for (const auto& [vy, merge_m] : {std::pair{0.5, 0.5}, std::pair{0.3, 0.7}}) {
    for (unsigned seed = 1; seed <= 10; ++seed) {
      const CrossingResult r = cross(true, seed, vy, merge_m);
      EXPECT_EQ(r.ids_a.size(), 1u) << "vy " << vy << " seed " << seed;
      EXPECT_EQ(r.ids_b.size(), 1u) << "vy " << vy << " seed " << seed;
      EXPECT_NE(r.ids_a, r.ids_b) << "vy " << vy << " seed " << seed;
      EXPECT_EQ(r.tag_a, "tag-a") << "vy " << vy << " seed " << seed;
      EXPECT_EQ(r.tag_b, "tag-b") << "vy " << vy << " seed " << seed;
    }
  }
}

TEST(Tracker, DetectionGapOfOneSecondTrackSurvivesAsLostAndIsRecoveredWithItsId) {
  Noise noise(5);
  Tracker tracker;
  auto pos = [](double t) { return Vec2(1.0 + 1.0 * t, 2.0 + 0.2 * t); };
  std::uint64_t id = 0;
  for (int k = 0; k < 150; ++k) {
    const bool gap = k >= 50 && k < 75;  // 1 s with no detection
    std::vector<Observation> obs;
    const Vec2 p = pos(set_seconds(k));
    if (!gap) obs.push_back({p.x() + noise.gauss(0.05), p.y() + noise.gauss(0.05), 1.0});
    const auto& tracks = tracker.update(set_time(k), obs, {});
    ASSERT_EQ(tracks.size(), 1u) << "set " << k;
    if (k == 40) {
      ASSERT_EQ(tracks[0].state, TrackState::confirmed);
      id = tracks[0].id;
    }
    if (k > 40) {
      EXPECT_EQ(tracks[0].id, id) << "set " << k;
    }
    if (k == 52) {
      EXPECT_EQ(tracks[0].state, TrackState::confirmed);  // a short coast is not lost yet
    }
    if (k >= 56 && k < 75) {
      EXPECT_EQ(tracks[0].state, TrackState::lost) << "set " << k;
      EXPECT_NEAR(tracks[0].since_seen_s, set_seconds(k) - set_seconds(49), 1e-9);
    }
    if (k >= 75) {
      EXPECT_EQ(tracks[0].state, TrackState::confirmed) << "set " << k;
      EXPECT_EQ(tracks[0].since_seen_s, 0.0);
    }
  }
  EXPECT_EQ(tracker.stats().births, 1u);
}

TEST(Tracker, LostTrackIsDeletedAfterTwoSecondsUnseen) {
  Tracker tracker;
  for (int k = 0; k < 10; ++k) {
    const std::vector<Observation> obs{{2.0, 2.0, 1.0}};
    tracker.update(set_time(k), obs, {});
  }
  ASSERT_EQ(tracker.tracks().size(), 1u);
  int k = 10;
  for (; k < 10 + 60 && !tracker.tracks().empty(); ++k) tracker.update(set_time(k), {}, {});
  // Last seen at set 9 (0.36 s); deleted at the first set 2 s after that.
  EXPECT_GE(k - 1, 9 + 50);
  EXPECT_LE(k - 1, 9 + 51);
  EXPECT_EQ(tracker.stats().deletions, 1u);
}

// Two people 5 m apart walking circles; the tag is on A from 1 s, silent from
// 4 to 6 s, on B from 8 s.
TEST(Tracker, TagBindsWithinASecondStaysThroughADropoutAndMovesWithTheTag) {
  Noise noise(7);
  Tracker tracker;
  auto a = [](double t) {
    return Vec2(3.0 + 1.5 * std::cos(0.5 * t), 3.0 + 1.5 * std::sin(0.5 * t));
  };
  auto b = [](double t) {
    return Vec2(8.0 + 1.5 * std::cos(0.5 * t + 1), 3.0 + 1.5 * std::sin(0.5 * t + 1));
  };
  double bound_at = -1, moved_at = -1;
  std::uint64_t id_a = 0, id_b = 0;
  for (int k = 0; k < 300; ++k) {  // 12 s
    const double t = set_seconds(k);
    std::vector<Observation> obs;
    for (const Vec2& p : {a(t), b(t)}) {
      if (!noise.chance(0.1))
        obs.push_back({p.x() + noise.gauss(0.08), p.y() + noise.gauss(0.08), 0.9});
    }
    std::vector<TagObservation> readings;
    const bool silent = t >= 4.0 && t < 6.0;
    if (t >= 1.0 && !silent && (k % 5 == 0 || k % 5 == 3)) {
      const Vec2 p = t < 8.0 ? a(t) : b(t);
      readings.push_back(
          {"x", p.x() + noise.gauss(0.15), p.y() + noise.gauss(0.15), 0.15, set_time(k)});
    }
    const auto& tracks = tracker.update(set_time(k), obs, readings);
    if (k == 20) {
      id_a = track_at(tracks, a(t));
      id_b = track_at(tracks, b(t));
      ASSERT_NE(id_a, 0u);
      ASSERT_NE(id_b, 0u);
    }
    if (k < 20) continue;
    const Track* ta = find(tracks, id_a);
    const Track* tb = find(tracks, id_b);
    ASSERT_TRUE(ta && tb) << "t " << t;
    for (const auto& tr : tracks) {
      EXPECT_GE(tr.tag_confidence, 0.0);
      EXPECT_LE(tr.tag_confidence, 1.0);
    }
    if (bound_at < 0 && ta->tag == "x") bound_at = t;
    if (t >= 2.0 && t < 8.0) {
      EXPECT_EQ(ta->tag, "x") << "t " << t;  // bound, and kept through the dropout
      EXPECT_GT(ta->tag_confidence, 0.5) << "t " << t;
      EXPECT_EQ(tb->tag, "") << "t " << t;
    }
    if (t >= 8.0 && moved_at < 0 && tb->tag == "x") moved_at = t;
    if (t >= 10.0) {
      EXPECT_EQ(ta->tag, "") << "t " << t;
      EXPECT_EQ(tb->tag, "x") << "t " << t;
    }
  }
  EXPECT_GT(bound_at, 1.0);
  EXPECT_LE(bound_at, 2.0);
  EXPECT_GT(moved_at, 8.0);
  EXPECT_LE(moved_at, 10.0);
}

TEST(Tracker, TagIsReleasedWhenItsReadingsPersistentlyDisagree) {
  Noise noise(8);
  Tracker tracker;
  double released_at = -1;
  for (int k = 0; k < 200; ++k) {
    const double t = set_seconds(k);
    const Vec2 p(2.0 + 0.5 * t, 2.0);
    const std::vector<Observation> obs{{p.x() + noise.gauss(0.05), p.y() + noise.gauss(0.05), 1.0}};
    std::vector<TagObservation> readings;
    if (k % 3 == 0) {
      // On the person until 4 s, then left on a table 3 m away.
      const Vec2 z = t < 4.0 ? p : Vec2(4.0, 5.0);
      readings.push_back(
          {"x", z.x() + noise.gauss(0.1), z.y() + noise.gauss(0.1), 0.15, set_time(k)});
    }
    const auto& tracks = tracker.update(set_time(k), obs, readings);
    ASSERT_EQ(tracks.size(), 1u);
    if (t > 2.0 && t < 4.0) {
      EXPECT_EQ(tracks[0].tag, "x") << "t " << t;
    }
    if (t >= 4.0 && released_at < 0 && tracks[0].tag.empty()) released_at = t;
    if (released_at > 0) {
      EXPECT_EQ(tracks[0].tag, "") << "t " << t;
      EXPECT_EQ(tracks[0].tag_confidence, 0.0);
    }
  }
  EXPECT_GT(released_at, 4.0);
  EXPECT_LE(released_at, 5.5);
  EXPECT_FALSE(tracker.binder().track_of("x").has_value());
}

TEST(Tracker, PhantomDetectionsCreateNoConfirmedTrack) {
  Tracker tracker;
  for (int k = 0; k < 60; ++k) {
    std::vector<Observation> obs{{1.0 + 0.04 * k, 2.0, 1.0}};
    if (k == 30) obs.push_back({6.0, 6.0, 1.0});             // a single-frame phantom
    if (k == 40 || k == 42) obs.push_back({6.0, 1.0, 0.8});  // two in five sets: below 3 of 5
    const auto& tracks = tracker.update(set_time(k), obs, {});
    for (const auto& t : tracks) {
      if (t.x > 5.0) {
        EXPECT_EQ(t.state, TrackState::tentative) << "set " << k;
      }
    }
    if (k == 34 || k == 50) {
      EXPECT_EQ(tracks.size(), 1u) << "set " << k;  // the phantoms' tracks are gone
    }
  }
  EXPECT_EQ(tracker.stats().births, 3u);
  EXPECT_EQ(tracker.stats().confirmations, 1u);
  EXPECT_EQ(tracker.stats().deletions, 2u);
}

TEST(Tracker, UndetectedTaggedPersonIsFollowedByTheirTag) {
  // The person turns 90 degrees while POM misses them for 1.5 s; their bound
  // tag keeps the track on them (constant velocity alone would overshoot).
  auto run = [](bool tag_updates) {
    Noise noise(9);
    TrackerParams params;
    params.tag_updates_position = tag_updates;
    Tracker tracker(params);
    auto pos = [](double t) {
      return t < 3.0 ? Vec2(1.0 + 1.0 * t, 2.0) : Vec2(4.0, 2.0 + 1.0 * (t - 3.0));
    };
    double err = 0;
    for (int k = 0; k <= 112; ++k) {  // to 4.48 s
      const double t = set_seconds(k);
      const Vec2 p = pos(t);
      std::vector<Observation> obs;
      if (t < 3.0) obs.push_back({p.x() + noise.gauss(0.05), p.y() + noise.gauss(0.05), 1.0});
      std::vector<TagObservation> readings;
      if (k % 3 == 0) {
        readings.push_back(
            {"x", p.x() + noise.gauss(0.1), p.y() + noise.gauss(0.1), 0.1, set_time(k)});
      }
      const auto& tracks = tracker.update(set_time(k), obs, readings);
      if (k == 112 && tracks.size() == 1)
        err = std::hypot(tracks[0].x - p.x(), tracks[0].y - p.y());
      if (k == 112 && tracks.size() != 1) err = 1e9;
    }
    return std::make_pair(err, tracker.stats().tag_updates);
  };
  const auto [with_tag, updates] = run(true);
  const auto [without_tag, no_updates] = run(false);
  EXPECT_LT(with_tag, 0.35);
  EXPECT_GT(updates, 10u);
  EXPECT_EQ(no_updates, 0u);
  EXPECT_GT(without_tag, 1.0);
}

TEST(Tracker, IdsAreUniqueAndStableAndOldSetsAreIgnored) {
  Tracker tracker;
  std::set<std::uint64_t> seen;
  for (int k = 0; k < 20; ++k) {
    const std::vector<Observation> obs{{1.0, 1.0, 1.0}, {4.0, 1.0, 1.0}, {1.0, 4.0, 1.0}};
    const auto& tracks = tracker.update(set_time(k), obs, {});
    ASSERT_EQ(tracks.size(), 3u);
    for (std::size_t i = 1; i < tracks.size(); ++i) EXPECT_LT(tracks[i - 1].id, tracks[i].id);
    for (const auto& t : tracks) seen.insert(t.id);
  }
  EXPECT_EQ(seen, (std::set<std::uint64_t>{1, 2, 3}));
  const auto before = tracker.tracks().size();
  tracker.update(set_time(5), {}, {});  // older than the last set
  EXPECT_EQ(tracker.stats().ignored_sets, 1u);
  EXPECT_EQ(tracker.tracks().size(), before);
  // After a reset, ids keep counting up.
  tracker.reset();
  const std::vector<Observation> one{{2.0, 2.0, 1.0}, {NAN, 1.0, 1.0}, {3.0, 3.0, 0.05}};
  const auto& tracks = tracker.update(set_time(0), one, {});
  ASSERT_EQ(tracks.size(), 1u);
  EXPECT_EQ(tracks[0].id, 4u);
  EXPECT_EQ(tracker.stats().ignored_observations, 2u);
}

TEST(Tracker, BadParametersThrow) {
  TrackerParams p;
  p.confirm_hits = 6;
  EXPECT_FALSE(check(p).ok());
  EXPECT_THROW(Tracker{p}, std::invalid_argument);
  p = {};
  p.binding.bind_score = 30;  // above score_max
  EXPECT_FALSE(check(p).ok());
  EXPECT_TRUE(check(TrackerParams{}).ok());
}

}  // namespace
}  // namespace pomnet::track
