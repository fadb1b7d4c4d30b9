#pragma once
// People from a probability map, by one of two rules:
//   components  the cells above a threshold, grouped into connected
//               components (8-adjacency by default: cells touching by a
//               corner are one person, as a diagonal step of a person between
//               two cells produces; 4-adjacency on request), each component
//               one person at the probability-weighted mean of its cells;
//   mass peaks  the probability mass within a radius: from each cell in
//               decreasing probability (a seed), a mean shift moves a disc of
//               that radius to the probability-weighted centre of the cells
//               inside it; when their mass (the sum of their P) exceeds the
//               least mass of a person, they are one person, at that centre,
//               and their probability is used up (set to 0 for the later
//               seeds). Where POM spreads a person over neighbouring cells
//               (seen by few cameras, or far), no cell may pass 0.5 while
//               their mass is about 1; two people closer than two radii are
//               still two seeds, each with the disc around its own cell.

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

struct MassPeakParams {
  double radius = 0.5;    // metres
  double min_mass = 0.5;  // a peak's mass must exceed this
};

// The mass-peak rule on the same inputs (centres on a regular grid);
// detections come in the order of their seeds, total_probability their
// mass, peak_probability and peak_cell the most probable of their cells.
// Errors: as extract_detections, and a radius or least mass that is not
// positive and finite.
Result<std::vector<Detection>> extract_mass_peaks(std::span<const double> probability, int cells_x, int cells_y,
                                                  std::span<const Point2> centres,
                                                  const MassPeakParams& params = {});

}  // namespace pomnet::pom
