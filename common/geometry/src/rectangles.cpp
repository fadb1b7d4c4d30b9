#include "pomnet/geometry/rectangles.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace pomnet::geometry {

PersonModel person_from_config(const config::PersonModel& person) {
  return PersonModel{person.height(), person.width()};
}

namespace {

// Pixels a continuous [lo, hi] interval overlaps (pixel i spans
// [i - 0.5, i + 0.5)), clipped to [0, size - 1]; computed in double so that
// far-off points cannot overflow int.
bool pixel_span(double lo, double hi, int size, int& first, int& last) {
  const double f = std::max(std::floor(lo + 0.5), 0.0);
  const double l = std::min(std::ceil(hi - 0.5), static_cast<double>(size - 1));
  if (!(l >= f)) return false;
  first = static_cast<int>(f);
  last = static_cast<int>(l);
  return true;
}

}  // namespace

PomRect person_rectangle(const CameraModel& camera, const Eigen::Vector2d& ground_xy,
                         const PersonModel& person, const RectangleOptions& options) {
  const int n = std::max(options.samples, 3);
  const double radius = person.width / 2;
  double u0 = std::numeric_limits<double>::infinity(), v0 = u0;
  double u1 = -u0, v1 = -u0;
  for (int level = 0; level < 2; ++level) {
    const double z = level == 0 ? 0.0 : person.height;
    for (int i = 0; i < n; ++i) {
      const double a = 2 * std::numbers::pi * i / n;
      const Eigen::Vector3d p(ground_xy.x() + radius * std::cos(a), ground_xy.y() + radius * std::sin(a), z);
      const auto full = camera.project_undistorted(p);
      if (!full) return PomRect::not_visible();
      const Eigen::Vector2d v = camera.to_view(*full);
      u0 = std::min(u0, v.x());
      u1 = std::max(u1, v.x());
      v0 = std::min(v0, v.y());
      v1 = std::max(v1, v.y());
    }
  }
  if (options.require_foot_in_view) {
    const auto foot = camera.project_undistorted({ground_xy.x(), ground_xy.y(), 0.0});
    if (!foot) return PomRect::not_visible();
    const Eigen::Vector2d f = camera.to_view(*foot);
    if (!(f.x() >= -0.5 && f.x() < camera.view_width() - 0.5 && f.y() >= -0.5 &&
          f.y() < camera.view_height() - 0.5))
      return PomRect::not_visible();
  }
  PomRect r;
  if (!pixel_span(u0, u1, camera.view_width(), r.xmin, r.xmax) ||
      !pixel_span(v0, v1, camera.view_height(), r.ymin, r.ymax))
    return PomRect::not_visible();
  return r;
}

std::vector<std::vector<PomRect>> pom_rectangles(const std::vector<CameraModel>& cameras, const Grid& grid,
                                                 const PersonModel& person, const RectangleOptions& options) {
  std::vector<std::vector<PomRect>> out(cameras.size());
  for (std::size_t c = 0; c < cameras.size(); ++c) {
    out[c].resize(static_cast<std::size_t>(grid.count()));
    for (int k = 0; k < grid.count(); ++k)
      out[c][static_cast<std::size_t>(k)] = person_rectangle(cameras[c], grid.cell_centre(k), person, options);
  }
  return out;
}

std::vector<std::vector<PomRect>> pom_rectangles(const config::Room& room, const RectangleOptions& options) {
  auto cameras = cameras_from_config(room);
  if (!cameras) throw std::invalid_argument("pom_rectangles: " + cameras.error());
  if (!(room.grid().cell_size() > 0 && room.grid().size_x() > 0 && room.grid().size_y() > 0))
    throw std::invalid_argument("pom_rectangles: grid needs size_x, size_y and cell_size > 0");
  return pom_rectangles(*cameras, grid_from_config(room.grid()), person_from_config(room.person()), options);
}

}  // namespace pomnet::geometry
