#pragma once
// The online tracker of one room: one update() per solved frame set, no added
// delay (every set returns the tracks as of that set).
//
// Method: global-nearest-neighbour multi-target tracking (Blackman & Popoli,
// "Design and Analysis of Modern Tracking Systems", 1999, ch. 6-7), as SORT
// does it (Bewley et al., "Simple Online and Realtime Tracking", ICIP 2016)
// with a Mahalanobis gate in place of SORT's IoU:
//  * each track is a constant-velocity Kalman filter on the floor
//    (kalman.hpp) measured by the POM detections' positions; a detection of
//    mass m has variance detection_sigma_m^2 / clamp(m, min_mass_weight, 1);
//  * association: one Hungarian assignment (hungarian.hpp) per set, cost the
//    negative log-likelihood d^2 + ln det S of the detection given the
//    track's prediction, gated by d^2 <= gate_chi2 and a distance of at most
//    gate_max_m; confirmed and lost tracks are assigned first, tentative ones
//    take what is left (so a phantom cannot steal a person's detection);
//    a confirmed or lost track wearing a tag with a fresh reading adds the
//    detection's squared distance to that reading, normalised by their
//    variances and capped at tag_assoc_cap, so tags keep identities apart
//    where people cross;
//  * births with hysteresis (M-of-N confirmation logic, Blackman & Popoli
//    6.2): a detection that no track takes starts a tentative track, which is
//    confirmed once it has been hit in confirm_hits of its last
//    confirm_window sets and deleted as soon as it no longer can be;
//  * deaths with hysteresis: a confirmed track not hit for lost_after_s is
//    reported lost (it keeps predicting and can be re-acquired, same id),
//    and is deleted after delete_after_s without a detection;
//  * tags: TagBinder (tag_binder.hpp) accumulates each (tag, track) pair's
//    evidence from the readings and binds, keeps, moves or releases tags;
//    a track wearing a tag that is not detected in a set is updated with the
//    tag's reading of that set when it passes the same gate
//    (tag_updates_position), which keeps it on the person through a POM miss.
//
// Times are parameters: set_time_ns and the readings' time_ns (UTC ns).

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "pomnet/status.hpp"
#include "pomnet/track/tag_binder.hpp"

namespace pomnet::track {

// A detection of one set: position (m) and its probability mass (POM's
// total probability of the detection, about 1 for a clear person).
struct Observation {
  double x = 0;
  double y = 0;
  double mass = 1;
};

// One UWB reading of a tag, as the gateway reports it.
struct TagObservation {
  std::string tag;
  double x = 0;
  double y = 0;
  double sigma = 0.15;  // reported standard error, m
  std::int64_t time_ns = 0;
};

enum class TrackState { tentative, confirmed, lost };
const char* to_string(TrackState s);

struct Track {
  std::uint64_t id = 0;  // unique per Tracker, from 1, never reused
  double x = 0;
  double y = 0;
  double vx = 0;
  double vy = 0;
  double sigma_m = 0;  // position standard error: sqrt of the covariance's larger eigenvalue
  TrackState state = TrackState::tentative;
  std::string tag;            // the tag it wears; empty when none
  double tag_confidence = 0;  // of that binding, [0, 1]; 0 when none
  double age_s = 0;           // since its birth
  double since_seen_s = 0;    // since its last detection (0 when detected in this set)
};

struct TrackerParams {
  // Motion and measurement.
  double accel_noise = 1.0;         // q, m^2/s^3: white-noise acceleration of a walker
  double detection_sigma_m = 0.15;  // standard error of a detection of mass 1
  double min_mass_weight = 0.25;    // a low-mass detection's variance is at most 4x
  double min_mass = 0.2;            // detections of lower mass are ignored
  double birth_sigma_v = 1.0;       // m/s, a new track's velocity standard error
  // Association.
  double gate_chi2 = 9.21;  // chi-square, 2 dof, 99 %
  double gate_max_m = 2.0;  // and no farther than this from the prediction
  // Births.
  int confirm_hits = 3;                 // M ...
  int confirm_window = 5;               // ... of the last N sets (N <= 32)
  double birth_min_mass = 0.5;          // a detection starts a track only with this mass
  double birth_min_separation_m = 0.4;  // nor closer than this to an existing track
  // Deaths.
  double lost_after_s = 0.2;    // confirmed -> lost after this long without a detection
  double delete_after_s = 2.0;  // deleted after this long without a detection
  // Tags.
  TagBindingParams binding;
  double tag_max_age_s = 0.5;        // readings older than this (vs the set) are not used
  double tag_speed_mps = 1.5;        // a reading dt old is widened by (speed * dt)^2
  double tag_assoc_cap = 9.21;       // cap of the tag term of the association cost
  bool tag_updates_position = true;  // an undetected tagged track follows its tag
};

// Empty when the parameters are usable; otherwise names the first bad one.
Status check(const TrackerParams& p);

struct TrackerStats {
  std::uint64_t sets = 0;
  std::uint64_t ignored_sets = 0;          // older than the previous set
  std::uint64_t ignored_observations = 0;  // non-finite, or mass below min_mass
  std::uint64_t ignored_readings = 0;      // non-finite, or older than tag_max_age_s
  std::uint64_t births = 0;
  std::uint64_t confirmations = 0;
  std::uint64_t deletions = 0;
  std::uint64_t tag_updates = 0;  // position updates from a worn tag's reading
};

class Tracker {
 public:
  // Throws std::invalid_argument when check(params) fails.
  explicit Tracker(TrackerParams params = {});
  ~Tracker();
  // Movable; a moved-from Tracker may only be destroyed or assigned to.
  Tracker(Tracker&&) noexcept;
  Tracker& operator=(Tracker&&) noexcept;

  // One solved frame set: its time, its detections, and the tag readings
  // received since the previous set (any order; each used once). Returns
  // every live track (tentative, confirmed and lost), ascending id. A set
  // older than the previous one is ignored (counted in stats()) and the
  // previous tracks are returned.
  const std::vector<Track>& update(std::int64_t set_time_ns,
                                   std::span<const Observation> detections,
                                   std::span<const TagObservation> readings);

  const std::vector<Track>& tracks() const;
  const TrackerStats& stats() const;
  const TrackerParams& params() const;
  const TagBinder& binder() const;
  // Forgets every track and tag (ids keep counting up).
  void reset();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pomnet::track
