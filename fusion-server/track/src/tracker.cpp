#include "pomnet/track/tracker.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>
#include <unordered_map>

#include "pomnet/track/hungarian.hpp"

namespace pomnet::track {
namespace {

// The cost of a pair the gate forbids: finite for the Hungarian solver, and
// never chosen, since every track has its own "no detection" column.
constexpr double kForbidden = 1e9;

struct Slot {
  std::uint64_t id = 0;
  ConstantVelocityKalman kf;
  TrackState state = TrackState::tentative;
  std::uint32_t history = 1;  // bit k: hit k sets ago (bit 0: this set)
  int sets = 1;               // sets since its birth, its birth's included
  std::int64_t born_ns = 0;
  std::int64_t last_hit_ns = 0;
  bool hit = false;       // detected in this set
  bool born_now = false;  // started in this set
};

struct Detection {
  Vec2 z;
  double var = 0;  // per axis, m^2
  double mass = 1;
};

struct Reading {
  Vec2 z;
  double sigma = 0;
  std::int64_t time_ns = 0;
};

double seconds(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }

double largest_eigenvalue(const Mat2& m) {
  const double h = 0.5 * (m(0, 0) + m(1, 1));
  const double d = 0.5 * (m(0, 0) - m(1, 1));
  return h + std::sqrt(d * d + m(0, 1) * m(1, 0));
}

}  // namespace

const char* to_string(TrackState s) {
  switch (s) {
    case TrackState::tentative:
      return "tentative";
    case TrackState::confirmed:
      return "confirmed";
    case TrackState::lost:
      return "lost";
  }
  return "?";
}

Status check(const TrackerParams& p) {
  auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  if (!positive(p.accel_noise)) return Status::error("accel_noise must be > 0");
  if (!positive(p.detection_sigma_m)) return Status::error("detection_sigma_m must be > 0");
  if (!(p.min_mass_weight > 0 && p.min_mass_weight <= 1)) {
    return Status::error("min_mass_weight must be in (0, 1]");
  }
  if (!std::isfinite(p.min_mass) || !std::isfinite(p.birth_min_mass)) {
    return Status::error("min_mass and birth_min_mass must be finite");
  }
  if (!positive(p.birth_sigma_v)) return Status::error("birth_sigma_v must be > 0");
  if (!positive(p.gate_chi2) || !positive(p.gate_max_m)) {
    return Status::error("gate_chi2 and gate_max_m must be > 0");
  }
  if (p.confirm_window < 1 || p.confirm_window > 32 || p.confirm_hits < 1 ||
      p.confirm_hits > p.confirm_window) {
    return Status::error("need 1 <= confirm_hits <= confirm_window <= 32");
  }
  if (!(p.birth_min_separation_m >= 0)) return Status::error("birth_min_separation_m must be >= 0");
  if (!(p.lost_after_s >= 0) || !(p.delete_after_s >= p.lost_after_s)) {
    return Status::error("need 0 <= lost_after_s <= delete_after_s");
  }
  if (!(p.tag_max_age_s >= 0) || !(p.tag_speed_mps >= 0) || !(p.tag_assoc_cap >= 0)) {
    return Status::error("tag_max_age_s, tag_speed_mps and tag_assoc_cap must be >= 0");
  }
  const auto& b = p.binding;
  if (!positive(b.outlier_density_per_m2)) {
    return Status::error("binding.outlier_density_per_m2 must be > 0");
  }
  if (!(b.outlier_probability > 0 && b.outlier_probability < 1)) {
    return Status::error("binding.outlier_probability must be in (0, 1)");
  }
  if (!positive(b.half_life_s)) return Status::error("binding.half_life_s must be > 0");
  if (!(b.score_min <= b.release_score && b.release_score <= b.bind_score &&
        b.bind_score <= b.score_max) ||
      !std::isfinite(b.score_min) || !std::isfinite(b.score_max)) {
    return Status::error("binding: need score_min <= release_score <= bind_score <= score_max");
  }
  if (!(b.bind_margin >= 0)) return Status::error("binding.bind_margin must be >= 0");
  if (!(b.min_sigma_m > 0)) return Status::error("binding.min_sigma_m must be > 0");
  return Status::ok_status();
}

struct Tracker::Impl {
  explicit Impl(const TrackerParams& params) : p(params), binder(params.binding) {}

