#include "pomnet/metrics/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <unordered_map>

#include "pomnet/metrics/hungarian.hpp"

namespace pomnet::metrics {
namespace {

double dist(const Point2& a, const Point2& b) { return std::hypot(a.x - b.x, a.y - b.y); }

// Least-distance one-to-one pairing of two point sets (min(a, b) pairs).
std::vector<int> pair_points(const std::vector<Point2>& a, const std::vector<Point2>& b,
                             double disallowed_above, double disallowed_cost) {
  CostMatrix m;
  m.rows = static_cast<int>(a.size());
  m.cols = static_cast<int>(b.size());
  m.cost.resize(a.size() * b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (std::size_t j = 0; j < b.size(); ++j) {
      const double d = dist(a[i], b[j]);
      m.cost[i * b.size() + j] = d > disallowed_above ? disallowed_cost : d;
    }
  }
  auto result = hungarian(m);
  // Costs are finite and sizes consistent by construction.
  return result.ok() ? result.value().row_to_col : std::vector<int>(a.size(), -1);
}

}  // namespace

std::size_t GroundTruth::point_count() const {
  std::size_t n = 0;
  for (const auto& f : frames) n += f.points.size();
  return n;
}

FrameScore score_frame_nearest(const std::vector<Point2>& truth,
                               const std::vector<Point2>& detections, double threshold_m) {
  FrameScore s;
  s.truth = static_cast<int>(truth.size());
  s.detections = static_cast<int>(detections.size());
  std::vector<Point2> phantoms;
  for (const auto& d : detections) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& g : truth) best = std::min(best, dist(d, g));
    if (best > threshold_m) phantoms.push_back(d);
  }
  std::vector<Point2> missing;
  for (const auto& g : truth) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& d : detections) best = std::min(best, dist(d, g));
    if (best > threshold_m) {
      missing.push_back(g);
    } else {
      ++s.hits;
      s.errors.push_back(best);
    }
  }
  if (!phantoms.empty() && !missing.empty()) {
    const double inf = std::numeric_limits<double>::infinity();
    const auto pairs = pair_points(missing, phantoms, inf, 0);
    for (std::size_t i = 0; i < missing.size(); ++i) {
      if (pairs[i] < 0) continue;
      ++s.inaccurate;
      s.errors.push_back(dist(missing[i], phantoms[pairs[i]]));
    }
  }
  s.phantoms = static_cast<int>(phantoms.size()) - s.inaccurate;
  s.missing = static_cast<int>(missing.size()) - s.inaccurate;
  return s;
}

ClearCounts clear_frame(const std::vector<Point2>& truth, const std::vector<Point2>& detections,
                        double radius_m) {
  ClearCounts c;
  if (!truth.empty() && !detections.empty()) {
    // A pair beyond the radius costs more than any set of allowed pairs, so
    // the assignment first maximizes the allowed pairs, then minimizes distance.
    const double big = radius_m * static_cast<double>(std::min(truth.size(), detections.size()) + 1) + 1.0;
    const auto pairs = pair_points(truth, detections, radius_m, big);
    for (std::size_t i = 0; i < truth.size(); ++i) {
      if (pairs[i] < 0) continue;
      const double d = dist(truth[i], detections[pairs[i]]);
      if (d > radius_m) continue;
      ++c.tp;
      c.closeness += radius_m > 0 ? 1.0 - d / radius_m : 1.0;
    }
  }
  c.fp = static_cast<long>(detections.size()) - c.tp;
  c.fn = static_cast<long>(truth.size()) - c.tp;
  return c;
}

ClearScore finish_clear(double radius_m, const ClearCounts& counts) {
  ClearScore s;
  s.radius_m = radius_m;
  s.counts = counts;
  const double n_truth = static_cast<double>(counts.tp + counts.fn);
  const double n_det = static_cast<double>(counts.tp + counts.fp);
  s.moda = n_truth > 0 ? 1.0 - static_cast<double>(counts.fn + counts.fp) / n_truth : 0.0;
  s.modp = counts.tp > 0 ? counts.closeness / static_cast<double>(counts.tp) : 0.0;
  s.precision = n_det > 0 ? static_cast<double>(counts.tp) / n_det : 0.0;
  s.recall = n_truth > 0 ? static_cast<double>(counts.tp) / n_truth : 0.0;
  return s;
}

