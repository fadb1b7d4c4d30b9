#pragma once
// The CSV files of pomnet eval and pomnet sim. Each has one header line (its
// exact column names, checked), then one record a line; blank lines and lines
// starting with '#' are skipped; fields are separated by ',' with no quoting.
// Times are UTC nanoseconds, coordinates room metres.
//
//  ground truth  frame,time_ns,person,tag,x,y
//                one row per person per frame; a frame with nobody in it is
//                one row with person, tag, x and y empty. tag may be empty.
//  detections    frame,time_ns,x,y,p,tag
//                one row per detected person; frame may be empty (then match
//                by time), p empty means 1, tag empty when none.
//  UWB log       tag,time_ns,x,y,z,sigma
//                one row per reading; sigma is the reported standard error (m).
//  tracks        frame,time_ns,track,x,y,tag,state
//                one row per track per frame (a frame with no row has no
//                track); track is the track's id, tag the tag it wears (empty
//                when none), state tentative, confirmed or lost (empty means
//                confirmed). A track appears at most once per frame.
//
// Errors name the file (as given), the line number and the field.

#include <iosfwd>
#include <string>
#include <vector>

#include "pomnet/metrics/types.hpp"
#include "pomnet/status.hpp"

namespace pomnet::metrics {

inline constexpr const char* kTruthHeader = "frame,time_ns,person,tag,x,y";
inline constexpr const char* kDetectionsHeader = "frame,time_ns,x,y,p,tag";
inline constexpr const char* kUwbHeader = "tag,time_ns,x,y,z,sigma";
inline constexpr const char* kTracksHeader = "frame,time_ns,track,x,y,tag,state";

// `name` is used in error messages only.
Result<GroundTruth> parse_truth(std::istream& in, const std::string& name);
Result<std::vector<Detection>> parse_detections(std::istream& in, const std::string& name);
Result<std::vector<UwbSample>> parse_uwb_log(std::istream& in, const std::string& name);
Result<std::vector<TrackPoint>> parse_tracks(std::istream& in, const std::string& name);

Result<GroundTruth> read_truth_file(const std::string& path);
Result<std::vector<Detection>> read_detections_file(const std::string& path);
Result<std::vector<UwbSample>> read_uwb_file(const std::string& path);
Result<std::vector<TrackPoint>> read_tracks_file(const std::string& path);

// Writers of one record of each format (write the k*Header line first).
void write_truth_row(std::ostream& out, std::int64_t frame, TimeNs time_ns,
                     const TruthPoint& point);
void write_detection_row(std::ostream& out, const Detection& d);
void write_uwb_row(std::ostream& out, const UwbSample& s);
void write_track_row(std::ostream& out, const TrackPoint& t);

// "tentative", "confirmed", "lost".
const char* to_string(TrackPointState s);

}  // namespace pomnet::metrics
