#pragma once
// The data that pomnet eval scores: ground truth per frame, detections (from
// the fusion server or `pomnet pom`) and UWB readings (the simulator's or a
// gateway's log), and tracks (a tracker's output). Coordinates are room metres.

#include <cstdint>
#include <string>
#include <vector>

#include "pomnet/clock.hpp"

namespace pomnet::metrics {

struct Point2 {
  double x = 0;
  double y = 0;
};

// One person at one frame.
struct TruthPoint {
  std::string person;
  std::string tag;  // the UWB tag this person wears; empty when none
  Point2 pos;
};

// All the people present at one frame (possibly none).
struct TruthFrame {
  std::int64_t frame = 0;
  TimeNs time_ns = 0;
  std::vector<TruthPoint> points;
};

// Frames sorted by frame number, each frame once.
struct GroundTruth {
  std::vector<TruthFrame> frames;
  std::size_t point_count() const;
};

// One detected person. frame < 0 means "unknown, match by time".
struct Detection {
  std::int64_t frame = -1;
  TimeNs time_ns = 0;
  Point2 pos;
  double p = 1.0;   // probability; 1 when the file leaves it empty
  std::string tag;  // associated tag id; empty when none
};

// One UWB tag reading.
struct UwbSample {
  std::string tag;
  TimeNs time_ns = 0;
  double x = 0;
  double y = 0;
  double z = 0;
  double sigma = 0;  // reported standard error, m
};

// A tracker's output: one track at one frame.
enum class TrackPointState { Tentative, Confirmed, Lost };
struct TrackPoint {
  std::int64_t frame = 0;
  TimeNs time_ns = 0;
  std::string track;  // the track's id
  Point2 pos;
  std::string tag;  // the tag the track wears; empty when none
  TrackPointState state = TrackPointState::Confirmed;
};

}  // namespace pomnet::metrics
