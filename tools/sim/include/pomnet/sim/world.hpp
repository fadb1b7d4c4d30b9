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
  bool paused = false;  // standing at one of the walker's stops
  double gait = 1.0;    // stride amplitude, 0..1: eases to 0 into a stop and back after it
  double lean = 0;      // sideways lean while paused, m at head height (+: to the left)
};

// The walker's state at time t seconds after frame 0. A closed path loops
// from the last point to the first; an open one goes back and forth. At each
// stop the walker stands for its duration, then walks on from there.
WalkerState walker_state(const Walker& walker, double t);

// The first distance walked d >= from (metres since time 0) at which the
// walker is at path[point] (path of two points or more; start_offset taken
// into account).
double distance_to_point(const Walker& walker, std::size_t point, double from);

// A convex part of a body: its points' convex hull in the image is filled.
struct BodyPart {
  std::vector<Eigen::Vector3d> points;
  Eigen::Vector3d centre;  // for depth ordering
  cv::Vec3b bgr;
  int person = -1;  // whose (index into Scene::people; -1: unknown); groups a shadow
};

// Legs swing +-26 degrees about the hips (two steps per gait cycle of
// 2 * step_length metres), arms opposite; the hips drop as the legs spread
// so that the feet stay on the floor. A person standing still stands straight,
// head top at `height`; a leaning one is sheared sideways about the ankles.
std::vector<BodyPart> body_parts(const Walker& walker, const WalkerState& state);

}  // namespace pomnet::sim
