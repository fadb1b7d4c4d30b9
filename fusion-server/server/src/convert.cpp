#include "pomnet/fusion/convert.hpp"

namespace pomnet::fusion {

SilhouetteIn from_idl(const pomnet::Silhouette& sample) {
  SilhouetteIn s;
  s.camera = sample.camera();
  s.capture_ns = sample.capture_time_ns();
  s.frame_number = sample.frame_number();
  s.width = sample.width();
  s.height = sample.height();
  s.mask = sample.mask();
  return s;
}

align::TagReading from_idl(const pomnet::UwbReading& sample) {
  align::TagReading r;
  r.tag = sample.tag();
  r.person = sample.person();
  r.time_ns = sample.capture_time_ns();
  r.x = sample.x();
  r.y = sample.y();
  r.z = sample.z();
  r.sigma = sample.sigma();
  return r;
}

pomnet::OccupancyMap to_occupancy_map(const std::string& room, const geometry::Grid& grid,
                                      const SetResult& result) {
  pomnet::OccupancyMap m;
  m.room(room);
  m.schema_version(1);
  m.set_time_ns(result.set_time_ns);
  m.set_number(result.set_number);
  m.cells_x(static_cast<uint32_t>(grid.cells_x));
  m.cells_y(static_cast<uint32_t>(grid.cells_y));
  const auto c0 = grid.cell_centre(0);
  m.origin_x(c0.x());
  m.origin_y(c0.y());
  m.cell_size(grid.cell_size);
  m.probability().assign(result.probability.begin(), result.probability.end());
  m.iterations(static_cast<uint32_t>(result.iterations));
  m.converged(result.converged);
  m.cameras_used(result.cameras_used);
  m.cameras_missing(result.cameras_missing);
  m.tags_used(result.tags_used);
  return m;
}

pomnet::Detections to_detections(const std::string& room, const SetResult& result,
                                 TimeNs publish_ns) {
  pomnet::Detections out;
  out.room(room);
  out.schema_version(1);
  out.set_time_ns(result.set_time_ns);
  out.set_number(result.set_number);
  for (const auto& t : result.detections) {
    pomnet::Detection d;
    d.x(t.detection.position.x);
    d.y(t.detection.position.y);
    d.probability(static_cast<float>(t.detection.peak_probability));
    d.mass(static_cast<float>(t.detection.total_probability));
    d.cell(static_cast<uint32_t>(t.detection.peak_cell));
    d.tag(t.tag);
    d.person(t.person);
    out.detections().push_back(std::move(d));
  }
  out.latency_ns(publish_ns - result.latest_capture_ns);
  out.cameras_used(result.cameras_used);
  return out;
}

pomnet::Tracks to_tracks(const std::string& room, const SetResult& result, TimeNs publish_ns) {
  pomnet::Tracks out;
  out.room(room);
  out.schema_version(1);
  out.set_time_ns(result.set_time_ns);
  out.set_number(result.set_number);
  for (const auto& t : result.tracks) {
    pomnet::Track o;
    o.id(t.track.id);
    o.tag(t.track.tag);
    o.tag_confidence(static_cast<float>(t.track.tag_confidence));
    o.person(t.person);
    o.x(t.track.x);
    o.y(t.track.y);
    o.vx(t.track.vx);
    o.vy(t.track.vy);
    o.state(static_cast<std::uint8_t>(t.track.state == track::TrackState::tentative   ? 0
                                      : t.track.state == track::TrackState::confirmed ? 1
                                                                                      : 2));
    o.age_s(static_cast<float>(t.track.age_s));
    o.since_seen_s(static_cast<float>(t.track.since_seen_s));
    out.tracks().push_back(std::move(o));
  }
  out.latency_ns(publish_ns - result.latest_capture_ns);
  return out;
}

}  // namespace pomnet::fusion
