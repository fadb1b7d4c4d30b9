#pragma once
// Rendering one camera of a scene.
//
// At construction the static room is ray-cast once per pixel: walls, floor
// and ceiling with procedural textures (carpet tiles, paint, a door, a
// whiteboard, a window), furniture boxes, lit by two ceiling lights with hard
// shadows and ambient light, vignetting; all through the camera's lens
// distortion (each captured pixel's ray comes from undistorting it). The same
// pass stores the depth (camera z) of the nearest furniture per pixel, for the
// captured image and for the undistorted POM view.
//
// Per frame, body parts are drawn far to near (painter's order over all the
// people's parts); a part's pixels are kept where it is nearer than the
// furniture there (a z-buffer with one depth per part). The colour frame gets
// the lighting gain and sensor noise; the mask is the same people drawn in the
// undistorted POM view, 255 where a person is visible, else 0.

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "pomnet/geometry/camera_model.hpp"
#include "pomnet/sim/scene.hpp"
#include "pomnet/sim/world.hpp"

namespace pomnet::sim {

class CameraRenderer {
 public:
  CameraRenderer(const Scene& scene, std::size_t camera_index);

  const geometry::CameraModel& camera() const { return camera_; }
  // The lit, textured, distorted empty room (CV_8UC3, image size).
  const cv::Mat& background() const { return background_; }
  // Nearest furniture depth (camera z, m; +inf where none), CV_32F, captured
  // image size and POM view size.
  const cv::Mat& furniture_depth_image() const { return depth_image_; }
  const cv::Mat& furniture_depth_view() const { return depth_view_; }

  // The captured colour frame. gain: lighting factor (1 = nominal);
  // noise_index picks one of the precomputed sensor noise patterns.
  void render_colour(const std::vector<BodyPart>& parts, double gain, std::uint64_t noise_index,
                     cv::Mat& out) const;
  // The ideal silhouette mask in the POM view (CV_8UC1, 0 / 255).
  void render_mask(const std::vector<BodyPart>& parts, cv::Mat& out) const;

 private:
  template <typename Project, typename Write>
  void draw_parts(const std::vector<BodyPart>& parts, const cv::Mat& depth, cv::Mat& scratch,
                  Project project, Write write) const;

  geometry::CameraModel camera_;
  cv::Mat background_;
  cv::Mat depth_image_;
  cv::Mat depth_view_;
  std::vector<cv::Mat> noise_plus_;
  std::vector<cv::Mat> noise_minus_;
  // Per-call scratch masks: a renderer is used by one thread at a time.
  mutable cv::Mat scratch_image_;
  mutable cv::Mat scratch_view_;
};

// The lighting gain of camera c at time t (s): 1 + drift * (0.8 sin(2 pi t /
// period + phase_c) + 0.2 sin(2 pi t / (0.37 period) + 2 phase_c)).
double lighting_gain(const Scene& scene, std::size_t camera_index, double t);

}  // namespace pomnet::sim
