#pragma once
// The simulated world of a scenario: the room and its cameras, furniture
// boxes, people and their walking paths, the UWB system's settings. Built
// from a scenario file (deploy/scenarios/*.textproto, schema
// tools/sim/proto/scenario.proto) with load_scenario, or in code with
// make_scene.

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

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

// A stop on a walk (see proto::Pause), its place resolved to metres walked.
struct Stop {
  double at = 0;           // metres walked since time 0 when the stop begins
  double duration = 10;    // s
  double sway = 0;         // m at head height
  double sway_period = 4;  // s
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
  std::vector<Stop> stops;  // in walking order: `at` never decreases
};

// A lamp (see proto::Light).
struct Lamp {
  std::string name;
  Eigen::Vector3d pos{0, 0, 2.65};
  double power = 1.0;
  double level = 1.0;  // at time 0
  bool person_shadows = true;
};

// A change of a lamp's level or of the global level (see proto::LightEvent).
struct LightChange {
  double time = 0;  // s after frame 0
  double level = 1;
  double ramp = 0;  // s
  int lamp = -1;    // index into Scene::lamps; -1: the global level
};

// Person shadows (see proto::Shadows).
struct ShadowSettings {
  double factor = 0.6;
  double softness = 0.05;  // m
  bool walls = true;
};

// A camera's auto-exposure (see proto::AutoExposure).
struct ExposureSettings {
  std::string camera;                 // empty: every camera not named by another entry
  std::optional<double> target_mean;  // grey level; unset: the camera's own mean at time 0
  double time_constant = 2.0;         // s
  double min_gain = 0.25;
  double max_gain = 4.0;
};

// Most lamps a scene may have.
inline constexpr std::size_t kMaxLamps = 8;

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
  // Lighting (from proto::Render): the lamps (the two default ones when the
  // scenario names none), their changes in time order, person shadows (unset:
  // none) and auto-exposure (empty: none).
  std::vector<Lamp> lamps;
  std::vector<LightChange> light_changes;
  std::optional<ShadowSettings> person_shadows;
  std::vector<ExposureSettings> exposure;
  // The auto-exposure of a camera id, if any.
  const ExposureSettings* exposure_of(const std::string& camera_id) const;
  double fps() const;    // the first camera's
  int frame_count() const;
  TimeNs frame_time(int frame) const;
};

// Where the fields of a scenario parsed from text were written, so that
// messages can name the line. Empty (the default): lines unknown.
class ScenarioLines {
 public:
  struct Tree;  // the parser's record (scenario.cpp)
  ScenarioLines() = default;
  explicit ScenarioLines(std::shared_ptr<const Tree> tree) : tree_(std::move(tree)) {}
  // The 1-based line of the field at `path` (e.g. "people[1].pauses[0].duration",
  // "render.light_events[2]"), or of the innermost enclosing block that was
  // written when the field itself was not; 0 when unknown.
  int line_of(std::string_view path) const;

 private:
  std::shared_ptr<const Tree> tree_;
};

// A scenario parsed from text, with where its fields were written.
struct ParsedScenario {
  proto::Scenario scenario;
  ScenarioLines lines;
};

// Builds and checks a scene; `source` names the scenario in messages, as
// "SOURCE: FIELD: problem", or "SOURCE:LINE: FIELD: problem" when `lines`
// knows where the field was written.
Result<Scene> make_scene(const proto::Scenario& scenario, config::Room room,
                         const std::string& source = "scenario", const ScenarioLines& lines = {});

// Reads a scenario file and its room (scenario.room relative to the file's
// folder, or room_override when given). Errors name the file and line.
Result<Scene> load_scenario(const std::filesystem::path& path,
                            const std::optional<std::filesystem::path>& room_override = {});

// Parses scenario text (for tests); `source` names it in messages.
Result<proto::Scenario> parse_scenario_text(const std::string& text, const std::string& source);
// The same, keeping where each field was written.
Result<ParsedScenario> parse_scenario_with_lines(const std::string& text,
                                                 const std::string& source);

}  // namespace pomnet::sim
