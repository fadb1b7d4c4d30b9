#include "pomnet/sim/lighting.hpp"

#include <algorithm>
#include <cmath>

namespace pomnet::sim {

double light_level(const std::vector<LightChange>& changes, int lamp, double initial, double t) {
  // The change under way: from `from` at `start` to `to` over `ramp` s.
  double from = initial, to = initial, start = 0, ramp = 0;
  auto at = [&](double time) {
    if (time >= start + ramp) return to;
    return from + (to - from) * (time - start) / ramp;
  };
  for (const auto& c : changes) {
    if (c.lamp != lamp) continue;
    if (c.time > t) break;
    from = at(c.time);
    to = c.level;
    start = c.time;
    ramp = c.ramp;
  }
  return at(t);
}

LightLevels light_levels(const Scene& scene, double t) {
  LightLevels out;
  out.global = light_level(scene.light_changes, -1, 1.0, t);
  out.lamps.reserve(scene.lamps.size());
  for (std::size_t k = 0; k < scene.lamps.size(); ++k) {
    const double initial = scene.lamps[k].level;
    const double level = light_level(scene.light_changes, static_cast<int>(k), initial, t);
    out.lamps.push_back(level);
    if (level != initial) out.lamps_as_at_start = false;
  }
  return out;
}

bool lamps_change(const Scene& scene) {
  return std::any_of(scene.light_changes.begin(), scene.light_changes.end(),
                     [](const LightChange& c) { return c.lamp >= 0; });
}

std::vector<double> exposure_gains(const ExposureSettings& s, const std::vector<double>& mean,
                                   double target, double dt) {
  std::vector<double> gains(mean.size(), 1.0);
  if (mean.empty()) return gains;
  const double lo = std::log(s.min_gain), hi = std::log(s.max_gain);
  const double log_target = std::log(std::max(target, 1e-6));
  // One frame of the first-order lag, exact for a level held over the frame.
  const double a = 1.0 - std::exp(-dt / s.time_constant);
  double x = std::clamp(log_target - std::log(std::max(mean[0], 1e-6)), lo, hi);
  gains[0] = std::exp(x);
  for (std::size_t f = 1; f < mean.size(); ++f) {
    const double settled = log_target - std::log(std::max(mean[f], 1e-6));  // the gain it steers to
    x = std::clamp(x + a * (settled - x), lo, hi);
    gains[f] = std::exp(x);
  }
  return gains;
}

}  // namespace pomnet::sim
