#pragma once
// The simulated world of a scenario: the room and its cameras, furniture
// boxes, people and their walking paths, the UWB system's settings. Built
// from a scenario file (deploy/scenarios/*.textproto, schema
// tools/sim/proto/scenario.proto) with load_scenario, or in code with
// make_scene.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "pomnet/clock.hpp"
#include "pomnet/config/room.pb.h"
#include "pomnet/geometry/camera_model.hpp"
#include "pomnet/sim/scenario.pb.h"
#include "pomnet/status.hpp"

namespace pomnet::sim {

// 2024-01-01T00:00:00Z, frame 0's time when the scenario names none.
inline constexpr TimeNs kDefaultStartTimeNs = 1'704'067'200'000'000'000;

// A furniture box: axis-aligned in its own frame, turned by yaw about its
// vertical centre line.
struct Solid {
  std::string name;
  Eigen::Vector2d center{0, 0};
  double half_x = 0.5;
  double half_y = 0.5;
  double z_min = 0;
  double z_max = 1;
  double yaw_rad = 0;
  double cos_yaw = 1;  // of yaw_rad; set_yaw keeps them in step
  double sin_yaw = 0;
  cv::Vec3b bgr{140, 140, 140};
  bool metal = false;

  void set_yaw(double rad);

  struct Hit {
    double t = 0;              // ray parameter: point = origin + t * dir
    Eigen::Vector3d normal;    // outward, room frame
    Eigen::Vector3d local;     // hit point in the box frame (centre at 0, z from z_min)
  };
  // The first hit of the ray origin + t dir, t > 1e-9, if any.
  std::optional<Hit> intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) const;
  // Whether the segment a-b crosses the box.
  bool blocks(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;
};

// A person and the line they walk (see proto::Person).
struct Walker {
  std::string id;
  std::string tag;  // empty: no tag
  std::vector<Eigen::Vector2d> path;
  bool closed = true;
  double speed = 1.0;
  double start_offset = 0;
  double height = 1.8;
  double shoulder_width = 0.44;
  double step_length = 0.7;
  cv::Vec3b shirt_bgr{160, 96, 48};
  cv::Vec3b trousers_bgr{56, 48, 48};
  cv::Vec3b skin_bgr{128, 160, 208};
};

struct Scene {
  config::Room room;
  std::vector<geometry::CameraModel> cameras;
  double duration_s = 360;
  std::uint64_t seed = 1;
  TimeNs start_time_ns = kDefaultStartTimeNs;
  std::vector<Solid> furniture;
  std::vector<Walker> people;
  proto::Uwb uwb;        // all fields with their defaults
  proto::Render render;  // all fields with their defaults
  std::vector<Eigen::Vector3d> uwb_sensors;
  double fps() const;    // the first camera's
  int frame_count() const;
  TimeNs frame_time(int frame) const;
};

// Builds and checks a scene; `source` names the scenario in messages.
Result<Scene> make_scene(const proto::Scenario& scenario, config::Room room,
                         const std::string& source = "scenario");

// Reads a scenario file and its room (scenario.room relative to the file's
// folder, or room_override when given). Errors name the file and line.
Result<Scene> load_scenario(const std::filesystem::path& path,
                            const std::optional<std::filesystem::path>& room_override = {});

// Parses scenario text (for tests); `source` names it in messages.
Result<proto::Scenario> parse_scenario_text(const std::string& text, const std::string& source);

}  // namespace pomnet::sim
