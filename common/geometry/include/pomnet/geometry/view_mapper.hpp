#pragma once
// From the captured image to a camera's POM view, the one way the edge
// camera, the offline mode and the valid-pixel region all do it:
//   1. shrink to the processing size (cv::resize INTER_AREA) unless the
//      image is already that size;
//   2. undistort there with cv::remap (INTER_LINEAR, BORDER_CONSTANT 0) over
//      fixed-point maps from cv::initUndistortRectifyMap(K', D, I, K'), K'
//      being K scaled to the processing size by cv::resize's convention
//      (x' = (x + 0.5) s - 0.5; distortion acts on normalised coordinates
//      and does not change); skipped when the camera has no distortion;
//   3. for masks: back to the view size (INTER_AREA, then >= 128: majority).
// The undistorted view of a barrel-distorted camera has corners the captured
// image does not fill: valid_view() says which view pixels hold image.

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "pomnet/geometry/camera_model.hpp"
#include "pomnet/status.hpp"

namespace pomnet::geometry {

class ViewMapper {
 public:
  ViewMapper() = default;
  // processing: the size steps 1-2 run at; empty = the camera's view size.
  // undistort false skips step 2 (a view that is left distorted).
  explicit ViewMapper(const CameraModel& camera, cv::Size processing = {}, bool undistort = true);

  cv::Size image_size() const { return image_size_; }
  cv::Size processing_size() const { return processing_size_; }
  cv::Size view_size() const { return view_size_; }
  bool undistorts() const { return remap_; }

  // Steps 1-2 on a captured image (any type cv::remap takes), `scratch`
  // holding the shrunk image between them (kept by a caller that maps
  // frame after frame, so that nothing is allocated); `out` may share
  // `image`'s buffer when nothing is to be done.
  void to_processing(const cv::Mat& image, cv::Mat& scratch, cv::Mat& out) const;
  // A captured-image mask (8-bit, non-zero = foreground) to a view mask
  // (CV_8U, 0 / 255), steps 1-3.
  cv::Mat mask_to_view(const cv::Mat& image_mask) const;
  // A view-size mask from a processing-size one (step 3); `view` may share
  // the mask's buffer when the sizes are the same.
  void processing_to_view(const cv::Mat& processing_mask, cv::Mat& view) const;

  // The view pixels that the captured image fills wholly after steps 1-3,
  // row-major, 1 = evidence, 0 = blank (out of the captured image); empty
  // when every pixel is filled (no distortion, or a view that is all image).
  std::vector<std::uint8_t> valid_view() const;

 private:
  cv::Size image_size_, processing_size_, view_size_;
  bool remap_ = false;
  cv::Mat map1_, map2_;
};

// The valid-pixel region of a camera's view (see solver CameraView): the
// pixels the undistortion fills (when from_undistortion) and, when
// `user_mask` is not empty, those it marks as evidence (non-zero; 8-bit, one
// channel, at the view size or at the captured image size, then mapped as a
// mask by ViewMapper). Empty when every pixel is evidence. Fails on a user
// mask of another size, naming both sizes.
Result<std::vector<std::uint8_t>> valid_view_region(const CameraModel& camera, bool from_undistortion,
                                                    const cv::Mat& user_mask = {});

}  // namespace pomnet::geometry
