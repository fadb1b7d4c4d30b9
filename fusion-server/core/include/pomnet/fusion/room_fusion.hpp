#pragma once
// One room's fusion, without DDS: silhouettes and UWB readings in, one solved
// frame set out at a time.
//
//   add_silhouette  decode the RLE mask into the camera's POM view and hand it
//                   to the frame aligner (drops counted by reason; gaps in a
//                   camera's frame numbers counted as frames_missing);
//   add_uwb         keep the reading in the tag window (readings outside the
//                   grid plus the room's UWB margin are not used, and counted);
//   poll / flush    for each ready frame set: the UWB term from each tag's
//                   reading nearest the set time, POM, detections, the tag
//                   of a fresh reading within tag_radius of each detection,
//                   and the room's tracks (track::Tracker: detections and the
//                   readings since the previous set; tags bound over time).
//
// Time is a parameter (arrival and poll times), so offline runs on files are
// deterministic. The counters live in a StatusRegistry (no DDS) that the
// server's NodeStatus heartbeat publishes.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "pomnet/clock.hpp"
#include "pomnet/config/room.hpp"
#include "pomnet/dds/status_registry.hpp"
#include "pomnet/clock_watch.hpp"
#include "pomnet/frame_aligner.hpp"
#include "pomnet/geometry.hpp"
#include "pomnet/pom/detections.hpp"
#include "pomnet/pom/solver.hpp"
#include "pomnet/pom/uwb_term.hpp"
#include "pomnet/status.hpp"
#include "pomnet/tag_window.hpp"
#include "pomnet/track/tracker.hpp"

namespace pomnet::fusion {

struct SilhouetteIn {
  std::string camera;
  TimeNs capture_ns = 0;
  std::uint64_t frame_number = 0;
  int width = 0;   // of the coded mask: the camera's view size or its image size
  int height = 0;
  std::span<const std::uint8_t> mask;  // pomnet RLE bytes
};

struct TaggedDetection {
  pom::Detection detection;
  std::string tag;     // the fresh tag reading within tag_radius, empty if none
  std::string person;  // who wears that tag, from the room description
};

struct TrackOut {
  track::Track track;
  std::string person;  // who wears its tag, from the room description
};

struct SetResult {
  std::uint64_t set_number = 0;  // per room, from 0
  TimeNs set_time_ns = 0;        // mean capture time of the set's frames
  TimeNs latest_capture_ns = 0;  // for the capture-to-publish latency
  std::vector<double> probability;  // P(occupied) per cell
  int iterations = 0;
  bool converged = false;
  TimeNs solve_cpu_ns = 0;  // the solver's CPU time on this set
  // Where a set's capture-to-publish time goes (the server's stage gauges):
  // its last frame arrived, it became ready (complete, or the deadline for a
  // missing camera), and the solve's wall time (POM, detections, tracks).
  TimeNs last_arrival_ns = 0;
  TimeNs ready_ns = 0;
  TimeNs solve_wall_ns = 0;
  std::vector<std::string> cameras_used;
  std::vector<std::string> cameras_missing;
  std::vector<std::string> tags_used;
  std::vector<TaggedDetection> detections;
  std::vector<TrackOut> tracks;  // every live track after this set
};

// The solver's geometry for a room: each camera's rectangles, view size and
// valid-pixel region (from the undistortion and the camera's valid_mask),
// and no rectangle for a cell that is not walkable. The room must be valid.
Result<pom::Geometry> solver_geometry(const config::Room& room);

// The tracker's parameters from the room's tracking section (its defaults
// are the tracker's own).
track::TrackerParams tracker_params(const config::Tracking& tracking);

struct FusionOptions {
  pom::SolverOptions solver;
  // Overrides of the room's fusion parameters (empty: the room's).
  std::optional<bool> uwb_enabled;
  // Watching (and optionally correcting) each source's clock against the room.
  align::ClockWatchOptions clock;
};

class RoomFusion {
 public:
  // The room must be valid (as config::load_room returns it). Counters go to
  // `status` under names like "dropped_decode_error" and "sets_solved".
  static Result<std::unique_ptr<RoomFusion>> create(const config::Room& room,
                                                    dds::StatusRegistry& status,
                                                    FusionOptions options = {});