  TrackerParams p;
  TagBinder binder;
  std::vector<Slot> slots;  // ascending id
  std::vector<Track> out;
  TrackerStats stats;
  std::uint64_t next_id = 1;
  bool started = false;
  std::int64_t last_ns = 0;
  std::unordered_map<std::string, Reading> latest;  // each tag's latest reading
  // Per set, reused.
  std::vector<Detection> dets;
  std::vector<char> taken;
  std::vector<std::pair<const std::string*, Reading>> fresh;  // this set's latest reading per tag

  void step(std::int64_t t, std::span<const Observation> observations,
            std::span<const TagObservation> readings);
  void associate(std::int64_t t, bool tentative);
  void births(std::int64_t t);
  void tag_evidence(std::int64_t t, std::span<const TagObservation> readings);
  void tag_updates(std::int64_t t);
  void maintain(std::int64_t t);
  void publish(std::int64_t t);
  const Reading* latest_of(const std::string& tag, std::int64_t t) const;
};

const Reading* Tracker::Impl::latest_of(const std::string& tag, std::int64_t t) const {
  auto it = latest.find(tag);
  if (it == latest.end()) return nullptr;
  return std::abs(seconds(t - it->second.time_ns)) <= p.tag_max_age_s ? &it->second : nullptr;
}

void Tracker::Impl::associate(std::int64_t t, bool tentative) {
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i < slots.size(); ++i) {
    if ((slots[i].state == TrackState::tentative) == tentative && !slots[i].born_now)
      rows.push_back(i);
  }
  std::vector<std::size_t> cols;
  for (std::size_t j = 0; j < dets.size(); ++j) {
    if (!taken[j]) cols.push_back(j);
  }
  if (rows.empty() || cols.empty()) return;
  const int n = static_cast<int>(rows.size());
  const int m = static_cast<int>(cols.size());
  CostMatrix c;
  c.rows = n;
  c.cols = m + n;
  c.cost.assign(static_cast<std::size_t>(n) * (m + n), kForbidden);
  const Mat2 unit_r = Mat2::Identity() * (p.detection_sigma_m * p.detection_sigma_m);
  for (int r = 0; r < n; ++r) {
    const Slot& s = slots[rows[r]];
    // A worn tag's fresh reading, for the tag term.
    const Reading* tag_reading = nullptr;
    if (!tentative) {
      if (const auto* b = binder.binding_of(s.id)) tag_reading = latest_of(b->tag, t);
    }
    double* row = &c.cost[static_cast<std::size_t>(r) * (m + n)];
    for (int k = 0; k < m; ++k) {
      const Detection& d = dets[cols[k]];
      const auto in = s.kf.innovation(d.z, Mat2::Identity() * d.var);
      if (in.mahalanobis2 > p.gate_chi2 || in.residual.norm() > p.gate_max_m) continue;
      double cost = in.mahalanobis2 + in.log_det_s;
      if (tag_reading) {
        const double age = std::abs(seconds(t - tag_reading->time_ns));
        const double var = tag_reading->sigma * tag_reading->sigma + d.var +
                           (p.tag_speed_mps * age) * (p.tag_speed_mps * age);
        cost += std::min(p.tag_assoc_cap, (d.z - tag_reading->z).squaredNorm() / var);
      }
      row[k] = cost;
    }
    const auto none = s.kf.innovation(s.kf.position(), unit_r);
    row[m + r] = p.gate_chi2 + none.log_det_s + (tag_reading ? p.tag_assoc_cap : 0.0);
  }
  auto a = hungarian(c);
  if (!a.ok()) return;  // costs are finite by construction
  for (int r = 0; r < n; ++r) {
    const int k = a->row_to_col[r];
    if (k < 0 || k >= m || c.at(r, k) >= kForbidden) continue;
    Slot& s = slots[rows[r]];
    const Detection& d = dets[cols[k]];
    s.kf.update(d.z, Mat2::Identity() * d.var);
    s.hit = true;
    s.last_hit_ns = t;
    taken[cols[k]] = 1;
  }
}

