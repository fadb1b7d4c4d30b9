#include "pomnet/fusion/room_fusion.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <string_view>
#include <tuple>
#include <utility>

#include <opencv2/imgcodecs.hpp>

#include "pomnet/geometry/view_mapper.hpp"
#include "pomnet/rle.hpp"

namespace pomnet::fusion {
namespace {

pom::Params solver_params(const config::Fusion& f) {
  pom::Params p;
  p.prior = f.prior();
  p.sigma2 = f.sigma_image_density();
  p.unexplained = f.unexplained();
  p.smoothing = f.smoothing();
  p.tolerance = f.tolerance();
  p.stable_iterations = static_cast<int>(f.stable_iterations());
  p.max_iterations = static_cast<int>(f.max_iterations());
  p.proba_ignored = f.proba_ignored();
  return p;
}

align::AlignerOptions aligner_options(const config::Room& room) {
  align::AlignerOptions o;
  for (const auto& c : room.cameras()) o.cameras.push_back(c.id());
  o.tolerance_ns = seconds_to_ns(room.fusion().align_tolerance());
  o.deadline_ns = seconds_to_ns(room.fusion().deadline());
  return o;
}

std::string person_of(const config::Room& room, const std::string& tag) {
  for (const auto& t : room.uwb().tags())
    if (t.id() == tag) return t.person();
  return {};
}

}  // namespace

track::TrackerParams tracker_params(const config::Tracking& t) {
  track::TrackerParams p;
  p.accel_noise = t.accel_noise();
  p.detection_sigma_m = t.detection_sigma();
  p.gate_chi2 = t.gate_chi2();
  p.gate_max_m = t.gate_max();
  p.confirm_hits = static_cast<int>(t.confirm_hits());
  p.confirm_window = static_cast<int>(t.confirm_window());
  p.lost_after_s = t.lost_after();
  p.delete_after_s = t.delete_after();
  p.tag_max_age_s = t.tag_max_age();
  p.tag_updates_position = t.tag_updates_position();
  return p;
}

Result<pom::Geometry> solver_geometry(const config::Room& room) {
  auto cameras = geometry::cameras_from_config(room);
  if (!cameras) return cameras.status();
  const auto grid = geometry::grid_from_config(room.grid());
  pom::Geometry g;
  g.rectangles = geometry::pom_rectangles(*cameras, grid, geometry::person_from_config(room.person()));
  g.nb_cells = grid.count();
  g.view_width = cameras->front().view_width();
  g.view_height = cameras->front().view_height();
  for (std::size_t c = 0; c < cameras->size(); ++c) {
    const auto& model = (*cameras)[c];
    const auto& camera = room.cameras(static_cast<int>(c));
    cv::Mat user_mask;
    if (camera.has_valid_mask()) {
      user_mask = cv::imread(camera.valid_mask(), cv::IMREAD_GRAYSCALE);
      if (user_mask.empty())
        return Status::error("camera '" + camera.id() + "': cannot read valid_mask \"" + camera.valid_mask() + "\"");
    }
    auto valid = geometry::valid_view_region(model, camera.valid_from_undistortion(), user_mask);
    if (!valid) return Status::error("camera '" + camera.id() + "': " + valid.error());
    g.camera_views.push_back(pom::CameraView{model.view_width(), model.view_height(), std::move(valid).value()});
  }
  // Nobody stands on a cell that is not walkable: it explains no pixel.
  const auto blocked = geometry::cells_in_regions(grid, room, config::FloorRegion::NOT_WALKABLE);
  for (auto& rects : g.rectangles)
    for (std::size_t k = 0; k < rects.size(); ++k)
      if (blocked[k]) rects[k] = PomRect::not_visible();
  return g;
}

Result<std::unique_ptr<RoomFusion>> RoomFusion::create(const config::Room& room,
                                                       dds::StatusRegistry& status,
                                                       FusionOptions options) {
  if (room.cameras_size() == 0) return Status::error("room '" + room.id() + "' has no cameras");
  auto geometry = solver_geometry(room);
  if (!geometry) return Status::error("room '" + room.id() + "': " + geometry.error());
  auto solver = pom::Solver::create(std::move(geometry).value(), solver_params(room.fusion()), options.solver);
  if (!solver) return Status::error("room '" + room.id() + "': " + solver.error());
  if (const Status s = track::check(tracker_params(room.tracking())); !s)
    return Status::error("room '" + room.id() + "' tracking: " + s.message);
  const bool uwb = options.uwb_enabled.value_or(room.fusion().uwb_enabled());
  return std::unique_ptr<RoomFusion>(new RoomFusion(room, status, uwb, std::move(solver).value(), options.clock));
}

RoomFusion::RoomFusion(const config::Room& room, dds::StatusRegistry& status, bool uwb_enabled,
                       std::unique_ptr<pom::Solver> solver, align::ClockWatchOptions clock)
    : room_(room),
      status_(status),
      uwb_enabled_(uwb_enabled),
      grid_(geometry::grid_from_config(room.grid())),
      not_walkable_(geometry::cells_in_regions(grid_, room, config::FloorRegion::NOT_WALKABLE)),
      solver_(std::move(solver)),
      aligner_(aligner_options(room)),
      tags_(seconds_to_ns(room.fusion().uwb_window())),
      clock_watch_(aligner_options(room).cameras, clock),
      uwb_clock_source_(clock_watch_.add_source("uwb")),
      clock_reported_(clock_watch_.sources().size(), false),
      tracker_(tracker_params(room.tracking())) {
  for (int k = 0; k < grid_.count(); ++k) {
    const auto c = grid_.cell_centre(k);
    centres_.push_back({c.x(), c.y()});
  }
  for (const auto& c : room.cameras()) {
    camera_ids_.push_back(c.id());
    view_width_.push_back(static_cast<int>(c.view_width()));
    view_height_.push_back(static_cast<int>(c.view_height()));
    image_width_.push_back(static_cast<int>(c.image_width()));
    image_height_.push_back(static_cast<int>(c.image_height()));
  }
  last_frame_.resize(camera_ids_.size());
  // Every drop reason shows in NodeStatus from the start, at 0.
  status_.counter("sets_skipped_behind");
  status_.counter("sets_capped");
  status_.counter("detections_not_scored");
  status_.counter("frames_missing");
  status_.counter("frames_clock_out_of_tolerance");
  for (const char* reason : {"unknown_camera", "decode_error", "wrong_size", "duplicate", "late",
                             "out_of_order", "uwb_outside_room", "uwb_invalid", "tracker_readings"})
    status_.counter(std::string("dropped_") + reason);
}

void RoomFusion::drop(const char* reason) { status_.counter(std::string("dropped_") + reason).inc(); }

bool RoomFusion::add_silhouette(const SilhouetteIn& s, TimeNs arrival_ns) {
  status_.counter("silhouettes_in").inc();
  const auto index = aligner_.camera_index(s.camera);
  if (!index) {
    drop("unknown_camera");
    return false;
  }
  // Gaps in a camera's frame numbers are frames that never came: dropped at
  // the edge or lost on a best-effort network (a DDS reader gets one writer's
  // samples in order). A lower number is the edge starting again.
  auto& last = last_frame_[*index];
  if (last && s.frame_number > *last + 1) status_.counter("frames_missing").inc(s.frame_number - *last - 1);
  last = s.frame_number;
  const int vw = view_width_[*index];
  const int vh = view_height_[*index];
  // Edges send the POM view; a full-resolution mask is resampled on decode.
  const bool view_sized = s.width == vw && s.height == vh;
  const bool image_sized = s.width == image_width_[*index] && s.height == image_height_[*index];
  if (!view_sized && !image_sized) {
    drop("wrong_size");
    status_.add_error("camera '" + s.camera + "' frame " + std::to_string(s.frame_number) + ": " +
                      std::to_string(s.width) + "x" + std::to_string(s.height) +
                      " mask, expected " + std::to_string(vw) + "x" + std::to_string(vh));
    return false;
  }
  Mask view(static_cast<std::size_t>(vw) * vh);
  const Status decoded =
      view_sized ? rle::decode_mask(s.mask, vw, vh, view.data(), vw)
                 : rle::decode_mask_resized(s.mask, s.width, s.height, vw, vh, view.data(), vw);
  if (!decoded) {
    drop("decode_error");
    status_.add_error("camera '" + s.camera + "' frame " + std::to_string(s.frame_number) + ": " +
                      decoded.message);
    return false;
  }
  const TimeNs capture_ns = watch_clock(*index, s.capture_ns, arrival_ns);
  const auto admission = aligner_.offer(s.camera, capture_ns, arrival_ns, std::move(view));
  if (admission != align::Admission::accepted) {
    drop(std::string(align::to_string(admission)).c_str());
    return false;
  }
  return true;
}

TimeNs RoomFusion::watch_clock(std::size_t source, TimeNs capture_ns, TimeNs arrival_ns) {
  const TimeNs used = clock_watch_.observe(source, capture_ns, arrival_ns);
  const auto& c = clock_watch_.sources()[source];
  if (!c.offset_ns) return used;
  status_.gauge("clock_offset_ms." + c.id).set(static_cast<double>(*c.offset_ns) / 1e6);
  if (clock_watch_.options().correction == align::ClockCorrection::estimate)
    status_.gauge("clock_correction_ms." + c.id).set(static_cast<double>(c.correction_ns) / 1e6);
  // Out of tolerance and not corrected: this sample is mis-aligned by more
  // than the tolerance, and says so.
  const bool misaligned = clock_watch_.misaligned(source);
  if (misaligned) status_.counter("frames_clock_out_of_tolerance").inc();
  const bool problem = misaligned || c.correction_refused;
  if (problem && !clock_reported_[source]) {
    std::string what = clock_watch_.describe(source);
    if (c.correction_refused)
      what += (what.empty() ? "" : "; ") + std::string("clock correction for '") + c.id +
              "' refused: its arrival times spread " + std::to_string(c.spread_ns / kNsPerMs) + " ms, more than " +
              std::to_string(clock_watch_.options().tolerance_ns / kNsPerMs) + " ms, to estimate its offset";
    status_.add_error("room '" + room_.id() + "': " + what);
  }
  clock_reported_[source] = problem;
  return used;
}

std::string RoomFusion::clock_problems() const {
  std::string out;
  for (std::size_t s = 0; s < clock_watch_.sources().size(); ++s) {
    if (clock_watch_.misaligned(s)) out += (out.empty() ? "" : "; ") + clock_watch_.describe(s);
  }
  return out;
}

bool RoomFusion::add_uwb(align::TagReading r, std::optional<TimeNs> arrival_ns) {
  status_.counter("uwb_in").inc();
  if (!std::isfinite(r.x) || !std::isfinite(r.y) || !std::isfinite(r.sigma) || !(r.sigma > 0)) {
    drop("uwb_invalid");
    return false;
  }
  const double margin = room_.uwb().margin();
  const double x0 = grid_.origin_x - margin;
  const double y0 = grid_.origin_y - margin;
  const double x1 = grid_.origin_x + grid_.cells_x * grid_.cell_size + margin;
  const double y1 = grid_.origin_y + grid_.cells_y * grid_.cell_size + margin;
  if (r.x < x0 || r.x > x1 || r.y < y0 || r.y > y1) {
    drop("uwb_outside_room");
    return false;
  }
  if (arrival_ns) r.time_ns = watch_clock(uwb_clock_source_, r.time_ns, *arrival_ns);
  if (r.person.empty()) r.person = person_of(room_, r.tag);
  // Bounded (a room's tags send a few readings per set): beyond it the
  // reading still enters POM's tag window, only the tracker misses it.
  if (readings_since_set_.size() < kMaxTrackerReadings) {
    readings_since_set_.push_back({r.tag, r.x, r.y, r.sigma, r.time_ns});
  } else {
    drop("tracker_readings");
  }
  tags_.add(std::move(r));
  return true;
}

std::vector<SetResult> RoomFusion::poll(TimeNs now_ns, TimeNs max_wait_ns) {
  auto ready = aligner_.poll(now_ns);
  std::size_t skip = 0;  // the older sets that waited too long; never the newest
  while (skip + 1 < ready.size() && now_ns - ready[skip].ready_ns > max_wait_ns) ++skip;
  if (skip > 0) status_.counter("sets_skipped_behind").inc(skip);
  std::vector<SetResult> results;
  for (std::size_t i = skip; i < ready.size(); ++i) results.push_back(solve(ready[i]));
  return results;
}

std::vector<SetResult> RoomFusion::flush() {
  std::vector<SetResult> results;
  for (auto& set : aligner_.flush()) results.push_back(solve(set));
  return results;
}

SetResult RoomFusion::solve(align::FrameSet<Mask>& set) {
  const auto wall_before = std::chrono::steady_clock::now();
  SetResult out = solve_set(set);
  out.solve_wall_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - wall_before).count();
  return out;
}

