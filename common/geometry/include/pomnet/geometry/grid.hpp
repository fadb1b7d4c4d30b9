#pragma once
// The ground-plane grid of POM cells (room frame: z up, floor at z = 0).
// Cell k = iy * cells_x + ix covers [origin_x + ix*cell_size, origin_x +
// (ix+1)*cell_size) x [origin_y + iy*cell_size, ...), half-open.

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "pomnet/config/room.pb.h"

namespace pomnet::geometry {

struct Grid {
  double origin_x = 0;
  double origin_y = 0;
  double cell_size = 1;
  int cells_x = 0;
  int cells_y = 0;

  int count() const { return cells_x * cells_y; }
  int index(int ix, int iy) const { return iy * cells_x + ix; }
  // Centre of cell k (0 <= k < count()), metres in the room frame.
  Eigen::Vector2d cell_centre(int k) const;
  // The cell containing (x, y), or nullopt outside the grid.
  std::optional<int> cell_at(double x, double y) const;
};

// cells_x = ceil(size_x / cell_size - 1e-9), likewise y (room.proto), so the
// grid covers the whole room and 7.0 / 0.2 gives 35, not 36. The config must
// have been validated (sizes and cell size > 0).
Grid grid_from_config(const config::Grid& grid);

// Whether (x, y) lies inside a floor region's polygon (even-odd rule; a
// point on an edge may fall either way).
bool inside(const config::FloorRegion& region, double x, double y);
// Per cell of the grid: whether its centre lies in a region of that kind.
std::vector<bool> cells_in_regions(const Grid& grid, const config::Room& room, config::FloorRegion::Kind kind);

}  // namespace pomnet::geometry
