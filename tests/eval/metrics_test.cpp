#include <gtest/gtest.h>

#include <cmath>

#include "pomnet/metrics/metrics.hpp"

namespace pomnet::metrics {
namespace {

using P = std::vector<Point2>;

TEST(SeedRules, ExactHit) {
  const FrameScore s = score_frame_nearest(P{{1, 2}}, P{{1, 2}}, 1.0);
  EXPECT_EQ(s.hits, 1);
  EXPECT_EQ(s.phantoms, 0);
  EXPECT_EQ(s.missing, 0);
  EXPECT_EQ(s.inaccurate, 0);
  ASSERT_EQ(s.errors.size(), 1u);
  EXPECT_DOUBLE_EQ(s.errors[0], 0.0);
}

TEST(SeedRules, Phantom) {
  // A second detection 5 m from anyone: a phantom; the person is a hit.
  const FrameScore s = score_frame_nearest(P{{0, 0}}, P{{0.3, 0.4}, {5, 5}}, 1.0);
  EXPECT_EQ(s.hits, 1);
  EXPECT_EQ(s.phantoms, 1);
  EXPECT_EQ(s.missing, 0);
  EXPECT_EQ(s.inaccurate, 0);
  ASSERT_EQ(s.errors.size(), 1u);
  EXPECT_NEAR(s.errors[0], 0.5, 1e-12);
}

TEST(SeedRules, Missing) {
  // Two people, one detection near the first: the second is missing, with no
  // error (its closest detection is 3 m away, but there is no phantom).
  const FrameScore s = score_frame_nearest(P{{0, 0}, {3, 0}}, P{{0.1, 0}}, 1.0);
  EXPECT_EQ(s.hits, 1);
  EXPECT_EQ(s.phantoms, 0);
  EXPECT_EQ(s.missing, 1);
  EXPECT_EQ(s.inaccurate, 0);
  EXPECT_EQ(s.errors.size(), 1u);
}

TEST(SeedRules, NoDetectionsAllMissing) {
  const FrameScore s = score_frame_nearest(P{{0, 0}, {3, 0}}, P{}, 1.0);
  EXPECT_EQ(s.missing, 2);
  EXPECT_TRUE(s.errors.empty());
}

TEST(SeedRules, NoTruthAllPhantoms) {
  const FrameScore s = score_frame_nearest(P{}, P{{0, 0}, {1, 1}}, 1.0);
  EXPECT_EQ(s.phantoms, 2);
  EXPECT_EQ(s.inaccurate, 0);
}

TEST(SeedRules, PhantomAndMissingInOneFrameAreOneInaccurate) {
  // The detection is 1.5 m from the only person: both a phantom and a missing,
  // so one inaccurate detection with error 1.5.
  const FrameScore s = score_frame_nearest(P{{0, 0}}, P{{1.5, 0}}, 1.0);
  EXPECT_EQ(s.hits, 0);
  EXPECT_EQ(s.phantoms, 0);
  EXPECT_EQ(s.missing, 0);
  EXPECT_EQ(s.inaccurate, 1);
  ASSERT_EQ(s.errors.size(), 1u);
  EXPECT_DOUBLE_EQ(s.errors[0], 1.5);
}

TEST(SeedRules, PairsMinOfPhantomsAndMissingByLeastDistance) {
  // Two phantoms (at 2 and 6 m), one missing person at 0: one inaccurate pair
  // (the nearer phantom), one phantom left.
  const FrameScore s = score_frame_nearest(P{{0, 0}, {10, 10}}, P{{10, 10.2}, {6, 0}, {2, 0}}, 1.0);
  EXPECT_EQ(s.hits, 1);
  EXPECT_EQ(s.inaccurate, 1);
  EXPECT_EQ(s.phantoms, 1);
  EXPECT_EQ(s.missing, 0);
  ASSERT_EQ(s.errors.size(), 2u);
  EXPECT_NEAR(s.errors[0], 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(s.errors[1], 2.0);
}

TEST(SeedRules, ThresholdIsInclusive) {
  const FrameScore s = score_frame_nearest(P{{0, 0}}, P{{1.0, 0}}, 1.0);
  EXPECT_EQ(s.hits, 1);
  EXPECT_EQ(s.inaccurate, 0);
}

TEST(SeedRules, DuplicateDetectionsOfOnePersonAreNotPhantoms) {
  // Nearest matching, literally: both detections are within 1 m of the person.
  const FrameScore s = score_frame_nearest(P{{0, 0}}, P{{0.2, 0}, {-0.4, 0}}, 1.0);
  EXPECT_EQ(s.hits, 1);
  EXPECT_EQ(s.phantoms, 0);
  EXPECT_NEAR(s.errors[0], 0.2, 1e-12);
}

TEST(ErrorBounds, SmallestErrorCoveringTheShare) {
  std::vector<double> v;
  for (int i = 1; i <= 20; ++i) v.push_back(i);
  EXPECT_DOUBLE_EQ(error_bound(v, 0.95), 19.0);
  EXPECT_DOUBLE_EQ(error_bound(v, 0.99), 20.0);
  EXPECT_DOUBLE_EQ(error_bound(v, 0.5), 10.0);
  std::vector<double> w;
  for (int i = 1; i <= 100; ++i) w.push_back(i / 100.0);
  EXPECT_DOUBLE_EQ(error_bound(w, 0.95), 0.95);
  EXPECT_DOUBLE_EQ(error_bound(w, 0.99), 0.99);
  EXPECT_DOUBLE_EQ(error_bound({}, 0.95), 0.0);
}

TEST(ErrorBounds, MeanAndPopulationStd) {
  const ErrorStats s = error_stats({2, 4, 4, 4, 5, 5, 7, 9});
  EXPECT_EQ(s.count, 8u);
  EXPECT_DOUBLE_EQ(s.mean, 5.0);
  EXPECT_DOUBLE_EQ(s.std, 2.0);
  EXPECT_DOUBLE_EQ(s.bound95, 9.0);
}

TEST(Clear, CountsAndCloseness) {
  // r = 0.5: a hit at 0.25 m, a detection 2 m away (FP), a person unseen (FN).
  const ClearCounts c = clear_frame(P{{0, 0}, {5, 5}}, P{{0.25, 0}, {2, 0}}, 0.5);
  EXPECT_EQ(c.tp, 1);
  EXPECT_EQ(c.fp, 1);
  EXPECT_EQ(c.fn, 1);
  EXPECT_DOUBLE_EQ(c.closeness, 0.5);
  const ClearScore s = finish_clear(0.5, c);
  EXPECT_DOUBLE_EQ(s.moda, 0.0);  // 1 - (1 + 1) / 2
  EXPECT_DOUBLE_EQ(s.modp, 0.5);
  EXPECT_DOUBLE_EQ(s.precision, 0.5);
  EXPECT_DOUBLE_EQ(s.recall, 0.5);
}

TEST(Clear, DuplicateIsAFalsePositive) {
  const ClearCounts c = clear_frame(P{{0, 0}}, P{{0.1, 0}, {-0.1, 0}}, 0.5);
  EXPECT_EQ(c.tp, 1);
  EXPECT_EQ(c.fp, 1);
  EXPECT_EQ(c.fn, 0);
}

TEST(Clear, MaximizesPairsBeforeDistance) {
  // Greedy nearest would pair A with X (0.1) and leave B unmatched; the
  // assignment pairs A-Y (0.4) and B-X (0.4).
  const P truth{{0, 0}, {0.5, 0}};
  const P dets{{0.1, 0}, {-0.4, 0}};
  const ClearCounts c = clear_frame(truth, dets, 0.5);
  EXPECT_EQ(c.tp, 2);
  EXPECT_EQ(c.fp, 0);
  EXPECT_EQ(c.fn, 0);
  EXPECT_NEAR(c.closeness, 2 * (1 - 0.4 / 0.5), 1e-12);
}

GroundTruth three_frames() {
  GroundTruth gt;
  gt.frames.push_back(TruthFrame{0, 1000, {{"a", "1", {0, 0}}, {"b", "2", {4, 4}}}});
  gt.frames.push_back(TruthFrame{1, 41000, {{"a", "1", {0.1, 0}}, {"b", "2", {4, 4.1}}}});
  gt.frames.push_back(TruthFrame{2, 81000, {}});  // nobody in the room
  return gt;
}

TEST(EvaluateDetections, AccumulatesFramesByNumber) {
  const GroundTruth gt = three_frames();
  std::vector<Detection> dets{
      {0, 1000, {0.5, 0}, 0.9, ""},    // hit a, 0.5
      {0, 1000, {4, 4}, 0.9, ""},      // hit b, 0
      {1, 41000, {0.1, 0}, 0.9, ""},   // hit a, 0
      {1, 41000, {7, 4.1}, 0.9, ""},   // b missing + phantom: inaccurate 3
      {2, 81000, {1, 1}, 0.9, ""},     // phantom in an empty room
      {9, 99000, {1, 1}, 0.9, ""},     // no such truth frame: ignored
      {0, 1000, {2, 2}, 0.1, ""},      // below min_probability: ignored
  };
  EvalOptions o;
  o.min_probability = 0.5;
  auto e = evaluate_detections(gt, dets, o);
  ASSERT_TRUE(e.ok()) << e.error();
  EXPECT_EQ(e->frames, 3);
  EXPECT_EQ(e->truth_points, 4);
  EXPECT_EQ(e->detections, 5);
  EXPECT_EQ(e->ignored_detections, 2);
  EXPECT_EQ(e->hits, 3);
  EXPECT_EQ(e->phantoms, 1);
  EXPECT_EQ(e->missing, 0);
  EXPECT_EQ(e->inaccurate, 1);
  EXPECT_EQ(e->errors, (std::vector<double>{0, 0, 0.5, 3}));
  EXPECT_EQ(e->all.count, 4u);
  EXPECT_EQ(e->inliers.count, 3u);
  EXPECT_DOUBLE_EQ(e->inliers.bound99, 0.5);
  EXPECT_DOUBLE_EQ(e->all.bound99, 3.0);
  ASSERT_EQ(e->clear.size(), 2u);
  EXPECT_DOUBLE_EQ(e->clear[0].radius_m, 0.5);
  // r 0.5: TP 3 (0.5 inclusive), FP 2, FN 1.
  EXPECT_EQ(e->clear[0].counts.tp, 3);
  EXPECT_EQ(e->clear[0].counts.fp, 2);
  EXPECT_EQ(e->clear[0].counts.fn, 1);
  EXPECT_DOUBLE_EQ(e->clear[0].moda, 1.0 - 3.0 / 4.0);
}

TEST(EvaluateDetections, MatchByTime) {
  const GroundTruth gt = three_frames();
  std::vector<Detection> dets{{-1, 1500, {0, 0}, 1, ""}, {-1, 40000, {4, 4.1}, 1, ""},
                              {-1, 500000, {9, 9}, 1, ""}};
  EvalOptions o;
  EXPECT_FALSE(evaluate_detections(gt, dets, o).ok());  // no frame numbers
  o.match = MatchBy::Time;
  o.time_tolerance_s = 5e-6;
  auto e = evaluate_detections(gt, dets, o);
  ASSERT_TRUE(e.ok()) << e.error();
  EXPECT_EQ(e->hits, 2);
  EXPECT_EQ(e->missing, 2);
  EXPECT_EQ(e->ignored_detections, 1);
}

TEST(EvaluateUwb, IdentityWindowAndNoPhantoms) {
  const GroundTruth gt = three_frames();
  std::vector<UwbSample> log{
      {"1", 900, 0.1, 0.0, 1.2, 0.2},   // a at frame 0: 0.1
      {"2", 1200, 0.0, 0.0, 1.2, 0.2},  // b at frame 0: 5.66 m, inaccurate (near a: no matter)
      {"1", 40000, 0.1, 0.3, 1.2, 0.2}, // a at frame 1: 0.3
      {"2", 999000, 4, 4, 1.2, 0.2},    // b at frame 1: outside the window -> missing
      {"3", 41000, 4, 4.1, 1.2, 0.2},   // an unknown tag: never used
  };
  EvalOptions o;
  o.uwb_window_s = 1e-5;
  auto e = evaluate_uwb(gt, log, o);
  ASSERT_TRUE(e.ok()) << e.error();
  EXPECT_EQ(e->truth_points, 4);
  EXPECT_EQ(e->hits, 2);
  EXPECT_EQ(e->inaccurate, 1);
  EXPECT_EQ(e->missing, 1);
  EXPECT_EQ(e->phantoms, 0);
  ASSERT_EQ(e->errors.size(), 3u);
  EXPECT_NEAR(e->errors[0], 0.1, 1e-12);
  EXPECT_NEAR(e->errors[1], 0.3, 1e-12);
  EXPECT_NEAR(e->errors[2], std::hypot(4, 4), 1e-12);
}

TEST(EvaluateUwb, NearestReadingInTime) {
  GroundTruth gt;
  gt.frames.push_back(TruthFrame{0, 1000, {{"a", "7", {0, 0}}}});
  std::vector<UwbSample> log{{"7", 0, 0.9, 0, 0, 0.1}, {"7", 1100, 0.2, 0, 0, 0.1},
                             {"7", 5000, 0.5, 0, 0, 0.1}};
  auto e = evaluate_uwb(gt, log, EvalOptions{});
  ASSERT_TRUE(e.ok());
  ASSERT_EQ(e->errors.size(), 1u);
  EXPECT_NEAR(e->errors[0], 0.2, 1e-12);
}

TEST(Evaluate, RejectsBadOptions) {
  EvalOptions o;
  o.inlier_threshold_m = 0;
  EXPECT_FALSE(evaluate_detections(three_frames(), {}, o).ok());
  EvalOptions r;
  r.clear_radii_m = {-1};
  EXPECT_FALSE(evaluate_uwb(three_frames(), {}, r).ok());
}

}  // namespace
}  // namespace pomnet::metrics
