#include "pomnet/geometry/view_mapper.hpp"

#include <algorithm>
#include <string>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace pomnet::geometry {
namespace {

std::string size_text(cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

}  // namespace

ViewMapper::ViewMapper(const CameraModel& camera, cv::Size processing, bool undistort)
    : image_size_(camera.image_width(), camera.image_height()),
      processing_size_(processing.empty() ? cv::Size(camera.view_width(), camera.view_height()) : processing),
      view_size_(camera.view_width(), camera.view_height()) {
  const cv::Mat distortion = camera.distortion_cv();
  remap_ = undistort && !distortion.empty() && cv::countNonZero(distortion) > 0;
  if (!remap_) return;
  cv::Mat K = camera.camera_matrix_cv();
  const double sx = static_cast<double>(processing_size_.width) / image_size_.width;
  const double sy = static_cast<double>(processing_size_.height) / image_size_.height;
  K.at<double>(0, 0) *= sx;
  K.at<double>(0, 1) *= sx;
  K.at<double>(0, 2) = (K.at<double>(0, 2) + 0.5) * sx - 0.5;
  K.at<double>(1, 1) *= sy;
  K.at<double>(1, 2) = (K.at<double>(1, 2) + 0.5) * sy - 0.5;
  cv::initUndistortRectifyMap(K, distortion, cv::Mat(), K, processing_size_, CV_16SC2, map1_, map2_);
}

void ViewMapper::to_processing(const cv::Mat& image, cv::Mat& scratch, cv::Mat& out) const {
  const cv::Mat* shrunk = &image;
  if (image.size() != processing_size_) {
    cv::resize(image, scratch, processing_size_, 0, 0, cv::INTER_AREA);
    shrunk = &scratch;
  }
  if (remap_) {
    cv::remap(*shrunk, out, map1_, map2_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  } else {
    out = *shrunk;  // shares the buffer; no copy
  }
}

void ViewMapper::processing_to_view(const cv::Mat& processing_mask, cv::Mat& view) const {
  if (processing_mask.size() == view_size_) {
    view = processing_mask;
    return;
  }
  cv::resize(processing_mask, view, view_size_, 0, 0, cv::INTER_AREA);
  cv::threshold(view, view, 127, 255, cv::THRESH_BINARY);
}

cv::Mat ViewMapper::mask_to_view(const cv::Mat& image_mask) const {
  cv::Mat binary;
  cv::compare(image_mask, 0, binary, cv::CMP_GT);  // 0 / 255
  cv::Mat scratch, processed;
  to_processing(binary, scratch, processed);
  // Shrinking and the bilinear remap give grey edges: majority again.
  cv::threshold(processed, processed, 127, 255, cv::THRESH_BINARY);
  cv::Mat view;
  processing_to_view(processed, view);
  return view;
}

std::vector<std::uint8_t> ViewMapper::valid_view() const {
  if (!remap_) return {};
  // A white image through the same steps: a pixel that is not white took
  // part of its value from outside the captured image.
  const cv::Mat white(image_size_, CV_8UC1, cv::Scalar(255));
  cv::Mat scratch, processed;
  to_processing(white, scratch, processed);
  cv::Mat view = processed;
  if (processed.size() != view_size_) cv::resize(processed, view, view_size_, 0, 0, cv::INTER_AREA);
  std::vector<std::uint8_t> valid(static_cast<std::size_t>(view_size_.area()));
  bool all = true;
  for (int y = 0; y < view.rows; ++y) {
    const std::uint8_t* row = view.ptr<std::uint8_t>(y);
    for (int x = 0; x < view.cols; ++x) {
      const bool filled = row[x] >= 254;
      valid[static_cast<std::size_t>(y) * view.cols + x] = filled ? 1 : 0;
      all = all && filled;
    }
  }
  if (all) valid.clear();
  return valid;
}

Result<std::vector<std::uint8_t>> valid_view_region(const CameraModel& camera, bool from_undistortion,
                                                    const cv::Mat& user_mask) {
  const ViewMapper mapper(camera);
  std::vector<std::uint8_t> valid = from_undistortion ? mapper.valid_view() : std::vector<std::uint8_t>{};
  if (user_mask.empty()) return valid;
  if (user_mask.type() != CV_8UC1) return Status::error("valid mask: must be an 8-bit one-channel image");
  cv::Mat view;
  if (user_mask.size() == mapper.view_size()) {
    view = user_mask;
  } else if (user_mask.size() == mapper.image_size()) {
    view = mapper.mask_to_view(user_mask);
  } else {
    return Status::error("valid mask: " + size_text(user_mask.size()) + " image fits neither the " +
                         size_text(mapper.view_size()) + " view nor the " + size_text(mapper.image_size()) +
                         " captured image");
  }
  if (valid.empty()) valid.assign(static_cast<std::size_t>(mapper.view_size().area()), 1);
  bool all = true;
  for (int y = 0; y < view.rows; ++y) {
    const std::uint8_t* row = view.ptr<std::uint8_t>(y);
    for (int x = 0; x < view.cols; ++x) {
      auto& v = valid[static_cast<std::size_t>(y) * view.cols + x];
      v = v && row[x] != 0 ? 1 : 0;
      all = all && v;
    }
  }
  if (all) valid.clear();
  return valid;
}

}  // namespace pomnet::geometry
