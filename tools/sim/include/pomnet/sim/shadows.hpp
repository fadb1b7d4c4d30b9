#pragma once
// Person shadows, geometry only: the outline, in a camera's captured image,
// of the shadow that a convex body part casts from a point light onto the
// room's floor and walls.
//
// Each of the part's points is projected from the light onto the surface's
// plane; the convex hull of those points (a central projection keeps
// convexity) is clipped to the surface's rectangle and to a frustum a little
// wider than the camera's field of view, its edges are cut into pieces of at
// most 10 cm, and the pieces' ends are projected through the lens distortion.
// A surface is skipped for a part that is not wholly between the light and
// it (e.g. a wall for a part level with the light).

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "pomnet/geometry/camera_model.hpp"
#include "pomnet/sim/world.hpp"

namespace pomnet::sim {

// The room's box: floor at z = 0 over [x0, x1] x [y0, y1], ceiling at z1.
struct RoomBox {
  double x0 = 0, y0 = 0, x1 = 1, y1 = 1, z1 = 2.7;
};

class ShadowProjector {
 public:
  // max_x, max_y: the largest |x / z| and |y / z| (camera frame) of a ray
  // through the captured image; outlines are clipped a little outside them.
  ShadowProjector(const geometry::CameraModel& camera, RoomBox room, double max_x, double max_y);

  // Appends the image outlines (captured-image pixels, closed polygons) of
  // the part's shadow from `light` on the floor and, when `walls`, on the
  // four walls.
  void outlines(const BodyPart& part, const Eigen::Vector3d& light, bool walls,
                std::vector<std::vector<cv::Point2d>>& out) const;

 private:
  struct Plane {
    Eigen::Vector3d n;
    double d;  // keeps n . p + d >= 0
  };
  geometry::CameraModel camera_;
  RoomBox room_;
  std::vector<Plane> frustum_;  // room frame
};

}  // namespace pomnet::sim
