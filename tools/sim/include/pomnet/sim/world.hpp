#pragma once
// People in motion: where a walker is at a time, and their body as convex
// parts (legs, torso, arms, head) in a walking gait.

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "pomnet/sim/scene.hpp"

namespace pomnet::sim {

struct WalkerState {
  Eigen::Vector2d pos{0, 0};  // ground point, room metres (the ground truth)
  double heading = 0;         // radians, walking direction
  double distance = 0;        // metres walked since time 0 (drives the gait)
  bool moving = false;
};

// The walker's state at time t seconds after frame 0. A closed path loops
// from the last point to the first; an open one goes back and forth.
WalkerState walker_state(const Walker& walker, double t);

// A convex part of a body: its points' convex hull in the image is filled.
struct BodyPart {
  std::vector<Eigen::Vector3d> points;
  Eigen::Vector3d centre;  // for depth ordering
  cv::Vec3b bgr;
};

// Legs swing +-26 degrees about the hips (two steps per gait cycle of
// 2 * step_length metres), arms opposite; the hips drop as the legs spread
// so that the feet stay on the floor. A person standing still stands straight,
// head top at `height`.
std::vector<BodyPart> body_parts(const Walker& walker, const WalkerState& state);

}  // namespace pomnet::sim
