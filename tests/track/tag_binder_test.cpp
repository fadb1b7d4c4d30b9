#include "pomnet/track/tag_binder.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace pomnet::track {
namespace {

Gaussian2 at(double x, double y, double var = 0.01) {
  return Gaussian2{Vec2(x, y), Mat2::Identity() * var};
}

TEST(TagBinder, ReadingThatFitsGainsAndWildOneCostsAtMostLnEps) {
  TagBinder b;
  const double fit = b.log_likelihood_ratio(at(1, 1), Vec2(1.05, 1.0), 0.15);
  const double wild = b.log_likelihood_ratio(at(1, 1), Vec2(5, 5), 0.15);
  EXPECT_GT(fit, 3.0);
  EXPECT_LT(wild, -2.9);
  EXPECT_GE(wild, std::log(TagBindingParams{}.outlier_probability) - 1e-9);
}

TEST(TagBinder, BindsOnlyWhenClearlyAhead) {
  TagBinder b;
  const std::vector<std::uint64_t> tracks{1, 2};
  // Readings between two tracks 0.2 m apart fit both: no binding.
  for (int k = 0; k < 10; ++k) {
    b.add_evidence("t", 1, b.log_likelihood_ratio(at(0, 0), Vec2(0.1, 0), 0.15));
    b.add_evidence("t", 2, b.log_likelihood_ratio(at(0.2, 0), Vec2(0.1, 0), 0.15));
    b.decide(tracks);
  }
  EXPECT_GE(b.score("t", 1), TagBindingParams{}.bind_score);
  EXPECT_FALSE(b.track_of("t").has_value());
  // Readings on track 2 only: bound to 2, with a confidence in (0.5, 1].
  for (int k = 0; k < 5; ++k) {
    b.add_evidence("t", 1, b.log_likelihood_ratio(at(0, 0), Vec2(2, 0), 0.15));
    b.add_evidence("t", 2, b.log_likelihood_ratio(at(2, 0), Vec2(2, 0), 0.15));
    b.decide(tracks);
  }
  ASSERT_EQ(b.track_of("t"), 2u);
  ASSERT_NE(b.binding_of(2), nullptr);
  EXPECT_EQ(b.binding_of(2)->tag, "t");
  EXPECT_GT(b.binding_of(2)->confidence, 0.5);
  EXPECT_LE(b.binding_of(2)->confidence, 1.0);
  EXPECT_EQ(b.binding_of(1), nullptr);
}

TEST(TagBinder, KeepsThroughDecayReleasesOnDisagreementAndForgetsDeletedTracks) {
  TagBinder b;
  const std::vector<std::uint64_t> one{7};
  for (int k = 0; k < 10; ++k) b.add_evidence("t", 7, 4.0);
  b.decide(one);
  ASSERT_EQ(b.track_of("t"), 7u);
  const double full = b.binding_of(7)->confidence;
  b.decay(10.0);  // a long dropout: weaker, still bound
  b.decide(one);
  ASSERT_EQ(b.track_of("t"), 7u);
  EXPECT_LT(b.binding_of(7)->confidence, full);
  for (int k = 0; k < 10; ++k) b.add_evidence("t", 7, -3.0);
  b.decide(one);
  EXPECT_FALSE(b.track_of("t").has_value());
  for (int k = 0; k < 10; ++k) b.add_evidence("t", 7, 4.0);
  b.decide(one);
  ASSERT_EQ(b.track_of("t"), 7u);
  b.remove_track(7);
  EXPECT_FALSE(b.track_of("t").has_value());
  EXPECT_EQ(b.score("t", 7), 0.0);
}

TEST(TagBinder, OneTagPerTrackTheStrongerWins) {
  TagBinder b;
  const std::vector<std::uint64_t> one{3};
  for (int k = 0; k < 3; ++k) b.add_evidence("weak", 3, 4.0);
  for (int k = 0; k < 5; ++k) b.add_evidence("strong", 3, 4.0);
  b.decide(one);
  EXPECT_EQ(b.track_of("strong"), 3u);
  EXPECT_FALSE(b.track_of("weak").has_value());
  EXPECT_EQ(b.binding_of(3)->tag, "strong");
}

}  // namespace
}  // namespace pomnet::track
