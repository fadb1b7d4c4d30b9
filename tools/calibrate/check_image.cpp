// The check image of pomnet calibrate extrinsics: the floor grid and the
// points over a frame of the camera.
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <vector>

#include "calibrate.hpp"
#include "pomnet/geometry/grid.hpp"

namespace pomnet::tools::calibrate {
namespace {

cv::Point rounded(cv::Point2d p) {
  return {static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y))};
}

// Where a floor point appears in the captured image, or nullopt when it is
// behind the camera or well outside its field of view (there the distortion
// polynomial folds back and would draw lines that are not there).
std::optional<cv::Point2d> floor_pixel(const geometry::CameraModel& camera, double x, double y) {
  const Eigen::Vector3d p(x, y, 0);
  const auto ideal = camera.project_undistorted(p);
  if (!ideal) return std::nullopt;
  const double w = camera.image_width(), h = camera.image_height();
  if (ideal->x() < -0.25 * w || ideal->x() > 1.25 * w || ideal->y() < -0.25 * h ||
      ideal->y() > 1.25 * h)
    return std::nullopt;
  const auto px = camera.project(p);
  if (!px) return std::nullopt;
  return cv::Point2d(px->x(), px->y());
}

// A floor segment as a polyline of short pieces (lines bend with distortion).
void draw_floor_line(cv::Mat& img, const geometry::CameraModel& camera, cv::Point2d a,
                     cv::Point2d b, double step, const cv::Scalar& colour, int thickness) {
  const int n = std::max(2, static_cast<int>(std::ceil(cv::norm(b - a) / step)));
  std::optional<cv::Point2d> prev;
  for (int i = 0; i <= n; ++i) {
    const cv::Point2d p = a + (b - a) * (static_cast<double>(i) / n);
    const auto px = floor_pixel(camera, p.x, p.y);
    if (px && prev)
      cv::line(img, rounded(*prev * 16.0), rounded(*px * 16.0), colour, thickness, cv::LINE_AA, 4);
    prev = px;
  }
}

}  // namespace

void draw_check(cv::Mat& frame, const geometry::CameraModel& camera,
                const config::Grid& grid_config, const std::vector<PointPair>& points,
                const std::vector<cv::Point2d>& reprojected) {
  if (grid_config.size_x() > 0 && grid_config.size_y() > 0 && grid_config.cell_size() > 0) {
    const auto grid = geometry::grid_from_config(grid_config);
    const double s = grid.cell_size, x0 = grid.origin_x, y0 = grid.origin_y;
    const double x1 = x0 + grid.cells_x * s, y1 = y0 + grid.cells_y * s;
    const cv::Scalar cell_colour(0, 200, 255), border_colour(0, 255, 255);
    for (int ix = 0; ix <= grid.cells_x; ++ix) {
      const bool border = ix == 0 || ix == grid.cells_x;
      draw_floor_line(frame, camera, {x0 + ix * s, y0}, {x0 + ix * s, y1}, s / 8,
                      border ? border_colour : cell_colour, border ? 2 : 1);
    }
    for (int iy = 0; iy <= grid.cells_y; ++iy) {
      const bool border = iy == 0 || iy == grid.cells_y;
      draw_floor_line(frame, camera, {x0, y0 + iy * s}, {x1, y0 + iy * s}, s / 8,
                      border ? border_colour : cell_colour, border ? 2 : 1);
    }
  }
  const cv::Scalar measured(0, 255, 0), projected(0, 0, 255);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const cv::Point m = rounded(points[i].pixel);
    cv::circle(frame, m, 7, measured, 2, cv::LINE_AA);
    if (i < reprojected.size())
      cv::drawMarker(frame, rounded(reprojected[i]), projected, cv::MARKER_CROSS, 14, 2,
                     cv::LINE_AA);
    cv::putText(frame, std::to_string(i + 1), m + cv::Point(9, -9), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                measured, 1, cv::LINE_AA);
  }
}

}  // namespace pomnet::tools::calibrate
