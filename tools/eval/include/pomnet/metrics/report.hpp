#pragma once
// Presentation of evaluations: a text table laid out like the seed's Tables II
// and III (one column per system), the same numbers as CSV, and the error CDF
// as an SVG picture like the seed's Fig. 2 (panel a: all errors, panel b:
// inliers only; one curve per system); and the tracking table.

#include <string>
#include <vector>

#include "pomnet/metrics/metrics.hpp"
#include "pomnet/metrics/tracking.hpp"

namespace pomnet::metrics {

std::string format_table(const std::vector<Evaluation>& systems);
// Rows "metric,<label>,<label>...", one row per number of the table.
std::string format_csv(const std::vector<Evaluation>& systems);
// The tracking table (CLEAR MOT, ID measures, tag-id accuracy per radius;
// one column per system) and its numbers as CSV (fractions, not percent).
std::string format_tracks_table(const std::vector<TrackEvaluation>& systems);
std::string format_tracks_csv(const std::vector<TrackEvaluation>& systems);
std::string cdf_svg(const std::vector<Evaluation>& systems, double inlier_threshold_m);

}  // namespace pomnet::metrics
