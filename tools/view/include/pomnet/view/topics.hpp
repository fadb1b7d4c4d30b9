#pragma once
// The topic names of pomnet view's channels (bridge.hpp lists them).

#include <string>
#include <string_view>

namespace pomnet::view {

inline constexpr std::string_view kStatusTopic = "pomnet/status";

inline std::string room_topic(std::string_view room, std::string_view what) {
  return "pomnet/" + std::string(room) + "/" + std::string(what);
}
inline std::string grid_topic(std::string_view room) { return room_topic(room, "occupancy/grid"); }
inline std::string detections_scene_topic(std::string_view room) {
  return room_topic(room, "detections/scene");
}
inline std::string tracks_scene_topic(std::string_view room) {
  return room_topic(room, "tracks/scene");
}
inline std::string cameras_topic(std::string_view room) { return room_topic(room, "cameras"); }
inline std::string image_topic(std::string_view room, std::string_view camera) {
  return room_topic(room, "cameras/" + std::string(camera) + "/silhouette");
}
// The CDR channels: "occupancy", "detections", "tracks", "uwb".
inline std::string cdr_topic(std::string_view room, std::string_view what) {
  return room_topic(room, what);
}

}  // namespace pomnet::view