SetResult RoomFusion::solve_set(align::FrameSet<Mask>& set) {
  SetResult out;
  out.set_number = next_set_number_++;
  out.set_time_ns = set.time_ns;
  out.latest_capture_ns = set.latest_capture_ns;
  out.last_arrival_ns = set.last_arrival_ns;
  out.ready_ns = set.ready_ns;

  views_.assign(camera_ids_.size(), pom::View::missing());
  for (std::size_t c = 0; c < camera_ids_.size(); ++c) {
    if (set.frames[c]) {
      views_[c] = pom::View::from_mask(set.frames[c]->data());
      out.cameras_used.push_back(camera_ids_[c]);
    } else {
      out.cameras_missing.push_back(camera_ids_[c]);
    }
  }
  status_.counter(set.complete() ? "sets_complete" : "sets_incomplete").inc();

  std::vector<align::TagReading> readings;
  uwb_term_.clear();
  if (uwb_enabled_) {
    readings = tags_.nearest(set.time_ns);
    uwb_readings_.clear();
    for (const auto& r : readings) {
      uwb_readings_.push_back({r.x, r.y, r.sigma});
      out.tags_used.push_back(r.tag);
    }
    if (const Status s = pom::uwb_term(centres_, uwb_readings_,
                                       {room_.fusion().uwb_alpha(), room_.fusion().uwb_beta()},
                                       uwb_term_);
        !s) {
      status_.counter("uwb_term_errors").inc();
      status_.add_error("room '" + room_.id() + "' UWB term: " + s.message);
      uwb_term_.clear();
      out.tags_used.clear();
    }
    tags_.prune(set.time_ns);
  }

  pom::Frame frame;
  frame.views = views_;
  frame.constant_term = uwb_term_;
  const TimeNs cpu_before = thread_cpu_ns();
  const Status solved = solver_->solve(frame, solution_);
  out.solve_cpu_ns = thread_cpu_ns() - cpu_before;
  if (!solved) {
    status_.counter("solve_errors").inc();
    status_.add_error("room '" + room_.id() + "' set " + std::to_string(out.set_number) + ": " +
                      solved.message);
    out.probability.assign(centres_.size(), 0.0);
    return out;
  }
  status_.counter("sets_solved").inc();
  // Stopped by the iteration cap before the tolerance held: the map is
  // usable but not the fixed point (raise fusion.max_iterations if common).
  if (!solution_.converged) status_.counter("sets_capped").inc();
  out.probability = solution_.occupancy;
  for (std::size_t k = 0; k < not_walkable_.size(); ++k)
    if (not_walkable_[k]) out.probability[k] = 0;
  out.iterations = solution_.iterations;
  out.converged = solution_.converged;

  auto detections = detect(out.probability);
  if (!detections) {
    status_.add_error("room '" + room_.id() + "' detections: " + detections.error());
    return out;
  }
  for (auto& d : *detections) {
    bool scored = true;
    for (const auto& region : room_.floor_regions())
      if (region.kind() == config::FloorRegion::NOT_SCORED && geometry::inside(region, d.position.x, d.position.y))
        scored = false;
    if (scored) {
      out.detections.push_back({d, {}, {}});
    } else {
      status_.counter("detections_not_scored").inc();
    }
  }
  associate_tags(readings, out);
  // Tracks: this set's detections and the readings since the previous set.
  observations_.clear();
  for (const auto& d : out.detections)
    observations_.push_back({d.detection.position.x, d.detection.position.y, d.detection.total_probability});
  for (const auto& t : tracker_.update(set.time_ns, observations_, readings_since_set_))
    out.tracks.push_back({t, t.tag.empty() ? std::string() : person_of(room_, t.tag)});
  readings_since_set_.clear();
  status_.gauge("tracks_confirmed")
      .set(static_cast<double>(std::count_if(out.tracks.begin(), out.tracks.end(), [](const TrackOut& t) {
        return t.track.state == track::TrackState::confirmed;
      })));
  return out;
}

