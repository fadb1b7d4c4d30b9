#pragma once
// Foxglove view channels of `pomnet record --foxglove`: protobuf messages
// that Foxglove's 3-D panel draws without a plug-in.
//   OccupancyMap -> foxglove.Grid: one FLOAT32 field "probability" per cell,
//     row-major (row = iy, as the map's cell index iy * cells_x + ix), the
//     pose at the grid's corner (origin minus half a cell), frame = room id.
//   Detections -> foxglove.SceneUpdate: a deletion of ALL earlier entities,
//     then per person an entity "<room>/<i>" with a cylinder 1.8 m tall and
//     0.5 m wide standing at (x, y) and a text label above it: the tag id,
//     or "p=0.93" without a tag.
//   Tracks -> foxglove.SceneUpdate: the same, per track an entity
//     "<room>/track/<id>" (cylinder, label "<tag> #<id>" or "#<id>", colour by
//     state), metadata track, tag, person, state.
//   Silhouette -> foxglove.RawImage: the decoded mask, mono8 (0 background,
//     255 foreground), width x height of the camera's POM view, frame =
//     "<room>/<camera>".
// Schemas: encoding "protobuf", data = the FileDescriptorSet of the message
// and every file it imports (tools/record/proto/foxglove/*.proto, the public
// Foxglove schema definitions).

#include <string>
#include <string_view>

#include "Detections.h"
#include "OccupancyMap.h"
#include "Silhouette.h"
#include "Tracks.h"

namespace pomnet::record {

inline constexpr std::string_view kGridSchemaName = "foxglove.Grid";
inline constexpr std::string_view kSceneUpdateSchemaName = "foxglove.SceneUpdate";
inline constexpr std::string_view kRawImageSchemaName = "foxglove.RawImage";
inline constexpr std::string_view kGridTopic = "pomnet/occupancy/grid";
inline constexpr std::string_view kSceneTopic = "pomnet/detections/scene";

inline constexpr double kPersonHeight = 1.8;
inline constexpr double kPersonWidth = 0.5;

// Serialized FileDescriptorSet of a schema (kGridSchemaName,
// kSceneUpdateSchemaName or kRawImageSchemaName); empty for another name.
std::string foxglove_descriptor_set(std::string_view schema_name);

// Serialized messages.
std::string to_foxglove_grid(const pomnet::OccupancyMap& map);
std::string to_foxglove_scene_update(const pomnet::Detections& detections);
std::string to_foxglove_scene_update(const pomnet::Tracks& tracks);
// Empty when the mask does not decode at the silhouette's size.
std::string to_foxglove_raw_image(const pomnet::Silhouette& silhouette);

}  // namespace pomnet::record
