#pragma once
// JSON that pomnet view sends besides the Foxglove protocol itself: the
// NodeStatus heartbeats (channel pomnet/status) and the floor plans of the
// rooms (GET /rooms.json, what the page draws).

#include <string>
#include <vector>

#include "NodeStatus.h"
#include "pomnet/config/room.hpp"

namespace pomnet::view {

// {"node","kind","room","host","pid","time_ns","uptime_s","state","rate_hz","queue_depth",
//  "counters":{name:value},"gauges":{name:value},"errors":[...]}
std::string node_status_json(const pomnet::NodeStatus& status);
extern const char* const kNodeStatusJsonSchema;

// [{"id","name","grid":{"origin_x","origin_y","size_x","size_y","cell_size","cells_x","cells_y"},
//   "cameras":[{"id","x","y","z","dir_x","dir_y","view_width","view_height","fps"}],
//   "regions":[{"name","kind":"NOT_SCORED"|"NOT_WALKABLE","polygon":[x0,y0,x1,y1,...]}],
//   "tags":[{"id","person"}],
//   "channels":{"grid","detections","tracks","cameras","images":{camera: topic}}}]
// Camera position = its centre in the room; dir = its optical axis on the floor plane.
std::string rooms_json(const std::vector<config::Room>& rooms);

}  // namespace pomnet::view
