#pragma once
// POM rectangles: the box a standing person covers in a camera's POM view.
//
// The person is a vertical cylinder (PersonModel) standing on the ground
// point. Its top and bottom circles are sampled (RectangleOptions::samples
// points each, the first at angle 0 along +x), each sample is projected with
// the ideal pinhole (undistorted full image) and mapped to view pixels. The
// continuous box [u0, u1] x [v0, v1] of those points becomes the inclusive
// integer bounds of the pixels it overlaps (pixel i spans [i - 0.5, i + 0.5)):
//   xmin = floor(u0 + 0.5), xmax = ceil(u1 - 0.5)  (likewise y),
// then clipped to [0, view_width - 1] x [0, view_height - 1].
//
// Not visible when any sample point is not in front of the camera, or when
// nothing is left after clipping. A person whose feet (or head) are outside
// the view but who still covers part of it IS visible, with the clipped box:
// that is what the original POM's rectangles do (pom-reference/test.pom has
// boxes like "0 0 159 119" and 2-pixel slivers "158 0 159 119" at the view
// edges). RectangleOptions::require_foot_in_view drops those whose foot point
// falls outside the view instead.

#include <vector>

#include <Eigen/Core>

#include "pomnet/config/room.pb.h"
#include "pomnet/geometry/camera_model.hpp"
#include "pomnet/geometry/grid.hpp"
#include "pomnet/pom_rect.hpp"

namespace pomnet::geometry {

struct PersonModel {
  double height = 1.8;  // metres
  double width = 0.5;   // cylinder diameter, metres
};
PersonModel person_from_config(const config::PersonModel& person);

struct RectangleOptions {
  int samples = 16;                   // points on each circle, >= 3
  bool require_foot_in_view = false;  // see above
};

PomRect person_rectangle(const CameraModel& camera, const Eigen::Vector2d& ground_xy,
                         const PersonModel& person = {}, const RectangleOptions& options = {});

// [camera][cell] rectangles for every camera and grid cell (cell centres).
std::vector<std::vector<PomRect>> pom_rectangles(const std::vector<CameraModel>& cameras,
                                                 const Grid& grid, const PersonModel& person = {},
                                                 const RectangleOptions& options = {});
// The same for a room description (grid, cameras, person model). The room
// must be valid (as load_room returns it): throws std::invalid_argument with
// the camera's message otherwise.
std::vector<std::vector<PomRect>> pom_rectangles(const config::Room& room,
                                                 const RectangleOptions& options = {});

}  // namespace pomnet::geometry