  // False when the silhouette is dropped (the reason is counted).
  bool add_silhouette(const SilhouetteIn& silhouette, TimeNs arrival_ns);
  // False when the reading is not used (the reason is counted). With its
  // arrival time, the UWB gateway's clock is watched too.
  bool add_uwb(align::TagReading reading, std::optional<TimeNs> arrival_ns = std::nullopt);

  // The sources whose clocks are out of tolerance ("cam2 runs 0.250 s ahead of
  // the room"), "; "-separated; empty when every watched clock agrees.
  std::string clock_problems() const;

  // Solves the frame sets ready at now_ns, oldest first. A live caller
  // passes max_wait: a set that has waited longer than that since it became
  // ready, while a newer one is ready too, means solving has fallen behind;
  // it is skipped (counted as sets_skipped_behind) so that latency stays
  // bounded. Sets that arrive late together (a network stall) have not
  // waited and are all solved. Offline runs solve every set.
  std::vector<SetResult> poll(TimeNs now_ns, TimeNs max_wait_ns = std::numeric_limits<TimeNs>::max());
  // Solves every pending set (at the end of a file, or at shutdown).
  std::vector<SetResult> flush();
  // When poll() next has work without new input, for a caller that waits.
  std::optional<TimeNs> next_deadline() const { return aligner_.next_deadline(); }

  const config::Room& room() const { return room_; }
  const geometry::Grid& grid() const { return grid_; }
  const std::vector<std::string>& cameras() const { return camera_ids_; }
  bool uwb_enabled() const { return uwb_enabled_; }

 private:
  using Mask = std::vector<std::uint8_t>;

  RoomFusion(const config::Room& room, dds::StatusRegistry& status, bool uwb_enabled,
             std::unique_ptr<pom::Solver> solver, align::ClockWatchOptions clock);
  SetResult solve(align::FrameSet<Mask>& set);  // solve_set, timed
  SetResult solve_set(align::FrameSet<Mask>& set);
  // The room's detection rule on a probability map.
  Result<std::vector<pom::Detection>> detect(std::span<const double> probability) const;
  void associate_tags(const std::vector<align::TagReading>& readings, SetResult& result) const;
  void drop(const char* reason);
  // The clock watch's view of one sample: its capture time to use, and the
  // counters and gauges of its source.
  TimeNs watch_clock(std::size_t source, TimeNs capture_ns, TimeNs arrival_ns);

  config::Room room_;
  dds::StatusRegistry& status_;
  bool uwb_enabled_;
  geometry::Grid grid_;
  std::vector<bool> not_walkable_;  // per cell
  std::vector<pom::Point2> centres_;
  std::vector<std::string> camera_ids_;
  std::vector<int> view_width_, view_height_, image_width_, image_height_;
  std::vector<std::optional<std::uint64_t>> last_frame_;  // per camera, the last frame number seen
  std::unique_ptr<pom::Solver> solver_;
  align::FrameAligner<Mask> aligner_;
  align::TagWindow tags_;
  align::ClockWatch clock_watch_;
  std::size_t uwb_clock_source_;
  std::vector<bool> clock_reported_;  // per watched source: its problem is in the errors
  std::uint64_t next_set_number_ = 0;
  // Reused frame to frame.
  pom::Solution solution_;
  std::vector<pom::View> views_;
  std::vector<double> uwb_term_;
  std::vector<pom::TagReading> uwb_readings_;
  static constexpr std::size_t kMaxTrackerReadings = 4096;  // per set; more are counted as dropped_tracker_readings
  track::Tracker tracker_;
  std::vector<track::TagObservation> readings_since_set_;  // for the tracker
  std::vector<track::Observation> observations_;
};

}  // namespace pomnet::fusion
