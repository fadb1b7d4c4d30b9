#include "pomnet/view/view_json.hpp"

#include <cmath>

#include "pomnet/geometry.hpp"
#include "pomnet/view/protocol.hpp"
#include "pomnet/view/topics.hpp"

namespace pomnet::view {

const char* const kNodeStatusJsonSchema = R"({"type":"object","properties":{
"node":{"type":"string"},"kind":{"type":"string"},"room":{"type":"string"},"host":{"type":"string"},
"pid":{"type":"integer"},"time_ns":{"type":"integer"},"uptime_s":{"type":"number"},"state":{"type":"string"},
"rate_hz":{"type":"number"},"queue_depth":{"type":"integer"},
"counters":{"type":"object","additionalProperties":{"type":"integer"}},
"gauges":{"type":"object","additionalProperties":{"type":"number"}},
"errors":{"type":"array","items":{"type":"string"}}}})";

std::string node_status_json(const pomnet::NodeStatus& s) {
  std::string out =
      "{\"node\":" + json_string(s.node()) + ",\"kind\":" + json_string(s.kind()) +
      ",\"room\":" + json_string(s.room()) + ",\"host\":" + json_string(s.host()) +
      ",\"pid\":" + std::to_string(s.pid()) + ",\"time_ns\":" + std::to_string(s.time_ns()) +
      ",\"uptime_s\":" + json_number(s.uptime_s()) + ",\"state\":" + json_string(s.state()) +
      ",\"rate_hz\":" + json_number(s.rate_hz()) +
      ",\"queue_depth\":" + std::to_string(s.queue_depth()) + ",\"counters\":{";
  bool first = true;
  for (const auto& c : s.counters()) {
    if (!first) out += ',';
    first = false;
    out += json_string(c.name()) + ":" + std::to_string(c.value());
  }
  out += "},\"gauges\":{";
  first = true;
  for (const auto& g : s.gauges()) {
    if (!first) out += ',';
    first = false;
    out += json_string(g.name()) + ":" + json_number(g.value());
  }
  out += "},\"errors\":[";
  first = true;
  for (const auto& e : s.errors()) {
    if (!first) out += ',';
    first = false;
    out += json_string(e);
  }
  return out + "]}";
}

namespace {

std::string region_kind(config::FloorRegion::Kind k) {
  switch (k) {
    case config::FloorRegion::NOT_SCORED:
      return "NOT_SCORED";
    case config::FloorRegion::NOT_WALKABLE:
      return "NOT_WALKABLE";
    default:
      return "KIND_UNSET";
  }
}

std::string camera_json(const config::Camera& c) {
  std::string out = "{\"id\":" + json_string(c.id());
  auto model = geometry::CameraModel::from_config(c);
  if (model.ok()) {
    const Eigen::Vector3d centre = model->centre();
    const Eigen::Vector3d axis =
        model->R().transpose() * Eigen::Vector3d(0, 0, 1);  // optical axis, room frame
    const double n = std::hypot(axis.x(), axis.y());
    out += ",\"x\":" + json_number(centre.x()) + ",\"y\":" + json_number(centre.y()) +
           ",\"z\":" + json_number(centre.z()) +
           ",\"dir_x\":" + json_number(n > 0 ? axis.x() / n : 0) +
           ",\"dir_y\":" + json_number(n > 0 ? axis.y() / n : 0);
  }
  return out + ",\"view_width\":" + std::to_string(c.view_width()) +
         ",\"view_height\":" + std::to_string(c.view_height()) +
         ",\"fps\":" + json_number(c.fps()) + "}";
}

}  // namespace

std::string rooms_json(const std::vector<config::Room>& rooms) {
  std::string out = "[";
  bool first_room = true;
  for (const auto& r : rooms) {
    if (!first_room) out += ',';
    first_room = false;
    const auto grid = geometry::grid_from_config(r.grid());
    out += "{\"id\":" + json_string(r.id()) + ",\"name\":" + json_string(r.name()) +
           ",\"grid\":{\"origin_x\":" + json_number(r.grid().origin_x()) +
           ",\"origin_y\":" + json_number(r.grid().origin_y()) +
           ",\"size_x\":" + json_number(r.grid().size_x()) +
           ",\"size_y\":" + json_number(r.grid().size_y()) +
           ",\"cell_size\":" + json_number(r.grid().cell_size()) +
           ",\"cells_x\":" + std::to_string(grid.cells_x) +
           ",\"cells_y\":" + std::to_string(grid.cells_y) + "},\"cameras\":[";
    bool first = true;
    for (const auto& c : r.cameras()) {
      if (!first) out += ',';
      first = false;
      out += camera_json(c);
    }
    out += "],\"regions\":[";
    first = true;
    for (const auto& g : r.floor_regions()) {
      if (!first) out += ',';
      first = false;
      out += "{\"name\":" + json_string(g.name()) +
             ",\"kind\":" + json_string(region_kind(g.kind())) + ",\"polygon\":[";
      for (int i = 0; i < g.polygon_size(); ++i) out += (i ? "," : "") + json_number(g.polygon(i));
      out += "]}";
    }
    out += "],\"tags\":[";
    first = true;
    for (const auto& t : r.uwb().tags()) {
      if (!first) out += ',';
      first = false;
      out += "{\"id\":" + json_string(t.id()) + ",\"person\":" + json_string(t.person()) + "}";
    }
    out += "],\"channels\":{\"grid\":" + json_string(grid_topic(r.id())) +
           ",\"detections\":" + json_string(detections_scene_topic(r.id())) +
           ",\"tracks\":" + json_string(tracks_scene_topic(r.id())) +
           ",\"cameras\":" + json_string(cameras_topic(r.id())) + ",\"images\":{";
    first = true;
    for (const auto& c : r.cameras()) {
      if (!first) out += ',';
      first = false;
      out += json_string(c.id()) + ":" + json_string(image_topic(r.id(), c.id()));
    }
    out += "}}}";
  }
  return out + "]";
}

}  // namespace pomnet::view
