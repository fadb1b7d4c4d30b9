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
//   4. background subtraction (front ends bgsub, hog+bgsub, dnn+bgsub):
//      BackgroundModel (background.hpp): MOG2 (default) or KNN with gain
//      compensation, shadows dropped (MOG2's label and a brightness-ratio /
//      chromaticity test), lighting changes detected (the frame is not
//      published, the model relearns), and selective update (people who
//      stand still stay foreground for still_seconds);
//   5. clean-up: morphological opening then closing (elliptic kernels, sizes
//      in processing pixels; 0 = off);
//   6. optional minimum blob area (connected components with stats, 8-connected,
//      area in view pixels): smaller blobs are erased; the cleaned mask is
//      what the background model does not learn (step 4's update);
//   7. resize to the POM view size (INTER_AREA then >= 128, i.e. majority)
//      unless already there;
//   8. people detector (front ends hog, dnn, hog+bgsub, dnn+bgsub; every
//      detect_every-th frame, boxes kept between): on the undistorted frame
//      at detect_scale times the image size; the boxes, grown by box_margin,
//      filled at view size are the silhouette (hog, dnn) or restrict it
//      (+bgsub: the AND of the two masks, i.e. the subtraction's silhouettes
//      inside detected people; moved chairs, relearn residue and reflections
//      away from people are cut);
//   9. run-length encode (pomnet::rle, automatic mode).
// Background front ends: the first `warmup_frames` frames only train the
// model, and so do the relearn_seconds after a lighting change; those
// results say warm == false (relearning == true after a lighting change) and
// carry no mask bytes. Detector-only front ends have no warm-up.

#include <cstdint>
#include <memory>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "pomnet/clock.hpp"
#include "pomnet/edge_camera/background.hpp"
#include "pomnet/edge_camera/detector.hpp"
#include "pomnet/edge_camera/pipeline_options.hpp"
#include "pomnet/geometry/camera_model.hpp"
#include "pomnet/geometry/view_mapper.hpp"
#include "pomnet/status.hpp"

namespace pomnet::edge_camera {

enum class FrameError { kNone, kCorrupt, kWrongSize, kDetector };
std::string_view to_string(FrameError e);  // "corrupt_frame", "wrong_size", "detector_failed"

struct PipelineResult {
  FrameError error = FrameError::kNone;
  std::string detail;   // for an error: what was wrong
  bool warm = false;    // false during warm-up and relearn: nothing to publish
  bool relearning = false;       // not warm because of a lighting change (this frame's or an earlier one's)
  bool lighting_change = false;  // this frame was found to be a lighting change
  // The view-size mask, CV_8UC1 0/255 (valid until the next process()).
  cv::Mat view_mask;
  std::vector<std::uint8_t> rle;  // pomnet RLE of view_mask (warm frames only)
  int foreground_pixels = 0;
  double gain = 1;               // background front ends: brightness ratio to the background
  std::size_t people_boxes = 0;  // detector front ends: boxes in the mask
};

class Pipeline {
 public:
  // Builds the undistortion maps, the background model and the detector of
  // the front end (`detector`, when given, instead of make_detector()'s).
  // Fails on bad options or a detector that cannot be made (one line).
  static Result<Pipeline> create(const geometry::CameraModel& camera, const PipelineOptions& options,
                                 std::unique_ptr<PeopleDetector> detector = nullptr);

  // Runs the steps above on one frame taken at capture_time_ns (the times of
  // still_seconds and relearn_seconds). Reuses internal buffers: call from
  // one thread.
  PipelineResult process(const cv::Mat& frame, TimeNs capture_time_ns);
  // The same, the frame's time being frames_processed() / options.fps.
  PipelineResult process(const cv::Mat& frame);

  // The last frame after undistortion, at processing size (for overlays).
  const cv::Mat& last_undistorted() const { return small_; }
  int view_width() const { return view_size_.width; }
  int view_height() const { return view_size_.height; }
  cv::Size image_size() const { return image_size_; }
  cv::Size processing_size() const { return mapper_.processing_size(); }
  std::uint64_t frames_processed() const { return processed_; }
  const PipelineOptions& options() const { return options_; }
  // The background model (background front ends).
  const BackgroundModel& background() const { return background_; }
  // The last detector boxes, in view pixels (detector front ends).
  const std::vector<PersonBox>& last_boxes() const { return view_boxes_; }

 private:
  Pipeline() = default;
  void clean_up();                                 // steps 5-6 on mask_
  Status detect(const cv::Mat& bgr);               // step 8 into boxes_mask_
  PipelineOptions options_;
  cv::Size image_size_, view_size_;
  geometry::ViewMapper mapper_;          // steps 2-3 and 7
  geometry::ViewMapper detect_mapper_;   // step 8's image (when not the processing image)
  bool detect_on_processing_ = false;
  BackgroundModel background_;
  std::unique_ptr<PeopleDetector> detector_;
  std::vector<PersonBox> view_boxes_;
  cv::Mat open_kernel_, close_kernel_;
  // Buffers reused frame to frame.
  cv::Mat bgr_, undistorted_, small_, mask_, view_, labels_, stats_, centroids_;
  cv::Mat detect_scratch_, detect_image_, boxes_mask_;
  std::uint64_t processed_ = 0;
};

}  // namespace pomnet::edge_camera
