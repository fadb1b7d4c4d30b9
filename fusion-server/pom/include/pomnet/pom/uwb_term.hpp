#pragma once
// The non-visual (UWB) term of the seed's eq. 4-6, in the form the solver adds
// to each cell's log ratio (Frame::constant_term):
//   term_k = log(alpha * max_t G_t(x_k, y_k) + beta)  (= -R_s(k))
//   G_t(x, y) = exp(-((x - x_t)^2 + (y - y_t)^2) / (2 sigma_t^2)) / (2 pi sigma_t^2)
// computed in log space (no overflow for tiny sigma, no underflow trouble far
// from every tag). Positive near a tag (pushes towards "occupied"), log(beta)
// far from every tag.
//
// Grid and readings: cells are given by their centres (metres, room frame; use
// geometry::Grid::cell_centre), so any grid works. A reading outside the grid
// still counts through its Gaussian's tail on the cells near the edge; one far
// outside leaves every cell at log(beta). With no readings at all there is no
// UWB information: every term is 0 (not log(beta)), so a tag system that is
// down does not push the whole map towards "empty".

#include <span>
#include <vector>

#include "pomnet/status.hpp"

namespace pomnet::pom {

struct Point2 {
  double x = 0;
  double y = 0;
};

struct TagReading {
  double x = 0;      // metres, room frame
  double y = 0;
  double sigma = 0;  // standard error of the position, metres, > 0
};

struct UwbTermParams {
  double alpha = 12;
  double beta = 0.5;
};

// Fills `out` (resized to cells.size()). Rejects, with a Status naming the
// reading or cell: NaN/inf coordinates, sigma <= 0 or not finite, alpha < 0,
// beta <= 0, non-finite parameters.
Status uwb_term(std::span<const Point2> cells, std::span<const TagReading> readings,
                const UwbTermParams& params, std::vector<double>& out);

}  // namespace pomnet::pom
