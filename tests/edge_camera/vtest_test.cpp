// Real footage: OpenCV's vtest.avi (Debian package opencv-doc), a fixed camera
// over people walking, 768x576. The pipeline must find person-sized blobs
// while people walk.

#include <gtest/gtest.h>

#include <filesystem>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "pomnet/edge_camera/pipeline.hpp"
#include "test_util.hpp"

namespace pomnet::edge_camera {
namespace {

const char* const kVtest = "/usr/share/doc/opencv-doc/examples/data/vtest.avi";

TEST(RealFootage, VtestGivesPersonSizedBlobs) {
  if (!std::filesystem::exists(kVtest)) {
    GTEST_SKIP() << kVtest << " is absent: install the Debian package opencv-doc (apt-get install opencv-doc)";
  }
  cv::VideoCapture cap(kVtest, cv::CAP_FFMPEG);
  ASSERT_TRUE(cap.isOpened());
  // No calibration for this clip: an ideal camera, view at half size.
  PipelineOptions o;
  o.warmup_frames = 50;
  o.min_blob_area = 40;
  auto p = Pipeline::create(testing::camera(768, 576, 384, 288), o);
  ASSERT_TRUE(p.ok()) << p.error();
  cv::Mat frame, labels, stats, centroids;
  int frames = 0, with_person = 0, non_empty = 0;
  long oversized = 0, blobs_total = 0;
  while (frames < 400 && cap.read(frame)) {
    PipelineResult r = p->process(frame);
    ASSERT_EQ(r.error, FrameError::kNone) << r.detail;
    if (!r.warm) continue;
    ++frames;
    if (r.foreground_pixels > 0) ++non_empty;
    const int n = cv::connectedComponentsWithStats(r.view_mask, labels, stats, centroids, 8);
    bool person = false;
    for (int i = 1; i < n; ++i) {
      const int w = stats.at<int>(i, cv::CC_STAT_WIDTH), h = stats.at<int>(i, cv::CC_STAT_HEIGHT);
      ++blobs_total;
      // A walker in this clip is some 80-180 px tall at 768x576: 40-90 view
      // px; upright. Allow groups and partial bodies.
      if (h >= 25 && h <= 140 && w >= 8 && w <= h * 1.5) person = true;
      if (h > 200 || w > 250) ++oversized;
    }
    with_person += person;
  }
  ASSERT_GT(frames, 300);
  std::printf("vtest: %d frames after warm-up, %d non-empty, %d with a person-sized blob, %ld blobs, %ld oversized\n",
              frames, non_empty, with_person, blobs_total, oversized);
  EXPECT_GE(with_person, frames * 9 / 10);
  EXPECT_EQ(oversized, 0) << "a blob as large as the scene: the background model failed";
}

}  // namespace
}  // namespace pomnet::edge_camera
