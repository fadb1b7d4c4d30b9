#pragma once
// From one captured frame to one run-length coded silhouette in the camera's
// POM view. Pure: OpenCV, the geometry and the RLE codec; no DDS, no logging.
//
// Steps, per frame:
//   1. check: 8-bit, 1/3/4 channels, exactly the camera's image size
//      (otherwise FrameError::kWrongSize / kCorrupt, nothing else changes);
//   2. shrink to the processing size (cv::resize INTER_AREA): full image,
//      half, or the POM view size (the default: the subtractor's cost goes
//      with the pixel count, and the silhouette is wanted at view size);
//   3. undistort at that size with cv::remap over fixed-point maps
//      (CV_16SC2) built once by cv::initUndistortRectifyMap(K', D, I, K', ...)
//      where K' is K scaled to the processing size (cv::resize convention):
//      new camera matrix = K, so the result is the undistorted image of
//      geometry::CameraModel, scaled, in which project_undistorted() holds.
//      Shrinking first makes the remap 4x cheaper at half size (measured
//      1.16 ms for a 640x480 remap against 0.32 ms for shrink + 320x240
//      remap). Skipped when the camera has no distortion.
//   4. background subtraction: MOG2 (default) or KNN, history and learning
//      rate configurable, shadow detection on and shadows (127) dropped by a
//      threshold at 200;
//   5. clean-up: morphological opening then closing (elliptic kernels, sizes
//      in processing pixels; 0 = off);
//   6. optional minimum blob area (connected components with stats, 8-connected,
//      area in view pixels): smaller blobs are erased;
//   7. resize to the POM view size (INTER_AREA then >= 128, i.e. majority)
//      unless already there;
//   8. run-length encode (pomnet::rle, automatic mode).
// The first `warmup_frames` frames only train the background model; their
// result says warm == false and carries no mask bytes.

#include <cstdint>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/video/background_segm.hpp>

#include "pomnet/geometry/camera_model.hpp"
#include "pomnet/geometry/view_mapper.hpp"
#include "pomnet/status.hpp"

namespace pomnet::edge_camera {

enum class Subtractor { kMog2, kKnn };
enum class ProcessingSize { kFull, kHalf, kView };
std::string_view to_string(Subtractor s);
std::string_view to_string(ProcessingSize s);
Result<Subtractor> parse_subtractor(std::string_view name);          // "mog2", "knn"
Result<ProcessingSize> parse_processing_size(std::string_view name);  // "full", "half", "view"

struct PipelineOptions {
  Subtractor subtractor = Subtractor::kMog2;
  int history = 500;            // frames of background memory (OpenCV's default)
  // MOG2 varThreshold (squared Mahalanobis distance, OpenCV default 16) or KNN
  // dist2Threshold (OpenCV default 400); <= 0 takes that default.
  double threshold = 0;
  // Background model learning rate in [0, 1]; negative: automatic, OpenCV's
  // schedule (1 / min(2 n, history)) during warm-up, then 1 / history.
  double learning_rate = -1;
  int warmup_frames = 25;       // frames that only train the model
  bool undistort = true;        // false: the frames are already undistorted
  ProcessingSize processing_size = ProcessingSize::kView;
  int open_size = 3;            // opening kernel, processing pixels; 0 = none
  int close_size = 5;           // closing kernel, processing pixels; 0 = none
  int min_blob_area = 0;        // view pixels; 0 = keep every blob
};
// One line naming the bad option, or ok.
Status validate(const PipelineOptions& options);

enum class FrameError { kNone, kCorrupt, kWrongSize };
std::string_view to_string(FrameError e);  // "corrupt_frame", "wrong_size"

struct PipelineResult {
  FrameError error = FrameError::kNone;
  std::string detail;   // for an error: what was wrong
  bool warm = false;    // false during warm-up: nothing to publish
  // The view-size mask, CV_8UC1 0/255 (valid until the next process()).
  cv::Mat view_mask;
  std::vector<std::uint8_t> rle;  // pomnet RLE of view_mask (warm frames only)
  int foreground_pixels = 0;
};

class Pipeline {
 public:
  // Builds the undistortion maps and the subtractor. Fails on bad options.
  static Result<Pipeline> create(const geometry::CameraModel& camera, const PipelineOptions& options);

  // Runs the steps above on one frame. Reuses internal buffers: call from one
  // thread.
  PipelineResult process(const cv::Mat& frame);

  // The last frame after undistortion, at processing size (for overlays).
  const cv::Mat& last_undistorted() const { return small_; }
  int view_width() const { return view_size_.width; }
  int view_height() const { return view_size_.height; }
  cv::Size image_size() const { return image_size_; }
  cv::Size processing_size() const { return mapper_.processing_size(); }
  std::uint64_t frames_processed() const { return processed_; }
  const PipelineOptions& options() const { return options_; }

 private:
  Pipeline() = default;
  PipelineOptions options_;
  cv::Size image_size_, view_size_;
  geometry::ViewMapper mapper_;  // steps 2-3 and 7
  cv::Ptr<cv::BackgroundSubtractor> subtractor_;
  cv::Mat open_kernel_, close_kernel_;
  // Buffers reused frame to frame.
  cv::Mat bgr_, undistorted_, small_, foreground_, mask_, view_, labels_, stats_, centroids_;
  std::uint64_t processed_ = 0;
};

}  // namespace pomnet::edge_camera
