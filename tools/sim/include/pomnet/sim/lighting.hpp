#pragma once
// Lighting over time: the global and lamp levels that the scenario's light
// events set, and the cameras' auto-exposure gains. Pure functions of the
// scene and the time, so that any frame can be rendered on its own.

#include <vector>

#include "pomnet/sim/scene.hpp"

namespace pomnet::sim {

// The level at time t (s) of one target of the changes: lamp index `lamp`,
// or the global level when lamp < 0. `initial` is its level at time 0. Each
// change goes linearly from the level at its time to its level over its ramp
// (a step when 0); changes apply in order.
double light_level(const std::vector<LightChange>& changes, int lamp, double initial, double t);

struct LightLevels {
  double global = 1.0;            // factor on all the light
  std::vector<double> lamps;      // per Scene::lamps
  bool lamps_as_at_start = true;  // every lamp at its time-0 level
};

// Everything's level at time t.
LightLevels light_levels(const Scene& scene, double t);

// Whether any light change moves a lamp (not only the global level).
bool lamps_change(const Scene& scene);

// Auto-exposure gains, one per frame: `mean[f]` is the mean grey level frame
// f would have at gain 1 and `dt` the frame period (s). The gain starts
// settled (target / mean[0], clamped) and follows
// d(ln g)/dt = (ln target - ln(g mean)) / time_constant, in [min_gain, max_gain].
std::vector<double> exposure_gains(const ExposureSettings& settings,
                                   const std::vector<double>& mean, double target, double dt);

}  // namespace pomnet::sim
