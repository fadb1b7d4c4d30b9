#include "pomnet/view/bridge.hpp"

#include <stdexcept>

#include "pomnet/record/foxglove.hpp"
#include "pomnet/record/record_common.hpp"
#include "pomnet/view/topics.hpp"
#include "pomnet/view/view_json.hpp"

namespace pomnet::view {

struct Bridge::Session {
  Wake wake;
  std::map<std::uint32_t, std::uint32_t> subscriptions;  // subscription id -> channel id
  ClientQueue queue;
};

Bridge::Bridge(std::vector<config::Room> rooms, BridgeOptions options,
               dds::StatusRegistry& registry, Clock& clock)
    : rooms_(std::move(rooms)),
      options_(std::move(options)),
      registry_(registry),
      clock_(clock),
      cameras_(rooms_, options_.camera_silent_ns),
      received_(registry.counter("received")),
      sent_(registry.counter("sent")),
      dropped_(registry.counter("dropped_client_queue_full")),
      convert_errors_(registry.counter("convert_errors")),
      images_rate_limited_(registry.counter("images_rate_limited")),
      client_errors_(registry.counter("client_errors")),
      clients_(registry.gauge("clients")) {
  const std::string grid_schema =
      base64_encode(record::foxglove_descriptor_set(record::kGridSchemaName));
  const std::string scene_schema =
      base64_encode(record::foxglove_descriptor_set(record::kSceneUpdateSchemaName));
  const std::string image_schema =
      base64_encode(record::foxglove_descriptor_set(record::kRawImageSchemaName));
  for (const auto& room : rooms_) {
    const std::string& r = room.id();
    if (by_room_.count(r)) throw std::invalid_argument("room \"" + r + "\" is given twice");
    RoomChannels rc;
    rc.grid = add_channel(Kind::kGrid, r, "", grid_topic(r), "protobuf",
                          std::string(record::kGridSchemaName), "protobuf", grid_schema);
    rc.detections_scene =
        add_channel(Kind::kDetectionsScene, r, "", detections_scene_topic(r), "protobuf",
                    std::string(record::kSceneUpdateSchemaName), "protobuf", scene_schema);
    rc.tracks_scene =
        add_channel(Kind::kTracksScene, r, "", tracks_scene_topic(r), "protobuf",
                    std::string(record::kSceneUpdateSchemaName), "protobuf", scene_schema);
    rc.cameras = add_channel(Kind::kCameras, r, "", cameras_topic(r), "json", "pomnet.view.Cameras",
                             "jsonschema", kCamerasJsonSchema);
    for (const auto& c : room.cameras())
      rc.images[c.id()] =
          add_channel(Kind::kImage, r, c.id(), image_topic(r, c.id()), "protobuf",
                      std::string(record::kRawImageSchemaName), "protobuf", image_schema);
    auto cdr = [&](std::string_view what, std::string_view type) {
      return add_channel(Kind::kCdr, r, "", cdr_topic(r, what), "cdr", std::string(type), "omgidl",
                         std::string(record::idl_schema(type)));
    };
    rc.occupancy = cdr("occupancy", dds::kOccupancyMapType);
    rc.detections = cdr("detections", dds::kDetectionsType);
    rc.tracks = cdr("tracks", dds::kTracksType);
    rc.uwb = cdr("uwb", dds::kUwbReadingType);
    by_room_.emplace(r, std::move(rc));
  }
  status_channel_ = add_channel(Kind::kStatus, "", "", std::string(kStatusTopic), "json",
                                "pomnet.NodeStatus", "jsonschema", kNodeStatusJsonSchema);
}

Bridge::~Bridge() = default;

std::uint32_t Bridge::add_channel(Kind kind, std::string room, std::string camera,
                                  std::string topic, std::string encoding, std::string schema_name,
                                  std::string schema_encoding, std::string schema) {
  const auto id = static_cast<std::uint32_t>(channels_.size() + 1);
  channels_.push_back(Channel{id, std::move(topic), std::move(encoding), std::move(schema_name),
                              std::move(schema_encoding), std::move(schema)});
  auto slot = std::make_unique<Slot>();
  slot->kind = kind;
  slot->room = std::move(room);
  slot->camera = std::move(camera);
  slots_.push_back(std::move(slot));
  return id;
}

std::uint32_t Bridge::channel_id(std::string_view topic) const {
  for (const auto& c : channels_)
    if (c.topic == topic) return c.id;
  return 0;
}

const Bridge::RoomChannels* Bridge::room_channels(std::string_view room) const {
  const auto it = by_room_.find(room);
  return it == by_room_.end() ? nullptr : &it->second;
}

bool Bridge::wanted(std::uint32_t channel) const {
  return channel > 0 && channel <= slots_.size() && slots_[channel - 1]->subscribers.load() > 0;
}

void Bridge::publish(std::uint32_t channel, std::uint64_t log_time_ns, std::string payload) {
  publish_shared(channel, log_time_ns, std::make_shared<const std::string>(std::move(payload)));
}

void Bridge::publish_shared(std::uint32_t channel, std::uint64_t log_time_ns,
                            std::shared_ptr<const std::string> payload) {
  std::lock_guard lock(mutex_);
  for (auto& [id, session] : sessions_) {
    bool queued = false;
    for (const auto& [sub, ch] : session->subscriptions) {
      if (ch != channel) continue;
      dropped_.inc(session->queue.push(QueueEntry{sub, log_time_ns, payload}));
      queued = true;
    }
    if (queued && session->wake) session->wake();
  }
  update_depth_locked();
}

void Bridge::update_depth_locked() {
  std::size_t depth = 0;
  for (const auto& [id, s] : sessions_) depth += s->queue.size();
  registry_.set_queue_depth(depth);
}

template <typename T>
void Bridge::publish_cdr(std::uint32_t channel, const T& sample, std::int64_t time_ns) {
  if (!wanted(channel)) return;
  std::string cdr = record::to_cdr(sample);
  if (cdr.empty()) {
    convert_errors_.inc();
    return;
  }
  publish(channel, static_cast<std::uint64_t>(time_ns), std::move(cdr));
}

void Bridge::on_sample(const pomnet::OccupancyMap& map) {
  received_.inc();
  const RoomChannels* rc = room_channels(map.room());
  if (!rc) return;
  if (wanted(rc->grid))
    publish(rc->grid, static_cast<std::uint64_t>(map.set_time_ns()), record::to_foxglove_grid(map));
  publish_cdr(rc->occupancy, map, map.set_time_ns());
}

void Bridge::on_sample(const pomnet::Detections& detections) {
  received_.inc();
  const RoomChannels* rc = room_channels(detections.room());
  if (!rc) return;
  if (wanted(rc->detections_scene))
    publish(rc->detections_scene, static_cast<std::uint64_t>(detections.set_time_ns()),
            record::to_foxglove_scene_update(detections));
  publish_cdr(rc->detections, detections, detections.set_time_ns());
}

void Bridge::on_sample(const pomnet::Tracks& tracks) {
  received_.inc();
  const RoomChannels* rc = room_channels(tracks.room());
  if (!rc) return;
  if (wanted(rc->tracks_scene))
    publish(rc->tracks_scene, static_cast<std::uint64_t>(tracks.set_time_ns()),
            record::to_foxglove_scene_update(tracks));
  publish_cdr(rc->tracks, tracks, tracks.set_time_ns());
}

void Bridge::on_sample(const pomnet::UwbReading& reading) {
  received_.inc();
  const RoomChannels* rc = room_channels(reading.room());
  if (!rc) return;
  publish_cdr(rc->uwb, reading, reading.capture_time_ns());
}

void Bridge::on_sample(const pomnet::Silhouette& s) {
  received_.inc();
  if (!cameras_.on_frame(s.room(), s.camera(), s.frame_number(), s.capture_time_ns(),
                         clock_.now_ns()))
    return;
  const RoomChannels* rc = room_channels(s.room());
  if (!rc) return;
  const auto it = rc->images.find(s.camera());
  if (it == rc->images.end() || !wanted(it->second)) return;
  if (!cameras_.take_image_slot(s.room(), s.camera(), s.capture_time_ns(),
                                options_.image_rate_hz)) {
    images_rate_limited_.inc();
    return;
  }
  std::string image = record::to_foxglove_raw_image(s);
  if (image.empty()) {
    convert_errors_.inc();
    return;
  }
  publish(it->second, static_cast<std::uint64_t>(s.capture_time_ns()), std::move(image));
}

void Bridge::on_sample(const pomnet::NodeStatus& status) {
  received_.inc();
  auto json = std::make_shared<const std::string>(node_status_json(status));
  {
    std::lock_guard lock(mutex_);
    latest_status_[status.node()] = {static_cast<std::uint64_t>(status.time_ns()), json};
  }
  if (wanted(status_channel_))
    publish_shared(status_channel_, static_cast<std::uint64_t>(status.time_ns()), json);
}

void Bridge::publish_camera_states() {
  const TimeNs now = clock_.now_ns();
  for (const auto& [room, rc] : by_room_) {
    auto json = std::make_shared<const std::string>(cameras_.room_json(room, now));
    {
      std::lock_guard lock(mutex_);
      latest_cameras_[rc.cameras] = {static_cast<std::uint64_t>(now), json};
    }
    if (wanted(rc.cameras)) publish_shared(rc.cameras, static_cast<std::uint64_t>(now), json);
  }
}

Bridge::SessionId Bridge::open_session(Wake wake) {
  std::lock_guard lock(mutex_);
  const SessionId id = next_session_++;
  auto s = std::make_unique<Session>();
  s->wake = std::move(wake);
  s->queue = ClientQueue(options_.queue);
  sessions_.emplace(id, std::move(s));
  clients_.set(static_cast<double>(sessions_.size()));
  return id;
}

void Bridge::close_session(SessionId id) {
  std::lock_guard lock(mutex_);
  const auto it = sessions_.find(id);
  if (it == sessions_.end()) return;
  for (const auto& [sub, ch] : it->second->subscriptions) slots_[ch - 1]->subscribers.fetch_sub(1);
  sessions_.erase(it);
  clients_.set(static_cast<double>(sessions_.size()));
  update_depth_locked();
}

std::vector<std::string> Bridge::greeting(SessionId id) const {
  return {
      server_info_json(options_.name, std::to_string(id) + "-" + std::to_string(clock_.now_ns())),
      advertise_json(channels_)};
}

std::vector<std::string> Bridge::handle_text(SessionId id, std::string_view text) {
  auto parsed = parse_client_message(text);
  if (!parsed.ok()) {
    client_errors_.inc();
    return {status_json(2, parsed.error())};
  }
  std::vector<std::string> replies;
  std::lock_guard lock(mutex_);
  const auto it = sessions_.find(id);
  if (it == sessions_.end()) return replies;
  Session& s = *it->second;
  if (parsed->kind == ClientOp::Kind::kSubscribe) {
    bool queued = false;
    for (const auto& [sub, ch] : parsed->subscribe) {
      if (ch == 0 || ch > channels_.size()) {
        client_errors_.inc();
        replies.push_back(status_json(1, "subscribe: no channel " + std::to_string(ch)));
        continue;
      }
      if (s.subscriptions.count(sub)) {
        client_errors_.inc();
        replies.push_back(
            status_json(1, "subscribe: subscription id " + std::to_string(sub) + " is in use"));
        continue;
      }
      s.subscriptions[sub] = ch;
      slots_[ch - 1]->subscribers.fetch_add(1);
      // The latest of the slow channels at once.
      if (ch == status_channel_) {
        for (const auto& [node, latest] : latest_status_) {
          dropped_.inc(s.queue.push(QueueEntry{sub, latest.first, latest.second}));
          queued = true;
        }
      } else if (const auto lc = latest_cameras_.find(ch); lc != latest_cameras_.end()) {
        dropped_.inc(s.queue.push(QueueEntry{sub, lc->second.first, lc->second.second}));
        queued = true;
      }
    }
    if (queued && s.wake) s.wake();
  } else if (parsed->kind == ClientOp::Kind::kUnsubscribe) {
    for (const auto sub : parsed->unsubscribe) {
      const auto sit = s.subscriptions.find(sub);
      if (sit == s.subscriptions.end()) continue;
      slots_[sit->second - 1]->subscribers.fetch_sub(1);
      s.subscriptions.erase(sit);
      s.queue.remove_subscription(sub);
    }
  }
  // Other ops (advertise from a client, services, parameters) are not
  // offered in serverInfo's capabilities; ignored.
  return replies;
}

bool Bridge::next_frame(SessionId id, std::string& frame) {
  QueueEntry e;
  {
    std::lock_guard lock(mutex_);
    const auto it = sessions_.find(id);
    if (it == sessions_.end() || !it->second->queue.pop(e)) return false;
    update_depth_locked();
  }
  frame = message_frame(e.subscription, e.log_time_ns, *e.payload);
  sent_.inc();
  return true;
}

std::size_t Bridge::queued(SessionId id) const {
  std::lock_guard lock(mutex_);
  const auto it = sessions_.find(id);
  return it == sessions_.end() ? 0 : it->second->queue.size();
}

std::size_t Bridge::sessions() const {
  std::lock_guard lock(mutex_);
  return sessions_.size();
}

}  // namespace pomnet::view
