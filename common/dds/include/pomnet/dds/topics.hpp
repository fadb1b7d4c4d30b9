#pragma once
// The pomnet topics in one place: topic names, registered type names, and the
// QoS class of each. TopicTraits<T> maps an IDL type to all of it, so that
// Writer<pomnet::UwbReading> needs no other argument.
//
// Type names are the scoped IDL names that the generated PubSubTypes register
// ("pomnet::UwbReading"); other DDS implementations (Cyclone) and the MCAP
// recorder use the same strings.

#include <string_view>

#include "Detections.h"
#include "DetectionsPubSubTypes.h"
#include "NodeStatus.h"
#include "NodeStatusPubSubTypes.h"
#include "OccupancyMap.h"
#include "OccupancyMapPubSubTypes.h"
#include "Silhouette.h"
#include "SilhouettePubSubTypes.h"
#include "Tracks.h"
#include "TracksPubSubTypes.h"
#include "UwbReading.h"
#include "UwbReadingPubSubTypes.h"

namespace pomnet::dds {

inline constexpr std::string_view kSilhouettesTopic = "pomnet/silhouettes";
inline constexpr std::string_view kUwbTopic = "pomnet/uwb";
inline constexpr std::string_view kOccupancyTopic = "pomnet/occupancy";
inline constexpr std::string_view kDetectionsTopic = "pomnet/detections";
inline constexpr std::string_view kTracksTopic = "pomnet/tracks";
inline constexpr std::string_view kStatusTopic = "pomnet/status";

inline constexpr std::string_view kSilhouetteType = "pomnet::Silhouette";
inline constexpr std::string_view kUwbReadingType = "pomnet::UwbReading";
inline constexpr std::string_view kOccupancyMapType = "pomnet::OccupancyMap";
inline constexpr std::string_view kDetectionsType = "pomnet::Detections";
inline constexpr std::string_view kTracksType = "pomnet::Tracks";
inline constexpr std::string_view kNodeStatusType = "pomnet::NodeStatus";

// The QoS class of a topic; qos.hpp turns it into writer and reader QoS and
// explains each choice.
enum class QosClass {
  kSensorStream,  // silhouettes, uwb: best effort, volatile, keep last (small)
  kResult,        // occupancy, detections, tracks: reliable, volatile, keep last
  kStatus,        // status: reliable, transient local, keep last 1
};

template <typename T>
struct TopicTraits;  // specialised for each IDL topic type below

template <>
struct TopicTraits<pomnet::Silhouette> {
  using PubSubType = pomnet::SilhouettePubSubType;
  static constexpr std::string_view topic = kSilhouettesTopic;
  static constexpr std::string_view type_name = kSilhouetteType;
  static constexpr QosClass qos = QosClass::kSensorStream;
  static constexpr int depth = 4;  // per camera: the fusion server aligns within ~1 frame
};
template <>
struct TopicTraits<pomnet::UwbReading> {
  using PubSubType = pomnet::UwbReadingPubSubType;
  static constexpr std::string_view topic = kUwbTopic;
  static constexpr std::string_view type_name = kUwbReadingType;
  static constexpr QosClass qos = QosClass::kSensorStream;
  static constexpr int depth = 16;  // per tag: readings come in bursts
};
template <>
struct TopicTraits<pomnet::OccupancyMap> {
  using PubSubType = pomnet::OccupancyMapPubSubType;
  static constexpr std::string_view topic = kOccupancyTopic;
  static constexpr std::string_view type_name = kOccupancyMapType;
  static constexpr QosClass qos = QosClass::kResult;
  static constexpr int depth = 8;
};
template <>
struct TopicTraits<pomnet::Detections> {
  using PubSubType = pomnet::DetectionsPubSubType;
  static constexpr std::string_view topic = kDetectionsTopic;
  static constexpr std::string_view type_name = kDetectionsType;
  static constexpr QosClass qos = QosClass::kResult;
  static constexpr int depth = 8;
};
template <>
struct TopicTraits<pomnet::Tracks> {
  using PubSubType = pomnet::TracksPubSubType;
  static constexpr std::string_view topic = kTracksTopic;
  static constexpr std::string_view type_name = kTracksType;
  static constexpr QosClass qos = QosClass::kResult;
  static constexpr int depth = 8;
};
template <>
struct TopicTraits<pomnet::NodeStatus> {
  using PubSubType = pomnet::NodeStatusPubSubType;
  static constexpr std::string_view topic = kStatusTopic;
  static constexpr std::string_view type_name = kNodeStatusType;
  static constexpr QosClass qos = QosClass::kStatus;
  static constexpr int depth = 1;  // per node: only the last heartbeat matters
};

}  // namespace pomnet::dds
