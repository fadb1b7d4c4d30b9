#include "pomnet/track/tag_binder.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace pomnet::track {

TagBinder::TagBinder(TagBindingParams params) : params_(params) {}

void TagBinder::decay(double dt_s) {
  if (!(dt_s > 0)) return;
  const double f = std::exp2(-dt_s / params_.half_life_s);
  for (auto it = tags_.begin(); it != tags_.end();) {
    auto& scores = it->second.scores;
    for (auto& [id, l] : scores) l *= f;
    // Pairs whose evidence has faded are dropped (0 is "no evidence").
    std::erase_if(scores, [](const auto& s) { return std::abs(s.second) < 1e-3; });
    if (scores.empty() && !it->second.bound) {
      it = tags_.erase(it);
    } else {
      ++it;
    }
  }
}

double TagBinder::log_likelihood_ratio(const Gaussian2& predicted, const Vec2& z,
                                       double sigma) const {
  const double s = std::max(sigma, params_.min_sigma_m);
  const Mat2 cov = predicted.cov + Mat2::Identity() * (s * s);
  const Vec2 r = z - predicted.mean;
  const double d2 = r.dot(cov.inverse() * r);
  const double g = std::exp(-0.5 * d2) / (2.0 * std::numbers::pi * std::sqrt(cov.determinant()));
  const double u = params_.outlier_density_per_m2;
  const double eps = params_.outlier_probability;
  return std::log((1.0 - eps) * g + eps * u) - std::log(u);
}

void TagBinder::add_evidence(const std::string& tag, std::uint64_t track, double llr) {
  auto& scores = tags_[tag].scores;
  auto it = std::lower_bound(scores.begin(), scores.end(), track,
                             [](const auto& s, std::uint64_t id) { return s.first < id; });
  if (it == scores.end() || it->first != track) it = scores.insert(it, {track, 0.0});
  it->second = std::clamp(it->second + llr, params_.score_min, params_.score_max);
}

void TagBinder::remove_track(std::uint64_t track) {
  for (auto& [tag, t] : tags_) {
    std::erase_if(t.scores, [&](const auto& s) { return s.first == track; });
    if (t.bound == track) t.bound.reset();
  }
  by_track_.erase(track);
}

double TagBinder::score_in(const TagState& t, std::uint64_t track) {
  auto it = std::lower_bound(t.scores.begin(), t.scores.end(), track,
                             [](const auto& s, std::uint64_t id) { return s.first < id; });
  return it != t.scores.end() && it->first == track ? it->second : 0.0;
}

double TagBinder::score(const std::string& tag, std::uint64_t track) const {
  auto it = tags_.find(tag);
  return it == tags_.end() ? 0.0 : score_in(it->second, track);
}

void TagBinder::decide(std::span<const std::uint64_t> bindable) {
  auto is_bindable = [&](std::uint64_t id) {
    return std::binary_search(bindable.begin(), bindable.end(), id);
  };
  struct Proposal {
    TagState* tag;
    const std::string* name;
    std::uint64_t track;
    double score;
  };
  std::vector<Proposal> proposals;
  for (auto& [name, t] : tags_) {
    if (t.bound && !is_bindable(*t.bound)) t.bound.reset();
    std::optional<std::uint64_t> best;
    double l_best = -INFINITY, l_second = -INFINITY;
    for (std::uint64_t id : bindable) {
      const double l = score_in(t, id);
      if (l > l_best) {
        l_second = l_best;
        l_best = l;
        best = id;
      } else if (l > l_second) {
        l_second = l;
      }
    }
    std::optional<std::uint64_t> want;
    if (t.bound) {
      const double l_bound = score_in(t, *t.bound);
      if (best && *best != *t.bound && l_best >= params_.bind_score &&
          l_best - l_bound >= params_.bind_margin) {
        want = best;
      } else if (l_bound >= params_.release_score) {
        want = t.bound;
      }
    } else if (best && l_best >= params_.bind_score && l_best - l_second >= params_.bind_margin) {
      want = best;
    }
    t.bound.reset();
    if (want) proposals.push_back({&t, &name, *want, score_in(t, *want)});
  }
  // One tag per track: the highest score first (ties: the tag's name).
  std::sort(proposals.begin(), proposals.end(), [](const Proposal& a, const Proposal& b) {
    return a.score != b.score ? a.score > b.score : *a.name < *b.name;
  });
  by_track_.clear();
  for (const auto& p : proposals) {
    if (by_track_.contains(p.track)) continue;
    p.tag->bound = p.track;
    // Posterior of this track among all candidates and "none" (log-sum-exp).
    double m = 0;
    for (std::uint64_t id : bindable) m = std::max(m, score_in(*p.tag, id));
    double denom = std::exp(-m);
    for (std::uint64_t id : bindable) denom += std::exp(score_in(*p.tag, id) - m);
    by_track_[p.track] = Binding{*p.name, std::exp(p.score - m) / denom};
  }
}

const TagBinder::Binding* TagBinder::binding_of(std::uint64_t track) const {
  auto it = by_track_.find(track);
  return it == by_track_.end() ? nullptr : &it->second;
}

std::optional<std::uint64_t> TagBinder::track_of(const std::string& tag) const {
  auto it = tags_.find(tag);
  return it == tags_.end() ? std::nullopt : it->second.bound;
}

void TagBinder::clear() {
  tags_.clear();
  by_track_.clear();
}

}  // namespace pomnet::track
