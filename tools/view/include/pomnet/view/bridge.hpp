#pragma once
// The bridge between the DDS samples of some rooms and the WebSocket
// clients of pomnet view, without DDS or sockets (tests feed it samples and
// read frames). Thread-safe: samples come from DDS listener threads, client
// calls from the server's thread.
//
// Channels, fixed at construction from the room files (the advertise):
//   pomnet/<room>/occupancy/grid          protobuf foxglove.Grid       (as record --foxglove)
//   pomnet/<room>/detections/scene        protobuf foxglove.SceneUpdate (as record --foxglove)
//   pomnet/<room>/tracks/scene            protobuf foxglove.SceneUpdate
//   pomnet/<room>/cameras/<cam>/silhouette  protobuf foxglove.RawImage (mono8), at most
//                                         image_rate_hz per camera
//   pomnet/<room>/cameras                 json: each camera's state (rate, last frame, silent), 2
//   Hz pomnet/<room>/occupancy|detections|tracks|uwb   cdr, omgidl schema pomnet::<Type>:
//                                         the samples as they came over DDS
//   pomnet/status                         json: every NodeStatus heartbeat
// A sample is converted only while some client subscribes to its channel.
// Log time = the sample's own time (capture or set time, UTC ns).
//
// Each client has a ClientQueue (bounded, newest wins); what it drops is
// counted in the registry as dropped_client_queue_full. A new subscriber to
// pomnet/status or a room's cameras channel gets the latest messages at once.

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "Detections.h"
#include "NodeStatus.h"
#include "OccupancyMap.h"
#include "Silhouette.h"
#include "Tracks.h"
#include "UwbReading.h"
#include "pomnet/clock.hpp"
#include "pomnet/config/room.hpp"
#include "pomnet/dds/status_registry.hpp"
#include "pomnet/view/camera_state.hpp"
#include "pomnet/view/client_queue.hpp"
#include "pomnet/view/protocol.hpp"

namespace pomnet::view {

struct BridgeOptions {
  std::string name = "pomnet view";  // serverInfo name
  double image_rate_hz = 5;          // silhouette images per camera and second; 0: every frame
  QueueLimits queue;                 // per client
  TimeNs camera_silent_ns = kNsPerSecond;
};

class Bridge {
 public:
  using SessionId = std::uint64_t;
  using Wake = std::function<void()>;

  // rooms: validated (config::load_room). Throws std::invalid_argument for two
  // rooms with the same id.
  Bridge(std::vector<config::Room> rooms, BridgeOptions options, dds::StatusRegistry& registry,
         Clock& clock = SystemClock::instance());
  ~Bridge();
  Bridge(const Bridge&) = delete;
  Bridge& operator=(const Bridge&) = delete;

  const std::vector<Channel>& channels() const { return channels_; }
  const std::vector<config::Room>& rooms() const { return rooms_; }
  // The channel id of a topic, 0 when none.
  std::uint32_t channel_id(std::string_view topic) const;

  // DDS side. Never waits on a client.
  void on_sample(const pomnet::OccupancyMap& map);
  void on_sample(const pomnet::Detections& detections);
  void on_sample(const pomnet::Tracks& tracks);
  void on_sample(const pomnet::UwbReading& reading);
  void on_sample(const pomnet::Silhouette& silhouette);
  void on_sample(const pomnet::NodeStatus& status);
  // Sends each room's camera states (call at 2 Hz).
  void publish_camera_states();

  // Client side. wake() is called (from any thread, maybe under a lock of
  // the bridge: it must only schedule work) when the session has frames.
  SessionId open_session(Wake wake);
  void close_session(SessionId id);
  // serverInfo then advertise: the texts a client gets on connect.
  std::vector<std::string> greeting(SessionId id) const;
  // A client's text message; returns the replies to send (status messages
  // for errors).
  std::vector<std::string> handle_text(SessionId id, std::string_view text);
  // Takes the session's oldest waiting message as a binary frame; false when none.
  bool next_frame(SessionId id, std::string& frame);
  std::size_t queued(SessionId id) const;
  std::size_t sessions() const;

 private:
  enum class Kind { kGrid, kDetectionsScene, kTracksScene, kImage, kCameras, kCdr, kStatus };
  struct Slot {
    Kind kind;
    std::string room;
    std::string camera;
    std::atomic<int> subscribers{0};
  };
  struct RoomChannels {
    std::uint32_t grid = 0, detections_scene = 0, tracks_scene = 0, cameras = 0;
    std::uint32_t occupancy = 0, detections = 0, tracks = 0, uwb = 0;
    std::map<std::string, std::uint32_t, std::less<>> images;  // camera -> channel
  };
  struct Session;

  std::uint32_t add_channel(Kind kind, std::string room, std::string camera, std::string topic,
                            std::string encoding, std::string schema_name,
                            std::string schema_encoding, std::string schema);
  const RoomChannels* room_channels(std::string_view room) const;
  bool wanted(std::uint32_t channel) const;
  // Queues payload for every subscription to channel.
  void publish(std::uint32_t channel, std::uint64_t log_time_ns, std::string payload);
  void publish_shared(std::uint32_t channel, std::uint64_t log_time_ns,
                      std::shared_ptr<const std::string> payload);
  template <typename T>
  void publish_cdr(std::uint32_t channel, const T& sample, std::int64_t time_ns);
  void update_depth_locked();

  std::vector<config::Room> rooms_;
  BridgeOptions options_;
  dds::StatusRegistry& registry_;
  Clock& clock_;
  std::vector<Channel> channels_;             // index = id - 1
  std::vector<std::unique_ptr<Slot>> slots_;  // index = id - 1
  std::map<std::string, RoomChannels, std::less<>> by_room_;
  std::uint32_t status_channel_ = 0;
  CameraStates cameras_;

  dds::StatusCounter& received_;
  dds::StatusCounter& sent_;
  dds::StatusCounter& dropped_;
  dds::StatusCounter& convert_errors_;
  dds::StatusCounter& images_rate_limited_;
  dds::StatusCounter& client_errors_;
  dds::StatusGauge& clients_;

  mutable std::mutex mutex_;  // sessions_, latest_*
  std::map<SessionId, std::unique_ptr<Session>> sessions_;
  SessionId next_session_ = 1;
  using Latest = std::pair<std::uint64_t, std::shared_ptr<const std::string>>;  // log time, json
  std::map<std::string, Latest> latest_status_;                                 // node ->
  std::map<std::uint32_t, Latest> latest_cameras_;  // cameras channel ->
};

}  // namespace pomnet::view
