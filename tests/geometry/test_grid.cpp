#include <cmath>

#include <gtest/gtest.h>

#include "pomnet/geometry/grid.hpp"

namespace pomnet::geometry {
namespace {

config::Grid make_grid(double sx, double sy, double cell, double ox = 0, double oy = 0) {
  config::Grid g;
  g.set_size_x(sx);
  g.set_size_y(sy);
  g.set_cell_size(cell);
  g.set_origin_x(ox);
  g.set_origin_y(oy);
  return g;
}

TEST(Grid, CellCountsRoundUpButNotOnExactMultiples) {
  const Grid paper = grid_from_config(make_grid(7.1, 6.9, 0.2));
  EXPECT_EQ(paper.cells_x, 36);
  EXPECT_EQ(paper.cells_y, 35);
  EXPECT_EQ(paper.count(), 1260);
  // Exact multiples may land a hair off the integer in doubles.
  const Grid exact = grid_from_config(make_grid(7.0, 0.6, 0.2));
  EXPECT_EQ(exact.cells_x, 35);
  EXPECT_EQ(exact.cells_y, 3);
}

TEST(Grid, CellCentresAreRowMajorFromTheOrigin) {
  const Grid g = grid_from_config(make_grid(1.0, 0.6, 0.2, -1.0, 2.0));
  ASSERT_EQ(g.cells_x, 5);
  ASSERT_EQ(g.cells_y, 3);
  EXPECT_NEAR(g.cell_centre(0).x(), -0.9, 1e-12);
  EXPECT_NEAR(g.cell_centre(0).y(), 2.1, 1e-12);
  EXPECT_NEAR(g.cell_centre(4).x(), -0.1, 1e-12);  // last of the first row
  EXPECT_NEAR(g.cell_centre(5).x(), -0.9, 1e-12);  // first of the second row
  EXPECT_NEAR(g.cell_centre(5).y(), 2.3, 1e-12);
  EXPECT_EQ(g.index(2, 1), 7);
}

TEST(Grid, CellAtInvertsCellCentreForEveryCell) {
  const Grid g = grid_from_config(make_grid(7.1, 6.9, 0.2, 0.5, -0.5));
  for (int k = 0; k < g.count(); ++k) {
    const auto c = g.cell_centre(k);
    ASSERT_EQ(g.cell_at(c.x(), c.y()), k);
    // Anywhere inside the cell, not only the centre.
    ASSERT_EQ(g.cell_at(c.x() - 0.099, c.y() + 0.099), k);
  }
}

TEST(Grid, CellAtIsHalfOpenAndRejectsOutside) {
  const Grid g = grid_from_config(make_grid(1.0, 1.0, 0.5));
  EXPECT_EQ(g.cell_at(0.0, 0.0), 0);    // lower edges belong to the cell
  EXPECT_EQ(g.cell_at(0.5, 0.0), 1);    // an inner edge to the next cell
  EXPECT_EQ(g.cell_at(0.999, 0.999), 3);
  EXPECT_EQ(g.cell_at(1.0, 0.2), std::nullopt);  // upper edge outside
  EXPECT_EQ(g.cell_at(-0.001, 0.2), std::nullopt);
  EXPECT_EQ(g.cell_at(0.2, -0.001), std::nullopt);
  EXPECT_EQ(g.cell_at(0.2, 5.0), std::nullopt);
  EXPECT_EQ(g.cell_at(std::nan(""), 0.2), std::nullopt);
  EXPECT_EQ(g.cell_at(1e300, 0.2), std::nullopt);
}

}  // namespace
}  // namespace pomnet::geometry
