#pragma once
// Which UWB tag each track wears, decided from the tag's readings over time.
//
// Evidence: for every (tag, track) pair a score L, the log-likelihood ratio of
// the tag's readings under "the tag is on this track" against "it is not"
// (sequential probability ratio test, Wald 1945, with forgetting):
//   per reading z (standard error sigma), with the track's position predicted
//   at the reading's time as N(mu, P):
//     g   = N(z; mu, P + sigma^2 I)                 the track's own tag
//     u   = outlier_density_per_m2                  anybody else's / nowhere
//     l   = ln((1 - eps) g + eps u) - ln u          eps = outlier_probability
//   so a wild reading (NLOS) costs at most ln(eps) and a reading that fits
//   gains ln(g / u). Between sets L <- L * 2^(-dt / half_life_s); L is kept in
//   [score_min, score_max], so old agreement cannot outvote new disagreement
//   for long, and a track with no readings at all drifts back to 0.
// Decision (each set, over the tracks that may wear a tag):
//   bind     an unbound tag to its best track when L_best >= bind_score and
//            L_best - L_second >= bind_margin (clearly ahead);
//   keep     through dropouts: without readings L only decays towards 0,
//            which stays above release_score;
//   move     to another track j when L_j >= bind_score and
//            L_j - L_bound >= bind_margin;
//   release  when L_bound < release_score (readings persistently disagree).
// One tag per track: when two tags want the same track the higher score wins.
// Confidence of a binding: the posterior of "on this track" among "on track
// k" for every candidate k and "on none", with equal priors:
//   exp(L_b) / (1 + sum_k exp(L_k)), in [0, 1].

#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "pomnet/track/kalman.hpp"

namespace pomnet::track {

struct TagBindingParams {
  double outlier_density_per_m2 = 0.02;  // u: uniform over a 50 m^2 room
  double outlier_probability = 0.05;     // eps: share of a tag's readings that are wild
  double half_life_s = 3.0;              // forgetting: evidence halves in this time
  double score_min = -10.0;              // L is clamped to [score_min, score_max]
  double score_max = 20.0;
  double bind_score = 8.0;     // about 2 readings that fit well (each ~ +4 at sigma 0.15 m)
  double bind_margin = 4.0;    // ahead of the second best by a likelihood ratio of e^4 = 55
  double release_score = 0.0;  // a bound tag whose L falls below this is released
  double min_sigma_m = 0.05;   // a reading's sigma is at least this
};

class TagBinder {
 public:
  explicit TagBinder(TagBindingParams params = {});

  // Forgetting over dt_s seconds (dt_s <= 0: nothing).
  void decay(double dt_s);

  // The evidence l of one reading at z (standard error sigma) for a track
  // whose position at the reading's time is `predicted`.
  double log_likelihood_ratio(const Gaussian2& predicted, const Vec2& z, double sigma) const;
  void add_evidence(const std::string& tag, std::uint64_t track, double llr);

  // Forgets a deleted track: its scores, and its tag's binding.
  void remove_track(std::uint64_t track);

  // Binds, keeps, moves or releases every tag (see above). `bindable`: the
  // ids of the tracks that may wear a tag now, ascending.
  void decide(std::span<const std::uint64_t> bindable);

  struct Binding {
    std::string tag;
    double confidence = 0;
  };
  // After decide(): the tag a track wears, or nullptr.
  const Binding* binding_of(std::uint64_t track) const;
  // The track a tag is bound to, if any.
  std::optional<std::uint64_t> track_of(const std::string& tag) const;
  // The score L of a pair (0 when it has no evidence).
  double score(const std::string& tag, std::uint64_t track) const;

  void clear();

 private:
  struct TagState {
    std::vector<std::pair<std::uint64_t, double>> scores;  // by track id, ascending
    std::optional<std::uint64_t> bound;
  };
  static double score_in(const TagState& t, std::uint64_t track);

  TagBindingParams params_;
  std::map<std::string, TagState> tags_;
  std::unordered_map<std::uint64_t, Binding> by_track_;
};

}  // namespace pomnet::track