void Tracker::Impl::births(std::int64_t t) {
  const double sep2 = p.birth_min_separation_m * p.birth_min_separation_m;
  for (std::size_t j = 0; j < dets.size(); ++j) {
    if (taken[j] || dets[j].mass < p.birth_min_mass) continue;
    const Vec2 z = dets[j].z;
    const bool crowded = std::any_of(slots.begin(), slots.end(), [&](const Slot& s) {
      return (s.kf.position() - z).squaredNorm() < sep2;
    });
    if (crowded) continue;
    Slot s{next_id++,
           ConstantVelocityKalman(z.x(), z.y(), dets[j].var, p.birth_sigma_v * p.birth_sigma_v)};
    s.born_ns = t;
    s.last_hit_ns = t;
    s.hit = true;
    s.born_now = true;
    slots.push_back(std::move(s));
    taken[j] = 1;
    ++stats.births;
  }
}

void Tracker::Impl::tag_evidence(std::int64_t t, std::span<const TagObservation> readings) {
  fresh.clear();
  for (const auto& r : readings) {
    if (!std::isfinite(r.x) || !std::isfinite(r.y) || !std::isfinite(r.sigma) || r.sigma < 0 ||
        r.tag.empty() || std::abs(seconds(t - r.time_ns)) > p.tag_max_age_s) {
      ++stats.ignored_readings;
      continue;
    }
    const Reading reading{Vec2(r.x, r.y), std::max(r.sigma, p.binding.min_sigma_m), r.time_ns};
    const double dt = seconds(r.time_ns - t);
    for (const Slot& s : slots) {
      const Gaussian2 g = s.kf.position_at(dt, p.accel_noise);
      binder.add_evidence(r.tag, s.id, binder.log_likelihood_ratio(g, reading.z, reading.sigma));
    }
    auto& l = latest[r.tag];
    if (l.time_ns <= r.time_ns || l.sigma == 0) l = reading;
    auto it =
        std::find_if(fresh.begin(), fresh.end(), [&](const auto& f) { return *f.first == r.tag; });
    if (it == fresh.end()) {
      fresh.emplace_back(&r.tag, reading);
    } else if (it->second.time_ns <= r.time_ns) {
      it->second = reading;
    }
  }
}

void Tracker::Impl::tag_updates(std::int64_t t) {
  if (!p.tag_updates_position) return;
  for (Slot& s : slots) {
    if (s.hit || s.state == TrackState::tentative) continue;
    const auto* b = binder.binding_of(s.id);
    if (!b) continue;
    auto it =
        std::find_if(fresh.begin(), fresh.end(), [&](const auto& f) { return *f.first == b->tag; });
    if (it == fresh.end()) continue;
    const Reading& r = it->second;
    const double age = std::abs(seconds(t - r.time_ns));
    const double var = r.sigma * r.sigma + (p.tag_speed_mps * age) * (p.tag_speed_mps * age);
    const Mat2 cov = Mat2::Identity() * var;
    const auto in = s.kf.innovation(r.z, cov);
    if (in.mahalanobis2 > p.gate_chi2 || in.residual.norm() > p.gate_max_m) continue;
    s.kf.update(r.z, cov);
    ++stats.tag_updates;
  }
}

void Tracker::Impl::maintain(std::int64_t t) {
  const int window_n = p.confirm_window;
  for (Slot& s : slots) {
    if (!s.born_now) {
      s.history = (s.history << 1) | (s.hit ? 1u : 0u);
      ++s.sets;
    }
  }
  std::vector<std::uint64_t> dead;
  std::erase_if(slots, [&](const Slot& s) {
    bool remove = false;
    if (s.state == TrackState::tentative) {
      const int window = std::min(s.sets, window_n);
      const std::uint32_t mask = window >= 32 ? ~0u : ((1u << window) - 1u);
      const int hits = std::popcount(s.history & mask);
      if (hits < p.confirm_hits) remove = window - hits > window_n - p.confirm_hits;
    } else {
      remove = seconds(t - s.last_hit_ns) > p.delete_after_s;
    }
    if (remove) dead.push_back(s.id);
    return remove;
  });
  for (std::uint64_t id : dead) binder.remove_track(id);
  stats.deletions += dead.size();
  for (Slot& s : slots) {
    if (s.state == TrackState::tentative) {
      const int window = std::min(s.sets, window_n);
      const std::uint32_t mask = window >= 32 ? ~0u : ((1u << window) - 1u);
      if (std::popcount(s.history & mask) >= p.confirm_hits) {
        s.state = TrackState::confirmed;
        ++stats.confirmations;
      }
    }
    if (s.state != TrackState::tentative) {
      s.state = seconds(t - s.last_hit_ns) >= p.lost_after_s && !s.hit ? TrackState::lost
                                                                       : TrackState::confirmed;
    }
  }
}

