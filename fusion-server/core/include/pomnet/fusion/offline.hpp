#pragma once
// The fusion server on files, without DDS: the simulator's (or any) masks and
// a UWB log in, the detections CSV that `pomnet eval` scores out. Frames are
// fed in capture order with arrival = capture time and polled at each frame
// time, so every run gives byte-identical output.
//
// Inputs (the layout `pomnet sim` writes):
//   masks_dir/<camera id>/<frame, 6 digits>.png   one mask per camera and frame,
//       nonzero = foreground, in the camera's POM view (its view size) or in
//       its captured image (its image size: undistorted and scaled to the
//       view as the edge does, geometry::ViewMapper; or only scaled, with
//       image_masks_undistorted); a mask of any other size is an error
//       naming the file. A missing file means the camera is absent in that
//       frame. The names
//       mask_<frame, 6 digits>.png, as `pomnet-edge-camera --write-masks`
//       writes them, are read too, so edge masks can be re-solved offline
//   frame_times  CSV "frame,time_ns": the capture time of every frame
//   uwb_log      CSV "tag,time_ns,x,y,z,sigma" in the RTLS frame (optional);
//       the room's UWB transform takes it to the room frame, as edge-uwb does

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <ostream>
#include <vector>

#include "pomnet/fusion/room_fusion.hpp"

namespace pomnet::fusion {

struct OfflineInput {
  std::filesystem::path masks_dir;
  std::filesystem::path frame_times;
  std::filesystem::path uwb_log;  // empty: no UWB
  // Image-size masks are already undistorted (a simulator's full-size
  // masks) rather than in the raw captured image.
  bool image_masks_undistorted = false;
};

struct OfflineSummary {
  std::uint64_t frames = 0;
  std::uint64_t sets = 0;
  std::uint64_t detections = 0;
  std::uint64_t tagged_detections = 0;
  std::uint64_t missing_masks = 0;
  std::uint64_t uwb_readings = 0;
  std::uint64_t total_iterations = 0;
  std::uint64_t track_rows = 0;
};

// Writes the detections CSV (metrics::kDetectionsHeader) to `estimates` and,
// when `tracks` is given, the tracks CSV (metrics::kTracksHeader: every live
// track after each set). Errors name the file and line.
Result<OfflineSummary> run_offline(RoomFusion& fusion, const OfflineInput& input,
                                   std::ostream& estimates, std::ostream* tracks = nullptr);

// A recorded input in the fusion's domain types (offline_mcap.hpp decodes
// them from a recording). arrival_ns: when the recorder received it (the
// MCAP log time), which stands for the server's arrival time.
struct RecordedInput {
  TimeNs arrival_ns = 0;
  std::optional<SilhouetteIn> silhouette;  // its mask points into mask_bytes
  std::vector<std::uint8_t> mask_bytes;
  std::optional<align::TagReading> uwb;    // room frame, as edge-uwb sends it
};
// Fills the next input (arrival order); false at the end.
using RecordedSource = std::function<Result<bool>(RecordedInput&)>;

// The fusion on recorded inputs: each one is added with its arrival time,
// then the sets ready at that time are solved (poll(arrival)); the rest are
// flushed at the end. Nothing depends on the wall clock or on threads, so
// the same recording and options give byte-identical estimates. The frame
// column is the frame number of the silhouettes captured at the set's time
// (-1 when the set time is a mean of different capture times).
Result<OfflineSummary> run_offline_recorded(RoomFusion& fusion, const RecordedSource& source,
                                            std::ostream& estimates, std::ostream* tracks = nullptr);

}  // namespace pomnet::fusion
