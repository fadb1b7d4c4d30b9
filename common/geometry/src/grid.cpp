#include "pomnet/geometry/grid.hpp"

#include <cmath>

namespace pomnet::geometry {

Eigen::Vector2d Grid::cell_centre(int k) const {
  const int ix = k % cells_x;
  const int iy = k / cells_x;
  return {origin_x + (ix + 0.5) * cell_size, origin_y + (iy + 0.5) * cell_size};
}

std::optional<int> Grid::cell_at(double x, double y) const {
  const double fx = std::floor((x - origin_x) / cell_size);
  const double fy = std::floor((y - origin_y) / cell_size);
  if (!(fx >= 0 && fy >= 0 && fx < cells_x && fy < cells_y)) return std::nullopt;  // also NaN
  return index(static_cast<int>(fx), static_cast<int>(fy));
}

Grid grid_from_config(const config::Grid& grid) {
  Grid g;
  g.origin_x = grid.origin_x();
  g.origin_y = grid.origin_y();
  g.cell_size = grid.cell_size();
  g.cells_x = static_cast<int>(std::ceil(grid.size_x() / grid.cell_size() - 1e-9));
  g.cells_y = static_cast<int>(std::ceil(grid.size_y() / grid.cell_size() - 1e-9));
  return g;
}

bool inside(const config::FloorRegion& region, double x, double y) {
  const int n = region.polygon_size() / 2;
  bool in = false;
  for (int i = 0, j = n - 1; i < n; j = i++) {
    const double xi = region.polygon(2 * i), yi = region.polygon(2 * i + 1);
    const double xj = region.polygon(2 * j), yj = region.polygon(2 * j + 1);
    if ((yi > y) != (yj > y) && x < (xj - xi) * (y - yi) / (yj - yi) + xi) in = !in;
  }
  return in;
}

std::vector<bool> cells_in_regions(const Grid& grid, const config::Room& room, config::FloorRegion::Kind kind) {
  std::vector<bool> in(static_cast<std::size_t>(grid.count()), false);
  for (const auto& region : room.floor_regions()) {
    if (region.kind() != kind) continue;
    for (int k = 0; k < grid.count(); ++k) {
      const Eigen::Vector2d c = grid.cell_centre(k);
      if (inside(region, c.x(), c.y())) in[static_cast<std::size_t>(k)] = true;
    }
  }
  return in;
}

}  // namespace pomnet::geometry
