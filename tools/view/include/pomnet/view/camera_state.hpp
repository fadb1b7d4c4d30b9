#pragma once
// Each camera's state as pomnet view shows it: frames seen, the last frame
// number and capture time, the rate over the last second of arrivals, and
// "silent" when no frame came for a while (or none ever). Times are
// arguments (arrival = the bridge's clock), so tests need no sleeps.
// Thread-safe.

#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "pomnet/clock.hpp"
#include "pomnet/config/room.hpp"

namespace pomnet::view {

struct CameraState {
  std::string id;
  double fps_expected = 0;   // the room file's
  std::uint64_t frames = 0;  // silhouettes received
  std::uint64_t last_frame = 0;
  TimeNs last_capture_ns = 0;
  TimeNs last_arrival_ns = 0;
  double rate_hz = 0;  // arrivals in the last second
  bool silent = true;  // nothing within the silent time (or never)
};

class CameraStates {
 public:
  CameraStates(const std::vector<config::Room>& rooms, TimeNs silent_ns);

  // Records a frame; false for a camera not in the rooms.
  bool on_frame(std::string_view room, std::string_view camera, std::uint64_t frame_number,
                TimeNs capture_ns, TimeNs arrival_ns);
  // Whether an image of this frame may go out at `rate_hz` (0: always);
  // true marks it sent.
  bool take_image_slot(std::string_view room, std::string_view camera, TimeNs capture_ns,
                       double rate_hz);
  std::vector<CameraState> room(std::string_view room, TimeNs now_ns) const;
  // {"room":..,"time_ns":..,"cameras":[{"id","state":"ok"|"silent","rate_hz","frames",
  //  "last_frame","last_capture_ns","age_s" (null if never),"fps_expected"}]}
  std::string room_json(std::string_view room, TimeNs now_ns) const;

 private:
  struct Entry {
    CameraState state;
    std::deque<TimeNs> arrivals;  // within the last second
    TimeNs last_image_ns = 0;
    bool image_sent = false;
  };
  static void prune(Entry& e, TimeNs now_ns);

  TimeNs silent_ns_;
  mutable std::mutex mutex_;
  // room -> cameras in room-file order
  mutable std::map<std::string, std::vector<Entry>, std::less<>> rooms_;
};

// The JSON Schema of the room cameras message.
extern const char* const kCamerasJsonSchema;

}  // namespace pomnet::view