double error_bound(const std::vector<double>& sorted, double fraction) {
  if (sorted.empty()) return 0;
  const double n = static_cast<double>(sorted.size());
  // The tiny slack keeps e.g. 0.95 * 20 = 19 from becoming 19.000000000000004.
  auto k = static_cast<std::size_t>(std::ceil(fraction * n - 1e-9));
  k = std::clamp<std::size_t>(k, 1, sorted.size());
  return sorted[k - 1];
}

ErrorStats error_stats(const std::vector<double>& errors) {
  ErrorStats s;
  s.count = errors.size();
  if (errors.empty()) return s;
  std::vector<double> sorted = errors;
  std::sort(sorted.begin(), sorted.end());
  double sum = 0;
  for (double e : sorted) sum += e;
  s.mean = sum / static_cast<double>(sorted.size());
  double sq = 0;
  for (double e : sorted) sq += (e - s.mean) * (e - s.mean);
  s.std = std::sqrt(sq / static_cast<double>(sorted.size()));
  s.bound95 = error_bound(sorted, 0.95);
  s.bound99 = error_bound(sorted, 0.99);
  return s;
}

namespace {

Status check_options(const EvalOptions& o) {
  if (!(o.inlier_threshold_m > 0)) return Status::error("inlier threshold must be > 0");
  for (double r : o.clear_radii_m) {
    if (!(r > 0)) return Status::error("CLEAR radius must be > 0");
  }
  if (!(o.uwb_window_s >= 0)) return Status::error("UWB window must be >= 0");
  if (!(o.time_tolerance_s >= 0)) return Status::error("time tolerance must be >= 0");
  return Status::ok_status();
}

// Adds one frame's CLEAR counts at every radius to the running totals.
void add_clear_frame(const std::vector<Point2>& truth, const std::vector<Point2>& detections,
                     const EvalOptions& o, std::vector<ClearCounts>& clear) {
  for (std::size_t r = 0; r < clear.size(); ++r) {
    const ClearCounts c = clear_frame(truth, detections, o.clear_radii_m[r]);
    clear[r].tp += c.tp;
    clear[r].fp += c.fp;
    clear[r].fn += c.fn;
    clear[r].closeness += c.closeness;
  }
}

void finish(Evaluation& e, const EvalOptions& o, const std::vector<ClearCounts>& clear) {
  std::sort(e.errors.begin(), e.errors.end());
  e.all = error_stats(e.errors);
  std::vector<double> inl;
  for (double x : e.errors) {
    if (x <= o.inlier_threshold_m) inl.push_back(x);
  }
  e.inliers = error_stats(inl);
  for (std::size_t i = 0; i < o.clear_radii_m.size(); ++i) {
    e.clear.push_back(finish_clear(o.clear_radii_m[i], clear[i]));
  }
}

std::vector<Point2> positions(const TruthFrame& f) {
  std::vector<Point2> out;
  out.reserve(f.points.size());
  for (const auto& p : f.points) out.push_back(p.pos);
  return out;
}

}  // namespace