Result<std::vector<pom::Detection>> RoomFusion::detect(std::span<const double> probability) const {
  const auto& f = room_.fusion();
  if (f.detection_rule() == config::Fusion::COMPONENTS) {
    pom::DetectionParams dp;
    dp.threshold = f.detection_threshold();
    return pom::extract_detections(probability, grid_.cells_x, grid_.cells_y, centres_, dp);
  }
  return pom::extract_mass_peaks(probability, grid_.cells_x, grid_.cells_y, centres_,
                                 {f.detection_radius(), f.detection_mass()});
}

// Each tag goes to at most one detection and each detection gets at most one
// tag: the closest pairs within tag_radius first.
void RoomFusion::associate_tags(const std::vector<align::TagReading>& readings,
                                SetResult& result) const {
  const double radius = room_.fusion().tag_radius();
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;  // distance, detection, reading
  for (std::size_t d = 0; d < result.detections.size(); ++d) {
    const auto& p = result.detections[d].detection.position;
    for (std::size_t r = 0; r < readings.size(); ++r) {
      const double dist = std::hypot(p.x - readings[r].x, p.y - readings[r].y);
      if (dist <= radius) pairs.emplace_back(dist, d, r);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<bool> detection_taken(result.detections.size()), reading_taken(readings.size());
  for (const auto& [dist, d, r] : pairs) {
    if (detection_taken[d] || reading_taken[r]) continue;
    detection_taken[d] = reading_taken[r] = true;
    result.detections[d].tag = readings[r].tag;
    result.detections[d].person = readings[r].person;
  }
}

}  // namespace pomnet::fusion
