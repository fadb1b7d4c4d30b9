#pragma once
// The seed paper's localization metrics (section IV-E) and the CLEAR
// multi-object detection metrics (MODA, MODP, precision, recall).
//
// The seed's rules, as implemented here (our literal reading of IV-E):
//  * Camera-based POM (no identity; kind Pom): every detection belongs to its
//    closest ground-truth point and every ground-truth point to its closest
//    detection. A detection whose closest ground-truth point is farther than
//    the inlier threshold (1 m) is a phantom. A ground-truth point whose
//    closest detection is farther than the threshold, or that has no detection
//    in its frame, is a missing detection. When a frame has both phantoms and
//    missing detections they are assumed to correspond to each other: per
//    frame, min(phantoms, missing) pairs become inaccurate detections and are
//    no longer counted as phantoms or missing. Which phantom pairs with which
//    missing point is the assignment of least total distance (Hungarian).
//  * UWB (identity given; kind Uwb): each ground-truth point is matched to the
//    reading of its own tag nearest in time within a window. No reading: a
//    missing detection. A reading farther than the threshold: an inaccurate
//    detection. Phantoms cannot occur (reported as not applicable).
//  * The error of a ground-truth point is the distance to its detection: its
//    closest detection when within the threshold, its paired phantom when
//    inaccurate, its tag's reading for UWB. Missing points and unpaired
//    phantoms have no error. "Inliers only" keeps the errors <= threshold.
//  * The b-bound (95 %, 99 %) is the smallest error e such that at least a
//    fraction b of the errors are <= e: sorted[ceil(b n) - 1]. std is the
//    population standard deviation (divide by n).
//
// CLEAR metrics, per frame, over ground-truth points and detections (for UWB
// the readings chosen above), with a one-to-one Hungarian assignment that
// first maximizes the number of pairs within the radius r and then minimizes
// their total distance: TP the pairs, FP = detections - TP, FN = truth - TP;
// MODA = 1 - (sum FN + sum FP) / sum truth; MODP = sum over pairs of
// (1 - d / r) / sum TP (as in WILDTRACK / MVDet); precision = TP / (TP + FP);
// recall = TP / (TP + FN).

#include <cstdint>
#include <string>
#include <vector>

#include "pomnet/metrics/types.hpp"
#include "pomnet/status.hpp"

namespace pomnet::metrics {

enum class EstimateKind { Pom, Uwb };

enum class MatchBy {
  Frame,  // a detection belongs to the truth frame of the same number
  Time,   // to the truth frame nearest its time_ns within time_tolerance_s
};

struct EvalOptions {
  double inlier_threshold_m = 1.0;
  std::vector<double> clear_radii_m{0.5, 1.0};
  double uwb_window_s = 0.5;  // a truth point's tag reading nearest in time within +- this
  MatchBy match = MatchBy::Frame;
  double time_tolerance_s = 0.02;  // for MatchBy::Time
  double min_probability = 0.0;    // detections with p below this are ignored
};

// The seed's counts and errors of one frame, from nearest matching.
struct FrameScore {
  int truth = 0;
  int detections = 0;
  int hits = 0;
  int phantoms = 0;  // after pairing
  int missing = 0;   // after pairing
  int inaccurate = 0;
  std::vector<double> errors;  // hits' distances, then the inaccurate pairs' distances
};
FrameScore score_frame_nearest(const std::vector<Point2>& truth,
                               const std::vector<Point2>& detections, double threshold_m);

struct ClearCounts {
  long tp = 0;
  long fp = 0;
  long fn = 0;
  double closeness = 0;  // sum over pairs of (1 - d / r)
};
ClearCounts clear_frame(const std::vector<Point2>& truth, const std::vector<Point2>& detections,
                        double radius_m);

struct ClearScore {
  double radius_m = 0;
  ClearCounts counts;
  double moda = 0;
  double modp = 0;
  double precision = 0;
  double recall = 0;
};
ClearScore finish_clear(double radius_m, const ClearCounts& counts);

struct ErrorStats {
  std::size_t count = 0;
  double mean = 0;
  double std = 0;
  double bound95 = 0;
  double bound99 = 0;
};
// The b-bound of sorted errors (see above); 0 when empty.
double error_bound(const std::vector<double>& sorted, double fraction);
ErrorStats error_stats(const std::vector<double>& errors);

struct Evaluation {
  std::string label;
  EstimateKind kind = EstimateKind::Pom;
  long frames = 0;
  long truth_points = 0;
  long detections = 0;          // detections (or chosen readings) in scored frames
  long ignored_detections = 0;  // in no truth frame, or below min_probability
  std::vector<double> errors;   // sorted ascending
  ErrorStats all;
  ErrorStats inliers;
  long hits = 0;
  long phantoms = 0;  // always 0 for Uwb (not applicable)
  long missing = 0;
  long inaccurate = 0;
  std::vector<ClearScore> clear;  // one per EvalOptions::clear_radii_m
};

Result<Evaluation> evaluate_detections(const GroundTruth& truth,
                                       const std::vector<Detection>& detections,
                                       const EvalOptions& options);
Result<Evaluation> evaluate_uwb(const GroundTruth& truth, const std::vector<UwbSample>& readings,
                                const EvalOptions& options);

}  // namespace pomnet::metrics
