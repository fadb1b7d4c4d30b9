#pragma once
// People from a probability map: the cells above a threshold, grouped into
// connected components (8-adjacency by default: cells touching by a corner
// are one person, as a diagonal step of a person between two cells produces;
// 4-adjacency on request), each component one person at the
// probability-weighted mean of its cell centres.

#include <span>
#include <vector>

#include "pomnet/pom/uwb_term.hpp"
#include "pomnet/status.hpp"

namespace pomnet::pom {

struct DetectionParams {
  double threshold = 0.5;       // cells with P > threshold
  bool eight_connected = true;  // false: 4-adjacency
};

struct Detection {
  Point2 position;               // probability-weighted centre, metres
  double peak_probability = 0;   // highest P in the component
  int peak_cell = -1;            // its cell (lowest index on ties)
  double total_probability = 0;  // sum of P over the component
  int nb_cells = 0;
};

// probability and centres: cells_x * cells_y values, cell k = iy * cells_x + ix
// (geometry::Grid's order). Detections come in order of their lowest cell.
// Errors: sizes that do not match, a probability outside [0, 1] or NaN.
Result<std::vector<Detection>> extract_detections(std::span<const double> probability, int cells_x,
                                                  int cells_y, std::span<const Point2> centres,
                                                  const DetectionParams& params = {});

}  // namespace pomnet::pom
