#include "pomnet/view/camera_state.hpp"

#include "pomnet/view/protocol.hpp"

namespace pomnet::view {

const char* const kCamerasJsonSchema = R"({"type":"object","properties":{
"room":{"type":"string"},"time_ns":{"type":"integer"},
"cameras":{"type":"array","items":{"type":"object","properties":{
"id":{"type":"string"},"state":{"type":"string","enum":["ok","silent"]},"rate_hz":{"type":"number"},
"frames":{"type":"integer"},"last_frame":{"type":"integer"},"last_capture_ns":{"type":"integer"},
"age_s":{"type":["number","null"]},"fps_expected":{"type":"number"}}}}}})";

CameraStates::CameraStates(const std::vector<config::Room>& rooms, TimeNs silent_ns)
    : silent_ns_(silent_ns) {
  for (const auto& r : rooms) {
    auto& list = rooms_[r.id()];
    for (const auto& c : r.cameras()) {
      Entry e;
      e.state.id = c.id();
      e.state.fps_expected = c.fps();
      list.push_back(std::move(e));
    }
  }
}

void CameraStates::prune(Entry& e, TimeNs now_ns) {
  while (!e.arrivals.empty() && e.arrivals.front() <= now_ns - kNsPerSecond) e.arrivals.pop_front();
}

bool CameraStates::on_frame(std::string_view room, std::string_view camera,
                            std::uint64_t frame_number, TimeNs capture_ns, TimeNs arrival_ns) {
  std::lock_guard lock(mutex_);
  const auto it = rooms_.find(room);
  if (it == rooms_.end()) return false;
  for (auto& e : it->second) {
    if (e.state.id != camera) continue;
    ++e.state.frames;
    e.state.last_frame = frame_number;
    e.state.last_capture_ns = capture_ns;
    e.state.last_arrival_ns = arrival_ns;
    e.arrivals.push_back(arrival_ns);
    prune(e, arrival_ns);
    return true;
  }
  return false;
}

bool CameraStates::take_image_slot(std::string_view room, std::string_view camera,
                                   TimeNs capture_ns, double rate_hz) {
  std::lock_guard lock(mutex_);
  const auto it = rooms_.find(room);
  if (it == rooms_.end()) return false;
  for (auto& e : it->second) {
    if (e.state.id != camera) continue;
    if (rate_hz > 0 && e.image_sent) {
      // A little slack (5 %) so that 25 fps at 5 Hz takes every 5th frame.
      const auto period = static_cast<TimeNs>(0.95e9 / rate_hz);
      if (capture_ns - e.last_image_ns < period && capture_ns >= e.last_image_ns) return false;
    }
    e.image_sent = true;
    e.last_image_ns = capture_ns;
    return true;
  }
  return false;
}

std::vector<CameraState> CameraStates::room(std::string_view room, TimeNs now_ns) const {
  std::lock_guard lock(mutex_);
  std::vector<CameraState> out;
  const auto it = rooms_.find(room);
  if (it == rooms_.end()) return out;
  for (auto& e : it->second) {
    prune(e, now_ns);
    CameraState s = e.state;
    s.rate_hz = static_cast<double>(e.arrivals.size());
    s.silent = s.frames == 0 || now_ns - s.last_arrival_ns > silent_ns_;
    out.push_back(std::move(s));
  }
  return out;
}

std::string CameraStates::room_json(std::string_view room_id, TimeNs now_ns) const {
  std::string out = "{\"room\":" + json_string(room_id) + ",\"time_ns\":" + std::to_string(now_ns) +
                    ",\"cameras\":[";
  bool first = true;
  for (const auto& s : room(room_id, now_ns)) {
    if (!first) out += ',';
    first = false;
    out += "{\"id\":" + json_string(s.id) + ",\"state\":" + (s.silent ? "\"silent\"" : "\"ok\"") +
           ",\"rate_hz\":" + json_number(s.rate_hz) + ",\"frames\":" + std::to_string(s.frames) +
           ",\"last_frame\":" + std::to_string(s.last_frame) +
           ",\"last_capture_ns\":" + std::to_string(s.last_capture_ns) + ",\"age_s\":" +
           (s.frames == 0 ? std::string("null")
                          : json_number(ns_to_seconds(now_ns - s.last_arrival_ns))) +
           ",\"fps_expected\":" + json_number(s.fps_expected) + "}";
  }
  return out + "]}";
}

}  // namespace pomnet::view
