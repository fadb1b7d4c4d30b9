#include "pomnet/edge_camera/pipeline.hpp"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "pomnet/rle.hpp"
#include "test_util.hpp"

namespace pomnet::edge_camera {
namespace {

using testing::camera;
using testing::iou;
using testing::Scene;

// The box a moving "person" covers at frame i, full-image pixels.
cv::Rect box_at(int i) { return cv::Rect(100 + 6 * i, 150, 60, 180); }

cv::Mat truth_view(const cv::Rect& box, cv::Size image, cv::Size view) {
  cv::Mat full = cv::Mat::zeros(image, CV_8U);
  cv::rectangle(full, box, cv::Scalar(255), cv::FILLED);
  cv::Mat v;
  cv::resize(full, v, view, 0, 0, cv::INTER_AREA);
  return v >= 128;
}

class PipelineSizes : public ::testing::TestWithParam<ProcessingSize> {};

TEST_P(PipelineSizes, MovingBoxFoundAfterWarmup) {
  const auto cam = camera(640, 480, 160, 120);
  PipelineOptions o;
  o.processing_size = GetParam();
  o.warmup_frames = 20;
  auto p = Pipeline::create(cam, o);
  ASSERT_TRUE(p.ok()) << p.error();
  Scene scene(640, 480);
  for (int i = 0; i < 20; ++i) {
    PipelineResult r = p->process(scene.frame({}, i));
    EXPECT_FALSE(r.warm);
    EXPECT_TRUE(r.rle.empty());
  }
  for (int i = 0; i < 30; ++i) {
    PipelineResult r = p->process(scene.frame(box_at(i), 20 + i));
    ASSERT_EQ(r.error, FrameError::kNone);
    ASSERT_TRUE(r.warm);
    ASSERT_EQ(r.view_mask.size(), cv::Size(160, 120));
    const cv::Mat truth = truth_view(box_at(i), {640, 480}, {160, 120});
    EXPECT_GE(iou(r.view_mask, truth), 0.8) << "frame " << i << " size " << to_string(GetParam());
    // The RLE bytes decode back to the mask.
    cv::Mat decoded(120, 160, CV_8U);
    ASSERT_TRUE(rle::decode_mask(r.rle, 160, 120, decoded.data, decoded.step[0], 255).ok());
    EXPECT_EQ(cv::countNonZero(decoded != r.view_mask), 0);
    EXPECT_EQ(r.foreground_pixels, cv::countNonZero(r.view_mask));
  }
}

INSTANTIATE_TEST_SUITE_P(All, PipelineSizes,
                         ::testing::Values(ProcessingSize::kView, ProcessingSize::kHalf, ProcessingSize::kFull));

TEST(Pipeline, KnnAlsoFindsTheBox) {
  const auto cam = camera(320, 240, 160, 120);
  PipelineOptions o;
  o.subtractor = Subtractor::kKnn;
  o.warmup_frames = 15;
  auto p = Pipeline::create(cam, o);
  ASSERT_TRUE(p.ok());
  Scene scene(320, 240);
  for (int i = 0; i < 15; ++i) (void)p->process(scene.frame({}, i));
  const cv::Rect box(60, 60, 40, 100);
  PipelineResult r = p->process(scene.frame(box, 99));
  ASSERT_TRUE(r.warm);
  EXPECT_GE(iou(r.view_mask, truth_view(box, {320, 240}, {160, 120})), 0.8);
}

TEST(Pipeline, ShadowsAreDropped) {
  const auto cam = camera(320, 240, 320, 240);
  PipelineOptions o;
  o.warmup_frames = 30;
  o.open_size = 0;
  o.close_size = 0;
  auto p = Pipeline::create(cam, o);
  ASSERT_TRUE(p.ok());
  Scene scene(320, 240);
  for (int i = 0; i < 30; ++i) (void)p->process(scene.frame({}, i));
  // A shadow: the background darkened to 70 % in a region (same chroma).
  cv::Mat f = scene.frame({}, 31);
  cv::Mat region = f(cv::Rect(50, 50, 100, 100));
  region.convertTo(region, CV_8UC3, 0.7);
  PipelineResult r = p->process(f);
  ASSERT_TRUE(r.warm);
  const int in_shadow = cv::countNonZero(r.view_mask(cv::Rect(50, 50, 100, 100)));
  EXPECT_LT(in_shadow, 100 * 100 / 20) << "shadow pixels kept as foreground";
}

TEST(Pipeline, MinBlobAreaErasesSmallBlobs) {
  const auto cam = camera(320, 240, 160, 120);
  PipelineOptions o;
  o.warmup_frames = 20;
  o.min_blob_area = 40;  // view pixels
  auto p = Pipeline::create(cam, o);
  ASSERT_TRUE(p.ok());
  Scene scene(320, 240);
  for (int i = 0; i < 20; ++i) (void)p->process(scene.frame({}, i));
  cv::Mat f = scene.frame(cv::Rect(40, 40, 60, 120), 50);               // 30x60 view px: kept
  cv::rectangle(f, cv::Rect(250, 30, 8, 8), cv::Scalar(250, 20, 240), cv::FILLED);  // 4x4 view px: erased
  PipelineResult r = p->process(f);
  ASSERT_TRUE(r.warm);
  EXPECT_GT(cv::countNonZero(r.view_mask(cv::Rect(20, 20, 30, 60))), 1000);
  EXPECT_EQ(cv::countNonZero(r.view_mask(cv::Rect(115, 5, 20, 20))), 0);
}

TEST(Pipeline, WrongSizeAndCorruptFramesAreRejected) {
  const auto cam = camera(320, 240, 160, 120);
  auto p = Pipeline::create(cam, {});
  ASSERT_TRUE(p.ok());
  PipelineResult r = p->process(cv::Mat(100, 100, CV_8UC3, cv::Scalar(0)));
  EXPECT_EQ(r.error, FrameError::kWrongSize);
  EXPECT_NE(r.detail.find("100x100"), std::string::npos) << r.detail;
  r = p->process(cv::Mat());
  EXPECT_EQ(r.error, FrameError::kCorrupt);
  r = p->process(cv::Mat(240, 320, CV_16UC3, cv::Scalar(0)));
  EXPECT_EQ(r.error, FrameError::kCorrupt);
  EXPECT_EQ(p->frames_processed(), 0u);
  // Grey and BGRA frames are accepted.
  EXPECT_EQ(p->process(cv::Mat(240, 320, CV_8UC1, cv::Scalar(9))).error, FrameError::kNone);
  EXPECT_EQ(p->process(cv::Mat(240, 320, CV_8UC4, cv::Scalar(9))).error, FrameError::kNone);
}

TEST(Pipeline, BadOptionsAreRejected) {
  const auto cam = camera(320, 240, 160, 120);
  PipelineOptions o;
  o.history = 0;
  EXPECT_FALSE(Pipeline::create(cam, o).ok());
  o = {};
  o.open_size = 99;
  EXPECT_FALSE(Pipeline::create(cam, o).ok());
  EXPECT_FALSE(parse_subtractor("gmg").ok());
  EXPECT_FALSE(parse_processing_size("quarter").ok());
}

// A room point drawn where the distorted camera sees it ends up, after the
// pipeline's undistortion, where the geometry's ideal pinhole puts it.
class Undistortion : public ::testing::TestWithParam<ProcessingSize> {};

TEST_P(Undistortion, MatchesProjectUndistorted) {
  Eigen::Matrix3d K;
  K << 500, 0, 319.5, 0, 500, 239.5, 0, 0, 1;
  auto cam = geometry::CameraModel::from_matrices(K, {-0.25, 0.08, 0, 0, 0}, geometry::Pose{}, 640, 480, 320, 240);
  ASSERT_TRUE(cam.ok());
  PipelineOptions o;
  o.processing_size = GetParam();
  o.warmup_frames = 1000;
  auto p = Pipeline::create(*cam, o);
  ASSERT_TRUE(p.ok());
  for (const Eigen::Vector3d& X : {Eigen::Vector3d(0.9, 0.6, 2.0), Eigen::Vector3d(-0.8, -0.5, 2.0),
                                  Eigen::Vector3d(0.2, -0.3, 2.0)}) {
    const auto d = cam->project(X);
    const auto u = cam->project_undistorted(X);
    ASSERT_TRUE(d && u);
    cv::Mat f(480, 640, CV_8UC3, cv::Scalar(0, 0, 0));
    cv::circle(f, cv::Point(static_cast<int>(std::lround((*d)(0))), static_cast<int>(std::lround((*d)(1)))), 3,
               cv::Scalar(255, 255, 255), cv::FILLED);
    (void)p->process(f);
    cv::Mat grey;
    cv::cvtColor(p->last_undistorted(), grey, cv::COLOR_BGR2GRAY);
    const cv::Moments m = cv::moments(grey, false);
    ASSERT_GT(m.m00, 0);
    // Where the undistorted full-image pixel lands at processing size.
    const double s = static_cast<double>(p->processing_size().width) / 640;
    EXPECT_NEAR(m.m10 / m.m00, ((*u)(0) + 0.5) * s - 0.5, 1.0 * s + 0.25);
    EXPECT_NEAR(m.m01 / m.m00, ((*u)(1) + 0.5) * s - 0.5, 1.0 * s + 0.25);
  }
}

INSTANTIATE_TEST_SUITE_P(All, Undistortion, ::testing::Values(ProcessingSize::kFull, ProcessingSize::kView));

}  // namespace
}  // namespace pomnet::edge_camera
