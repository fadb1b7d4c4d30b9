// pomnet::rle_cv and the codec on real masks: every reference image of the
// original POM program round-trips, and the resized decode equals cv::resize
// with INTER_NEAREST.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "pomnet/rle.hpp"
#include "pomnet/rle_cv.hpp"

namespace pomnet::rle {
namespace {

namespace fs = std::filesystem;

const fs::path kImages = fs::path(POMNET_SHARED_DIR) / "pom-reference" / "images";

std::vector<fs::path> reference_images() {
  std::vector<fs::path> paths;
  if (!fs::is_directory(kImages)) return paths;
  for (const auto& entry : fs::directory_iterator(kImages)) {
    if (entry.path().extension() == ".png") paths.push_back(entry.path());
  }
  std::sort(paths.begin(), paths.end());
  return paths;
}

// Foreground = grey value > 127, as 0/1.
cv::Mat load_mask(const fs::path& path) {
  const cv::Mat grey = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
  if (grey.empty()) return grey;
  cv::Mat mask;
  cv::threshold(grey, mask, 127, 1, cv::THRESH_BINARY);
  return mask;
}

bool same(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::countNonZero(a != b) == 0;
}

TEST(RleReferenceImages, RoundTripEveryImage) {
  const auto paths = reference_images();
  if (paths.empty()) GTEST_SKIP() << "no reference images in " << kImages << " (POMNET_SHARED_DIR)";
  for (const auto& path : paths) {
    SCOPED_TRACE(path.filename().string());
    const cv::Mat mask = load_mask(path);
    ASSERT_FALSE(mask.empty()) << "cannot read " << path;
    EXPECT_GT(cv::countNonZero(mask), 0);
    for (Mode mode : {Mode::plain_runs, Mode::row_relative, Mode::automatic}) {
      const auto bytes = encode_mat(mask, mode);
      ASSERT_TRUE(bytes.ok()) << bytes.error();
      const auto back = decode_mat(*bytes, mask.cols, mask.rows);
      ASSERT_TRUE(back.ok()) << back.error();
      EXPECT_TRUE(same(*back, mask));
      // 0/255 input encodes to the same bytes as 0/1
      EXPECT_EQ(*encode_mat(mask * 255, mode), *bytes);
    }
  }
}

TEST(RleReferenceImages, ResizedDecodeEqualsCvResizeNearest) {
  const auto paths = reference_images();
  if (paths.empty()) GTEST_SKIP() << "no reference images in " << kImages << " (POMNET_SHARED_DIR)";
  const cv::Size sizes[] = {{640, 480}, {80, 60}, {100, 75}, {320, 240}, {40, 30}};
  for (const auto& path : paths) {
    const cv::Mat mask = load_mask(path);
    ASSERT_FALSE(mask.empty());
    const auto bytes = encode_mat(mask);
    ASSERT_TRUE(bytes.ok());
    for (const cv::Size& size : sizes) {
      cv::Mat expected;
      cv::resize(mask, expected, size, 0, 0, cv::INTER_NEAREST);
      const auto got = decode_mat_resized(*bytes, mask.cols, mask.rows, size);
      ASSERT_TRUE(got.ok()) << got.error();
      EXPECT_TRUE(same(*got, expected)) << path.filename() << " -> " << size;
    }
  }
}

// cv::resize(INTER_NEAREST) samples floor(x * src / dst) too (in floating
// point); on these size pairs it agrees with the exact integer rule.
TEST(RleCv, ResizedDecodeEqualsCvResizeOnAssortedSizes) {
  std::mt19937 rng(3);
  const int sizes[][4] = {{640, 480, 160, 120}, {160, 120, 640, 480}, {640, 480, 320, 240},
                          {640, 480, 100, 75},  {100, 75, 640, 480},  {57, 31, 20, 90},
                          {1280, 720, 160, 90}, {33, 33, 66, 99},     {64, 64, 63, 65}};
  for (const auto& s : sizes) {
    cv::Mat mask(s[1], s[0], CV_8UC1);
    cv::randu(mask, 0, 2);
    cv::rectangle(mask, cv::Rect(s[0] / 4, s[1] / 5, s[0] / 3, s[1] / 2), 1, cv::FILLED);
    const auto bytes = encode_mat(mask);
    ASSERT_TRUE(bytes.ok());
    cv::Mat expected;
    cv::resize(mask, expected, cv::Size(s[2], s[3]), 0, 0, cv::INTER_NEAREST);
    const auto got = decode_mat_resized(*bytes, s[0], s[1], cv::Size(s[2], s[3]));
    ASSERT_TRUE(got.ok()) << got.error();
    EXPECT_TRUE(same(*got, expected)) << s[0] << "x" << s[1] << " -> " << s[2] << "x" << s[3];
  }
}

TEST(RleCv, EncodesRoisAndRejectsOtherTypes) {
  cv::Mat big(50, 70, CV_8UC1, cv::Scalar(0));
  cv::circle(big, cv::Point(35, 25), 15, 200, cv::FILLED);
  const cv::Mat roi = big(cv::Rect(10, 5, 40, 30));
  ASSERT_FALSE(roi.isContinuous());
  const auto bytes = encode_mat(roi);
  ASSERT_TRUE(bytes.ok());
  const auto back = decode_mat(*bytes, 40, 30, 200);
  ASSERT_TRUE(back.ok());
  EXPECT_TRUE(same(*back, roi));

  const auto colour = encode_mat(cv::Mat(4, 4, CV_8UC3, cv::Scalar(0, 0, 0)));
  ASSERT_FALSE(colour.ok());
  EXPECT_NE(colour.error().find("CV_8UC1"), std::string::npos);
  const auto empty = encode_mat(cv::Mat());
  ASSERT_TRUE(empty.ok());
  EXPECT_TRUE(decode_mat(*empty, 0, 0).ok());
}

TEST(RleCv, DecodeErrorsPassThrough) {
  const std::vector<std::uint8_t> truncated{0x00, 0x05};
  const auto back = decode_mat(truncated, 4, 2);
  ASSERT_FALSE(back.ok());
  EXPECT_NE(back.error().find("truncated"), std::string::npos) << back.error();
  EXPECT_FALSE(decode_mat(truncated, -1, 2).ok());
  EXPECT_FALSE(decode_mat_resized(truncated, 4, 2, cv::Size(2, 1)).ok());
}

}  // namespace
}  // namespace pomnet::rle