Result<Evaluation> evaluate_detections(const GroundTruth& truth,
                                       const std::vector<Detection>& detections,
                                       const EvalOptions& options) {
  if (auto st = check_options(options); !st.ok()) return st;
  Evaluation e;
  e.kind = EstimateKind::Pom;
  // Detections per truth frame index.
  std::vector<std::vector<Point2>> per_frame(truth.frames.size());
  std::unordered_map<std::int64_t, std::size_t> index_of_frame;
  index_of_frame.reserve(truth.frames.size() * 2);
  for (std::size_t i = 0; i < truth.frames.size(); ++i) index_of_frame[truth.frames[i].frame] = i;
  std::vector<std::pair<TimeNs, std::size_t>> by_time;
  if (options.match == MatchBy::Time) {
    for (std::size_t i = 0; i < truth.frames.size(); ++i) by_time.emplace_back(truth.frames[i].time_ns, i);
    std::sort(by_time.begin(), by_time.end());
  }
  const TimeNs tol = seconds_to_ns(options.time_tolerance_s);
  for (const auto& d : detections) {
    if (d.p < options.min_probability) {
      ++e.ignored_detections;
      continue;
    }
    std::size_t idx = truth.frames.size();
    if (options.match == MatchBy::Frame) {
      if (d.frame < 0) {
        return Status::error("a detection has no frame number; use time matching");
      }
      if (auto it = index_of_frame.find(d.frame); it != index_of_frame.end()) idx = it->second;
    } else if (!by_time.empty()) {
      auto it = std::lower_bound(by_time.begin(), by_time.end(),
                                 std::make_pair(d.time_ns, std::size_t{0}));
      TimeNs best = std::numeric_limits<TimeNs>::max();
      for (auto c : {it, it == by_time.begin() ? it : std::prev(it)}) {
        if (c == by_time.end()) continue;
        const TimeNs dt = c->first > d.time_ns ? c->first - d.time_ns : d.time_ns - c->first;
        if (dt < best) {
          best = dt;
          idx = c->second;
        }
      }
      if (best > tol) idx = truth.frames.size();
    }
    if (idx == truth.frames.size()) {
      ++e.ignored_detections;
      continue;
    }
    per_frame[idx].push_back(d.pos);
  }
  std::vector<ClearCounts> clear(options.clear_radii_m.size());
  for (std::size_t i = 0; i < truth.frames.size(); ++i) {
    const auto gt = positions(truth.frames[i]);
    const auto& dets = per_frame[i];
    FrameScore s = score_frame_nearest(gt, dets, options.inlier_threshold_m);
    ++e.frames;
    e.truth_points += s.truth;
    e.detections += s.detections;
    e.hits += s.hits;
    e.phantoms += s.phantoms;
    e.missing += s.missing;
    e.inaccurate += s.inaccurate;
    e.errors.insert(e.errors.end(), s.errors.begin(), s.errors.end());
    add_clear_frame(gt, dets, options, clear);
  }
  finish(e, options, clear);
  return e;
}

Result<Evaluation> evaluate_uwb(const GroundTruth& truth, const std::vector<UwbSample>& readings,
                                const EvalOptions& options) {
  if (auto st = check_options(options); !st.ok()) return st;
  Evaluation e;
  e.kind = EstimateKind::Uwb;
  std::map<std::string, std::vector<const UwbSample*>> by_tag;
  for (const auto& r : readings) by_tag[r.tag].push_back(&r);
  for (auto& [tag, list] : by_tag) {
    std::stable_sort(list.begin(), list.end(),
                     [](const UwbSample* a, const UwbSample* b) { return a->time_ns < b->time_ns; });
  }
  const TimeNs window = seconds_to_ns(options.uwb_window_s);
  std::vector<ClearCounts> clear(options.clear_radii_m.size());
  for (const auto& f : truth.frames) {
    ++e.frames;
    std::vector<Point2> gt;
    std::vector<Point2> chosen;
    for (const auto& p : f.points) {
      ++e.truth_points;
      gt.push_back(p.pos);
      const UwbSample* best = nullptr;
      if (auto it = by_tag.find(p.tag); !p.tag.empty() && it != by_tag.end()) {
        const auto& list = it->second;
        auto pos = std::lower_bound(list.begin(), list.end(), f.time_ns,
                                    [](const UwbSample* s, TimeNs t) { return s->time_ns < t; });
        TimeNs best_dt = std::numeric_limits<TimeNs>::max();
        for (auto c : {pos, pos == list.begin() ? pos : std::prev(pos)}) {
          if (c == list.end()) continue;
          const TimeNs dt = (*c)->time_ns > f.time_ns ? (*c)->time_ns - f.time_ns
                                                      : f.time_ns - (*c)->time_ns;
          if (dt < best_dt) {
            best_dt = dt;
            best = *c;
          }
        }
        if (best_dt > window) best = nullptr;
      }
      if (best == nullptr) {
        ++e.missing;
        continue;
      }
      const Point2 r{best->x, best->y};
      chosen.push_back(r);
      const double d = std::hypot(r.x - p.pos.x, r.y - p.pos.y);
      e.errors.push_back(d);
      if (d > options.inlier_threshold_m) {
        ++e.inaccurate;
      } else {
        ++e.hits;
      }
    }
    e.detections += static_cast<long>(chosen.size());
    add_clear_frame(gt, chosen, options, clear);
  }
  finish(e, options, clear);
  return e;
}

}  // namespace pomnet::metrics
