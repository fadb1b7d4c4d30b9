// The background model's behaviours, seen in the pipeline's silhouettes, on
// synthetic frames (textured background, a box "person", sensor noise): a
// person who stands still stays in; a still object goes after still_seconds;
// shadows beside the person are dropped; gain drift is compensated; a global
// gain step is a lighting change (not published, relearnt in about a second).
// Frame times are index / 25 s (Pipeline::process(frame)): no clock, no sleeps.

#include "pomnet/edge_camera/background.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "pomnet/edge_camera/pipeline.hpp"
#include "test_util.hpp"

namespace pomnet::edge_camera {
namespace {

using testing::camera;
using testing::iou;
using testing::Scene;

constexpr int kW = 320, kH = 240;  // image; the view is 160x120, processing at view size

cv::Mat truth_view(const cv::Rect& box) {
  cv::Mat full = cv::Mat::zeros(kH, kW, CV_8U);
  if (box.area() > 0) cv::rectangle(full, box, cv::Scalar(255), cv::FILLED);
  cv::Mat v;
  cv::resize(full, v, cv::Size(kW / 2, kH / 2), 0, 0, cv::INTER_AREA);
  return v >= 128;
}

double share(const cv::Mat& mask) { return static_cast<double>(cv::countNonZero(mask)) / mask.total(); }

// The share of `region` (image pixels) that the view mask covers.
double covered(const cv::Mat& view_mask, const cv::Rect& region) {
  const cv::Rect v(region.x / 2, region.y / 2, region.width / 2, region.height / 2);
  return static_cast<double>(cv::countNonZero(view_mask(v))) / v.area();
}

Pipeline make(PipelineOptions o) {
  auto p = Pipeline::create(camera(kW, kH, kW / 2, kH / 2), o);
  if (!p) throw std::runtime_error(p.error());
  return std::move(p).value();
}

// The old behaviour: no selective update, gain compensation, soft-shadow or
// lighting tests.
PipelineOptions classic() {
  PipelineOptions o;
  o.history = 500;
  o.still_seconds = 0;
  o.gain_compensation = false;
  o.shadow_ratio_min = 0.5;  // OpenCV's default
  o.shadow_ratio_max = 0;
  o.lighting_share = 0;
  o.lighting_gain = 0;
  return o;
}

// A person walks in from the left for 2 s, then stands still at x = 150.
cv::Rect walk_then_stand(int i) {
  const int x = std::min(10 + 3 * i, 150);
  return cv::Rect(x, 60, 40, 120);
}

TEST(Background, StandingPersonStaysInTheSilhouette) {
  for (const bool selective : {true, false}) {
    PipelineOptions o = selective ? PipelineOptions{} : classic();
    Pipeline p = make(o);
    Scene scene(kW, kH);
    int i = 0;
    for (; i < 25; ++i) (void)p.process(scene.frame({}, i));  // warm-up, empty room
    // Walk (about 2 s), then stand 13 s: 15 s after the warm-up.
    double iou_at_12s = 0;
    for (int k = 0; k < 15 * 25; ++k, ++i) {
      const cv::Rect box = walk_then_stand(k);
      PipelineResult r = p.process(scene.frame(box, i));
      ASSERT_TRUE(r.warm) << k;
      if (k == 12 * 25) iou_at_12s = iou(r.view_mask, truth_view(box));
    }
    if (selective) {
      EXPECT_GE(iou_at_12s, 0.85) << "a person still for 10 s faded into the background";
    } else {
      // The classic model absorbs them within a few seconds.
      EXPECT_LT(iou_at_12s, 0.3) << "the contrast case: learning everything should absorb the person";
    }
  }
}

TEST(Background, StillObjectBecomesBackgroundAfterStillSeconds) {
  PipelineOptions o;
  o.still_seconds = 4;
  Pipeline p = make(o);
  Scene scene(kW, kH);
  int i = 0;
  for (; i < 25; ++i) (void)p.process(scene.frame({}, i));
  const cv::Rect chair(200, 120, 60, 60);  // put down at once, never moves
  std::vector<double> seen;
  for (int k = 0; k < 10 * 25; ++k, ++i) {
    PipelineResult r = p.process(scene.frame(chair, i));
    ASSERT_TRUE(r.warm);
    seen.push_back(covered(r.view_mask, chair));
  }
  EXPECT_GE(seen[3 * 25], 0.9) << "held while younger than still_seconds";
  EXPECT_LE(seen[9 * 25], 0.05) << "still there 5 s after still_seconds ran out";
  // Once learned, nothing of it is left anywhere.
  EXPECT_EQ(seen.back(), 0.0);
}

TEST(Background, GhostOfAPersonSeenInTheWarmupGoesWithinSeconds) {
  // Someone stands at `spot` through the warm-up, then walks off: the model
  // has them as background, so the bare floor there is foreground (a ghost)
  // which a held model would keep for still_seconds. Its outline is in the
  // background image, not in the frame: learned within ~2 s.
  Pipeline p = make({});
  Scene scene(kW, kH);
  const cv::Rect spot(60, 60, 40, 120);
  int i = 0;
  for (; i < 25; ++i) (void)p.process(scene.frame(spot, i));
  double ghost_at_half_s = 0, ghost_at_3s = 1, walker_at_3s = 0;
  for (int k = 0; k < 75; ++k, ++i) {
    const cv::Rect walker(spot.x + 40 + 2 * k, spot.y, spot.width, spot.height);
    PipelineResult r = p.process(scene.frame(walker, i));
    ASSERT_TRUE(r.warm);
    const cv::Rect bare(spot.x, spot.y, 36, spot.height);  // never covered again
    if (k == 12) ghost_at_half_s = covered(r.view_mask, bare);
    if (k == 74) {
      ghost_at_3s = covered(r.view_mask, bare);
      walker_at_3s = iou(r.view_mask(cv::Rect(60, 0, 100, 120)), truth_view(walker)(cv::Rect(60, 0, 100, 120)));
    }
  }
  EXPECT_GE(ghost_at_half_s, 0.8) << "the ghost should be there at first (this test would prove nothing)";
  EXPECT_LE(ghost_at_3s, 0.05) << "the ghost stayed";
  EXPECT_GE(walker_at_3s, 0.8) << "the person who walked off is lost";
  EXPECT_GE(p.background().ghosts(), 1u);
}

TEST(Background, ShadowBesideThePersonIsDropped) {
  // A soft, slightly tinted shadow (b 0.62, g 0.58, r 0.55 of the
  // background, blurred edge) on the textured floor beside a person: MOG2
  // alone keeps much of it (its colour distortion test is strict on a
  // low-noise background); the ratio/chromaticity test drops it.
  const cv::Rect person(100, 40, 40, 140), shadow(140, 150, 110, 30);
  cv::Mat shade(kH, kW, CV_32FC3, cv::Scalar(1, 1, 1));
  shade(shadow).setTo(cv::Scalar(0.62, 0.58, 0.55));
  cv::GaussianBlur(shade, shade, cv::Size(7, 7), 2);
  auto frame = [&](Scene& scene, int i) {
    cv::Mat f = scene.frame(person, i), out;
    cv::Mat ff;
    f.convertTo(ff, CV_32FC3);
    ff = ff.mul(shade);
    ff.convertTo(out, CV_8UC3);
    // The person is not shaded.
    f(person).copyTo(out(person));
    return out;
  };
  double kept[2] = {0, 0}, person_iou[2] = {0, 0};
  for (int mode = 0; mode < 2; ++mode) {
    PipelineOptions o;
    if (mode == 0) o.shadow_ratio_max = 0;  // MOG2's own shadow test only
    Pipeline p = make(o);
    Scene scene(kW, kH);
    for (int i = 0; i < 25; ++i) (void)p.process(scene.frame({}, i));
    PipelineResult r = p.process(frame(scene, 30));
    ASSERT_TRUE(r.warm);
    const cv::Rect inner(shadow.x + 6, shadow.y + 4, shadow.width - 12, shadow.height - 8);
    kept[mode] = covered(r.view_mask, inner);
    person_iou[mode] = iou(r.view_mask(cv::Rect(0, 0, 70, 120)), truth_view(person)(cv::Rect(0, 0, 70, 120)));
  }
  std::printf("shadow kept as foreground: MOG2 alone %.3f, with the ratio test %.3f\n", kept[0], kept[1]);
  EXPECT_LE(kept[1], 0.02) << "shadow pixels in the silhouette";
  EXPECT_GE(person_iou[1], 0.85) << "the person lost with the shadow";
  EXPECT_GT(kept[0], kept[1]);
}

TEST(Background, DarkPersonIsNotAShadow) {
  // A person in dark grey (20 % of the background's brightness, below the
  // 0.4 ratio): never taken for a shadow.
  Pipeline p = make({});
  Scene scene(kW, kH);
  for (int i = 0; i < 25; ++i) (void)p.process(scene.frame({}, i));
  const cv::Rect person(100, 40, 40, 140);
  cv::Mat f = scene.frame({}, 40);
  cv::Mat region = f(person);
  region.convertTo(region, CV_8UC3, 0.2);
  PipelineResult r = p.process(f);
  ASSERT_TRUE(r.warm) << r.relearning << " " << r.lighting_change << " gain " << r.gain;
  EXPECT_GE(iou(r.view_mask, truth_view(person)), 0.85);
}

TEST(Background, GainDriftIsCompensated) {
  // The whole frame 12 % brighter, in 2 s (below --lighting-gain): with
  // compensation nothing of the room is foreground, without a lot is.
  for (const bool compensate : {true, false}) {
    PipelineOptions o;
    o.gain_compensation = compensate;
    if (!compensate) o.lighting_share = 0;  // the room lights up: no relearn either
    Pipeline p = make(o);
    Scene scene(kW, kH);
    int i = 0;
    for (; i < 25; ++i) (void)p.process(scene.frame({}, i));
    double worst = 0;
    const cv::Rect person(60, 50, 40, 120);
    for (int k = 0; k < 75; ++k, ++i) {
      cv::Mat f = scene.frame(person, i);
      const double gain = 1.0 + 0.12 * std::min(1.0, k / 50.0);
      f.convertTo(f, CV_8UC3, gain);
      PipelineResult r = p.process(f);
      ASSERT_TRUE(r.warm) << compensate << " " << k << " " << r.relearning << " " << r.lighting_change << " gain " << r.gain;
      EXPECT_FALSE(r.lighting_change);
      cv::Mat room = r.view_mask.clone();
      room(cv::Rect(person.x / 2 - 2, person.y / 2 - 2, person.width / 2 + 4, person.height / 2 + 4)).setTo(0);
      worst = std::max(worst, share(room));
      if (k == 74 && compensate) {
        EXPECT_NEAR(r.gain, 1.12, 0.02);
      }
    }
    if (compensate) {
      EXPECT_LE(worst, 0.01) << "room pixels foreground despite gain compensation";
    } else {
      EXPECT_GE(worst, 0.2) << "the contrast case: without compensation the room should light up";
    }
  }
}

// A global gain step of 1.5 at frame 50: a lighting change, the frame and
// the next second not published, then the person alone again.
TEST(Background, GainStepIsALightingChangeThenRelearnt) {
  Pipeline p = make({});
  Scene scene(kW, kH);
  int i = 0;
  for (; i < 25; ++i) (void)p.process(scene.frame({}, i));
  auto box = [](int k) { return cv::Rect(20 + 4 * k, 60, 40, 120); };  // walking
  int changes = 0, relearning = 0, first_change = -1, back = -1;
  double last_iou = 0, last_share_outside = 1;
  for (int k = 0; k < 60; ++k, ++i) {
    cv::Mat f = scene.frame(box(k), i);
    if (k >= 20) f.convertTo(f, CV_8UC3, 1.5);
    PipelineResult r = p.process(f);
    ASSERT_EQ(r.error, FrameError::kNone);
    if (r.lighting_change) {
      ++changes;
      if (first_change < 0) first_change = k;
    }
    if (r.relearning) {
      ++relearning;
      EXPECT_FALSE(r.warm);
      EXPECT_TRUE(r.rle.empty());
      continue;
    }
    ASSERT_TRUE(r.warm) << k;
    if (k > 20 && back < 0) back = k;
    if (k < 20 || k == 59) {
      last_iou = iou(r.view_mask, truth_view(box(k)));
      cv::Mat outside = r.view_mask.clone();
      const cv::Rect b = box(k);
      outside(cv::Rect(b.x / 2 - 3, b.y / 2 - 3, b.width / 2 + 6, b.height / 2 + 6) & cv::Rect(0, 0, 160, 120)).setTo(0);
      last_share_outside = share(outside);
    }
  }
  EXPECT_EQ(changes, 1);
  EXPECT_EQ(first_change, 20);
  EXPECT_EQ(p.background().lighting_changes(), 1u);
  // 1 s at 25 frames/s: the change frame and 25 more.
  EXPECT_EQ(relearning, 26);
  EXPECT_EQ(back, 46);
  // Then the walker again, and the room out of the silhouette.
  EXPECT_GE(last_iou, 0.75);
  EXPECT_LE(last_share_outside, 0.01);
}

TEST(Background, LargeForegroundShareIsALightingChange) {
  // Half the view lit by a lamp (1.6x on the left half only: global gain
  // test off, so that the share test decides).
  PipelineOptions o;
  o.lighting_gain = 0;
  Pipeline p = make(o);
  Scene scene(kW, kH);
  int i = 0;
  for (; i < 25; ++i) (void)p.process(scene.frame({}, i));
  bool change = false;
  for (int k = 0; k < 3 && !change; ++k, ++i) {
    cv::Mat f = scene.frame({}, i);
    cv::Mat left = f(cv::Rect(0, 0, kW * 55 / 100, kH));
    left.convertTo(left, CV_8UC3, 1.6);
    PipelineResult r = p.process(f);
    change = r.lighting_change;
    EXPECT_FALSE(r.warm);
  }
  EXPECT_TRUE(change);
}

TEST(Background, ClassicOptionsReproduceThePlainSubtractor) {
  // With every new behaviour off the model is MOG2 as before: one apply per
  // frame, the same masks as a bare subtractor (threshold, 3x3 open, 5x5 close).
  PipelineOptions o = classic();
  o.open_size = 0;
  o.close_size = 0;
  Pipeline p = make(o);
  auto bare = cv::createBackgroundSubtractorMOG2(500, 16, true);
  Scene scene(kW, kH);
  cv::Mat small, fg;
  for (int i = 0; i < 60; ++i) {
    cv::Mat f = scene.frame(i < 25 ? cv::Rect() : cv::Rect(20 + 5 * i, 50, 40, 120), i);
    PipelineResult r = p.process(f);
    cv::resize(f, small, cv::Size(160, 120), 0, 0, cv::INTER_AREA);
    bare->apply(small, fg, i < 25 ? -1 : 1.0 / 500);
    if (!r.warm) continue;
    EXPECT_EQ(cv::countNonZero(r.view_mask != (fg > 200)), 0) << i;
  }
}

}  // namespace
}  // namespace pomnet::edge_camera