void Tracker::Impl::publish(std::int64_t t) {
  out.clear();
  for (const Slot& s : slots) {
    Track k;
    k.id = s.id;
    const Vec4& x = s.kf.state();
    k.x = x(0);
    k.y = x(1);
    k.vx = x(2);
    k.vy = x(3);
    k.sigma_m = std::sqrt(std::max(0.0, largest_eigenvalue(s.kf.position_covariance())));
    k.state = s.state;
    if (const auto* b = binder.binding_of(s.id)) {
      k.tag = b->tag;
      k.tag_confidence = b->confidence;
    }
    k.age_s = seconds(t - s.born_ns);
    k.since_seen_s = seconds(t - s.last_hit_ns);
    out.push_back(std::move(k));
  }
}

void Tracker::Impl::step(std::int64_t t, std::span<const Observation> observations,
                         std::span<const TagObservation> readings) {
  const double dt = started ? seconds(t - last_ns) : 0.0;
  started = true;
  last_ns = t;
  ++stats.sets;
  binder.decay(dt);
  for (Slot& s : slots) {
    s.kf.predict(dt, p.accel_noise);
    s.hit = false;
    s.born_now = false;
  }
  dets.clear();
  const double r0 = p.detection_sigma_m * p.detection_sigma_m;
  for (const auto& o : observations) {
    if (!std::isfinite(o.x) || !std::isfinite(o.y) || !std::isfinite(o.mass) ||
        o.mass < p.min_mass) {
      ++stats.ignored_observations;
      continue;
    }
    dets.push_back(
        Detection{Vec2(o.x, o.y), r0 / std::clamp(o.mass, p.min_mass_weight, 1.0), o.mass});
  }
  taken.assign(dets.size(), 0);
  associate(t, /*tentative=*/false);
  associate(t, /*tentative=*/true);
  births(t);
  tag_evidence(t, readings);
  tag_updates(t);
  maintain(t);
  std::vector<std::uint64_t> bindable;
  for (const Slot& s : slots) {
    if (s.state != TrackState::tentative) bindable.push_back(s.id);
  }
  binder.decide(bindable);
  publish(t);
}

Tracker::Tracker(TrackerParams params) {
  if (Status st = check(params); !st.ok())
    throw std::invalid_argument("TrackerParams: " + st.message);
  impl_ = std::make_unique<Impl>(params);
}
Tracker::~Tracker() = default;
Tracker::Tracker(Tracker&&) noexcept = default;
Tracker& Tracker::operator=(Tracker&&) noexcept = default;

const std::vector<Track>& Tracker::update(std::int64_t set_time_ns,
                                          std::span<const Observation> detections,
                                          std::span<const TagObservation> readings) {
  if (impl_->started && set_time_ns < impl_->last_ns) {
    ++impl_->stats.ignored_sets;
    return impl_->out;
  }
  impl_->step(set_time_ns, detections, readings);
  return impl_->out;
}

const std::vector<Track>& Tracker::tracks() const { return impl_->out; }
const TrackerStats& Tracker::stats() const { return impl_->stats; }
const TrackerParams& Tracker::params() const { return impl_->p; }
const TagBinder& Tracker::binder() const { return impl_->binder; }

void Tracker::reset() {
  impl_->slots.clear();
  impl_->out.clear();
  impl_->binder.clear();
  impl_->latest.clear();
  impl_->started = false;
}

}  // namespace pomnet::track
