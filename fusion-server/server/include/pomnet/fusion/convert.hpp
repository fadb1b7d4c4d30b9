#pragma once
// Between the DDS topic types and the fusion's domain types, one function per
// direction. The fusion core never sees an IDL type.

#include <string>

#include "Detections.h"
#include "Tracks.h"
#include "OccupancyMap.h"
#include "Silhouette.h"
#include "UwbReading.h"
#include "pomnet/fusion/room_fusion.hpp"

namespace pomnet::fusion {

// The returned view points into `sample`'s mask: keep the sample alive.
SilhouetteIn from_idl(const pomnet::Silhouette& sample);
align::TagReading from_idl(const pomnet::UwbReading& sample);

pomnet::OccupancyMap to_occupancy_map(const std::string& room, const geometry::Grid& grid,
                                      const SetResult& result);
// The set's tracks (state 0 tentative, 1 confirmed, 2 lost).
pomnet::Tracks to_tracks(const std::string& room, const SetResult& result, TimeNs publish_ns);
pomnet::Detections to_detections(const std::string& room, const SetResult& result,
                                 TimeNs publish_ns);

}  // namespace pomnet::fusion
