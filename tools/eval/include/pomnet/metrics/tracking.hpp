#pragma once
// Tracking metrics: a tracker's output (tracks with ids and tags, per frame)
// against the ground truth (people with their tags, per frame).
//
// CLEAR MOT (Bernardin & Stiefelhagen, "Evaluating Multiple Object Tracking
// Performance: The CLEAR MOT Metrics", EURASIP JIVP 2008), per radius r:
//  * frame by frame, the previous frame's correspondences (person, track)
//    are kept while both are present and within r of each other; the
//    remaining people and tracks are matched one-to-one within r by a
//    Hungarian assignment that first maximises the pairs, then minimises
//    their total distance (as the CLEAR detection metrics here);
//  * an ID switch: a person matched to a track other than the one it was
//    last matched to (in any earlier frame, as py-motmetrics counts them);
//  * MOTA = 1 - (FN + FP + IDSW) / truth points;
//    MOTP = the mean distance of the matched pairs (m; the paper's
//    definition for positions on the floor);
//  * fragmentations: per person, the times its matching is interrupted (a
//    run of unmatched frames between two matched ones; Li, Huang & Nevatia,
//    CVPR 2009, as MOTChallenge's FM); mostly tracked / partially tracked /
//    mostly lost: people matched in >= 80 %, 20..80 %, < 20 % of their frames.
// ID measures (Ristani, Solera, Zou, Cucchiara & Tomasi, "Performance
// Measures and a Data Set for Multi-Target, Multi-Camera Tracking", ECCV
// 2016 workshops): every person's whole trajectory is matched to at most one
// track's (Hungarian, maximising the frames in which the pair is within r:
// the ID true positives IDTP); IDFN = truth points - IDTP, IDFP = track
// points - IDTP; IDP = IDTP / track points, IDR = IDTP / truth points,
// IDF1 = 2 IDTP / (truth points + track points).
// Tag-id accuracy: among the CLEAR-matched (person, track) pairs whose track
// wears a tag (is bound), the share where it is the person's tag; coverage:
// the share of matched pairs whose track is bound.
//
// Only frames of the truth are scored; track rows in other frames are
// counted as ignored. Which track states are scored: confirmed always,
// lost and tentative on request.

#include <string>
#include <vector>

#include "pomnet/metrics/types.hpp"
#include "pomnet/status.hpp"

namespace pomnet::metrics {

struct TrackEvalOptions {
  std::vector<double> radii_m{0.5, 1.0};
  bool include_lost = false;
  bool include_tentative = false;
};

struct MotScore {
  double radius_m = 0;
  long tp = 0;  // matched pairs
  long fp = 0;
  long fn = 0;
  long id_switches = 0;
  long fragmentations = 0;
  double distance_sum = 0;
  double mota = 0;
  double motp_m = 0;
  long mostly_tracked = 0;
  long partially_tracked = 0;
  long mostly_lost = 0;
  long idtp = 0;
  long idfp = 0;
  long idfn = 0;
  double idp = 0;
  double idr = 0;
  double idf1 = 0;
  long tag_bound = 0;    // matched pairs whose track wears a tag
  long tag_correct = 0;  // ... the person's tag
  double tag_accuracy = 0;
  double tag_coverage = 0;
};

struct TrackEvaluation {
  std::string label;
  long frames = 0;
  long truth_points = 0;
  long track_points = 0;         // scored rows
  long ignored_points = 0;       // rows in no truth frame, or of a state not scored
  long people = 0;               // distinct persons in the truth
  long tracks = 0;               // distinct track ids scored
  std::vector<MotScore> scores;  // one per radius
};

// Errors: a radius that is not positive.
Result<TrackEvaluation> evaluate_tracks(const GroundTruth& truth,
                                        const std::vector<TrackPoint>& tracks,
                                        const TrackEvalOptions& options);

}  // namespace pomnet::metrics
