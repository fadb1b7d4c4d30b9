// Real footage: OpenCV's vtest.avi (Debian package opencv-doc), a fixed camera
// over people walking on a plaza, 768x576, 795 frames. The background front
// end must find person-sized blobs while people walk and keep the plaza out;
// the HOG front end must box the walkers, and the two must agree. Frames/s and
// silhouette coverage are printed (timings are of this machine as it is).

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "pomnet/edge_camera/pipeline.hpp"
#include "test_util.hpp"

namespace pomnet::edge_camera {
namespace {

const char* const kVtest = "/usr/share/doc/opencv-doc/examples/data/vtest.avi";

// No calibration for this clip: an ideal camera, view at half size.
geometry::CameraModel vtest_camera() { return testing::camera(768, 576, 384, 288); }

struct BlobCheck {
  bool person = false;  // a person-sized upright blob
  long oversized = 0;   // blobs as large as the scene
  long blobs = 0;
};

BlobCheck check_blobs(const cv::Mat& view_mask) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(view_mask, labels, stats, centroids, 8);
  BlobCheck c;
  for (int i = 1; i < n; ++i) {
    const int w = stats.at<int>(i, cv::CC_STAT_WIDTH), h = stats.at<int>(i, cv::CC_STAT_HEIGHT);
    ++c.blobs;
    // A walker in this clip is some 80-180 px tall at 768x576: 40-90 view
    // px; upright. Allow groups and partial bodies.
    if (h >= 25 && h <= 140 && w >= 8 && w <= h * 1.5) c.person = true;
    if (h > 200 || w > 250) ++c.oversized;
  }
  return c;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

class RealFootage : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(kVtest)) {
      GTEST_SKIP() << kVtest << " is absent: install the Debian package opencv-doc (apt-get install opencv-doc)";
    }
  }
};

TEST_F(RealFootage, VtestBgsubSilhouettesArePlausible) {
  cv::VideoCapture cap(kVtest, cv::CAP_FFMPEG);
  ASSERT_TRUE(cap.isOpened());
  PipelineOptions o;
  o.warmup_frames = 50;
  o.min_blob_area = 40;
  auto p = Pipeline::create(vtest_camera(), o);
  ASSERT_TRUE(p.ok()) << p.error();
  cv::Mat frame;
  int frames = 0, with_person = 0;
  long oversized = 0, blobs = 0;
  double coverage_sum = 0, coverage_max = 0, busy = 0;
  while (cap.read(frame)) {
    const auto t0 = std::chrono::steady_clock::now();
    PipelineResult r = p->process(frame);
    busy += seconds_since(t0);
    ASSERT_EQ(r.error, FrameError::kNone) << r.detail;
    EXPECT_FALSE(r.lighting_change) << "frame " << p->frames_processed();
    if (!r.warm) continue;
    ++frames;
    const BlobCheck c = check_blobs(r.view_mask);
    with_person += c.person;
    oversized += c.oversized;
    blobs += c.blobs;
    const double coverage = static_cast<double>(r.foreground_pixels) / static_cast<double>(r.view_mask.total());
    coverage_sum += coverage;
    coverage_max = std::max(coverage_max, coverage);
  }
  ASSERT_GT(frames, 700);
  std::printf("vtest bgsub: %d frames after warm-up, %d with a person-sized blob, %ld blobs, %ld oversized; "
              "coverage mean %.2f %% max %.2f %%; %.0f frames/s (whole pipeline, this machine)\n",
              frames, with_person, blobs, oversized, 100 * coverage_sum / frames, 100 * coverage_max,
              p->frames_processed() / busy);
  EXPECT_GE(with_person, frames * 9 / 10) << "people in";
  EXPECT_EQ(oversized, 0) << "a blob as large as the scene: the background model failed";
  EXPECT_LT(coverage_max, 0.15) << "background out: the plaza is in the silhouette";
}

TEST_F(RealFootage, VtestHogBoxesTheWalkersWhereTheSubtractionSeesThem) {
  cv::VideoCapture cap(kVtest, cv::CAP_FFMPEG);
  ASSERT_TRUE(cap.isOpened());
  PipelineOptions bg;
  bg.warmup_frames = 50;
  bg.min_blob_area = 40;
  auto subtraction = Pipeline::create(vtest_camera(), bg);
  ASSERT_TRUE(subtraction.ok()) << subtraction.error();
  PipelineOptions h;
  h.front_end = FrontEnd::kHog;
  auto hog = Pipeline::create(vtest_camera(), h);
  ASSERT_TRUE(hog.ok()) << hog.error();
  cv::Mat frame;
  int index = 0, tried = 0, with_box = 0;
  long boxes = 0, boxes_on_blobs = 0, wrong_size = 0;
  double busy = 0, coverage_max = 0;
  while (cap.read(frame) && index < 500) {
    PipelineResult s = subtraction->process(frame);
    ASSERT_EQ(s.error, FrameError::kNone) << s.detail;
    if (index++ % 10 != 0 || !s.warm) continue;  // HOG on every 10th frame after the warm-up
    const auto t0 = std::chrono::steady_clock::now();
    PipelineResult r = hog->process(frame);
    busy += seconds_since(t0);
    ASSERT_EQ(r.error, FrameError::kNone) << r.detail;
    ASSERT_TRUE(r.warm);
    ++tried;
    with_box += r.people_boxes > 0;
    coverage_max = std::max(coverage_max, static_cast<double>(r.foreground_pixels) / r.view_mask.total());
    for (const PersonBox& b : hog->last_boxes()) {
      ++boxes;
      // View pixels (half size): a walker is 40-90 tall, HOG's box some 1.2 x that.
      if (b.box.height < 30 || b.box.height > 180) ++wrong_size;
      const cv::Rect r_box = cv::Rect(b.box) & cv::Rect(0, 0, 384, 288);
      if (r_box.area() > 0 && cv::countNonZero(s.view_mask(r_box)) > r_box.area() / 20) ++boxes_on_blobs;
    }
  }
  ASSERT_GE(tried, 40);
  std::printf("vtest hog: %d frames, %d with a box, %ld boxes (%ld on a subtraction blob, %ld of an odd size), "
              "box-mask coverage max %.2f %%; %.2f frames/s at 768x576 (this machine)\n",
              tried, with_box, boxes, boxes_on_blobs, wrong_size, 100 * coverage_max, tried / busy);
  EXPECT_GE(with_box, tried * 7 / 10) << "people in: HOG finds walkers in most frames";
  EXPECT_GE(boxes_on_blobs, boxes * 7 / 10) << "HOG boxes where the subtraction sees nobody";
  EXPECT_LE(wrong_size, boxes / 10);
  EXPECT_LT(coverage_max, 0.35) << "background out (boxes are coarser than silhouettes)";
}

}  // namespace
}  // namespace pomnet::edge_camera
