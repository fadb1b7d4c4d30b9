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
//
// The scene's lamps (Scene::lamps) light the static room. When a light event
// moves a lamp's level, the room is relit per frame from each lamp's stored
// share of the light (cached while the levels hold still), and the people
// are scaled by the change of the light at their parts. With person shadows
// on, each person's shadow from each shadow-casting lamp (shadows.hpp) is
// filled, blurred into a soft edge (Shadows.softness at the person's depth)
// and multiplies the floor and wall pixels under it, before the people are
// drawn over it; furniture, the ceiling and the masks are untouched.

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "pomnet/geometry/camera_model.hpp"
#include "pomnet/sim/scene.hpp"
#include "pomnet/sim/shadows.hpp"
#include "pomnet/sim/world.hpp"

namespace pomnet::sim {

// The light of one frame for one camera.
struct FrameLighting {
  double gain = 1.0;  // lighting drift x global level x auto-exposure gain
  // Per Scene::lamps; empty: every lamp at its time-0 level.
  std::vector<double> lamp_levels;
};

// What a captured pixel shows (CameraRenderer::surface()).
enum SurfaceKind : unsigned char {
  kFloor = 0,
  kCeiling = 1,
  kWallX0 = 2,  // walls x = x0, x = x1, y = y0, y = y1
  kWallX1 = 3,
  kWallY0 = 4,
  kWallY1 = 5,
  kFurniture = 6,
  kNothing = 7,
};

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

  // What each captured pixel shows (SurfaceKind), CV_8UC1.
  const cv::Mat& surface() const { return surface_; }
  // The mean grey level (0.114 B + 0.587 G + 0.299 R) of the empty room at
  // gain 1 with the lamps at these levels (empty: their time-0 levels),
  // saturation ignored for changed levels.
  double mean_grey(const std::vector<double>& lamp_levels = {}) const;

  // The captured colour frame. gain: lighting factor (1 = nominal);
  // noise_index picks one of the precomputed sensor noise patterns.
  void render_colour(const std::vector<BodyPart>& parts, double gain, std::uint64_t noise_index,
                     cv::Mat& out) const;
  void render_colour(const std::vector<BodyPart>& parts, const FrameLighting& light,
                     std::uint64_t noise_index, cv::Mat& out) const;
  // The ideal silhouette mask in the POM view (CV_8UC1, 0 / 255).
  void render_mask(const std::vector<BodyPart>& parts, cv::Mat& out) const;

 private:
  template <typename Project, typename Write>
  void draw_parts(const std::vector<BodyPart>& parts, const cv::Mat& depth, cv::Mat& scratch,
                  Project project, Write write) const;

  // The lamps' levels differ from their time-0 ones.
  bool relit(const std::vector<double>& lamp_levels) const;
  // The empty room with the lamps at these levels (cached).
  const cv::Mat& relit_background(const std::vector<double>& lamp_levels) const;
  // Light on a body part at these levels relative to the time-0 levels.
  double part_light_factor(const Eigen::Vector3d& p, const std::vector<double>& lamp_levels) const;
  void draw_shadows(const std::vector<BodyPart>& parts, const std::vector<double>& lamp_levels,
                    cv::Mat& out) const;

  geometry::CameraModel camera_;
  cv::Mat background_;
  cv::Mat depth_image_;
  cv::Mat depth_view_;
  cv::Mat surface_;
  // Lighting: the lamps, the ambient share, the room's grey sums (ambient
  // part, and per lamp at level 1) for mean_grey.
  std::vector<Lamp> lamps_;
  double ambient_ = 0.5;
  double grey_mean_ = 0;
  double ambient_grey_ = 0;
  std::vector<double> lamp_grey_;
  // For relighting (only when a light event moves a lamp): per pixel the
  // albedo (CV_64FC3), the vignetting (CV_64F) and each lamp's diffuse term
  // at level 1 (CV_64F).
  cv::Mat albedo_;
  cv::Mat vignette_;
  std::vector<cv::Mat> lamp_diffuse_;
  mutable std::vector<double> relit_levels_;
  mutable cv::Mat relit_;
  // Person shadows (unset: none).
  std::optional<ShadowSettings> shadows_;
  std::unique_ptr<ShadowProjector> projector_;
  mutable std::vector<cv::Mat> shadow_alpha_;  // per lamp, CV_8UC1, image size
  mutable cv::Mat shadow_scratch_;             // the reduced-resolution fill
  mutable cv::Mat shadow_up_;                  // scaled back up
  mutable std::vector<int> soften_line_;
  mutable std::vector<std::vector<cv::Point2d>> outline_scratch_;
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
