// pomnet view without DDS: the Foxglove protocol pieces, the client queue,
// camera states, the bridge (samples in, frames out, drops counted), the page
// files and the options; then the real WebSocket server and client in one
// process, a stalled client included.
#include <arpa/inet.h>
#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include "foxglove/Grid.pb.h"
#include "foxglove/RawImage.pb.h"
#include "foxglove/SceneUpdate.pb.h"
#include "pomnet/clock.hpp"
#include "pomnet/config/room.hpp"
#include "pomnet/dds/cdr.hpp"
#include "pomnet/dds/status_registry.hpp"
#include "pomnet/record/foxglove.hpp"
#include "pomnet/rle.hpp"
#include "pomnet/view/bridge.hpp"
#include "pomnet/view/camera_state.hpp"
#include "pomnet/view/client_queue.hpp"
#include "pomnet/view/protocol.hpp"
#include "pomnet/view/topics.hpp"
#include "pomnet/view/view_json.hpp"
#include "pomnet/view/view_options.hpp"
#include "pomnet/view/web_files.hpp"
#include "pomnet/view/ws_client.hpp"
#include "pomnet/view/ws_server.hpp"

namespace pomnet::view {
namespace {

using namespace std::chrono_literals;

const std::string kRoomFile = POMNET_SOURCE_DIR "/tests/data/test-room.textproto";

config::Room test_room() {
  auto r = config::load_room(kRoomFile);
  EXPECT_TRUE(r.ok()) << r.error();
  return *r;
}

pomnet::Detections detections(std::int64_t t, double x, double y, const std::string& tag) {
  pomnet::Detections d;
  d.room("test-room");
  d.schema_version(1);
  d.set_time_ns(t);
  d.set_number(static_cast<std::uint64_t>(t / 40'000'000));
  pomnet::Detection det;
  det.x(x);
  det.y(y);
  det.probability(0.9f);
  det.mass(1.1f);
  det.tag(tag);
  d.detections().push_back(det);
  return d;
}

pomnet::Silhouette silhouette(const std::string& camera, std::int64_t t, std::uint64_t frame) {
  pomnet::Silhouette s;
  s.room("test-room");
  s.camera(camera);
  s.schema_version(1);
  s.capture_time_ns(t);
  s.frame_number(frame);
  s.width(160);
  s.height(120);
  std::vector<std::uint8_t> px(160 * 120, 0);
  for (int y = 30; y < 90; ++y)
    for (int x = 70; x < 85; ++x) px[static_cast<std::size_t>(y) * 160 + x] = 1;
  s.mask(rle::encode_mask(px.data(), 160, 120, 160));
  return s;
}

// ---- protocol --------------------------------------------------------------

TEST(ViewProtocol, Base64RoundTripsAndMatchesTheRfcVectors) {
  EXPECT_EQ(base64_encode(""), "");
  EXPECT_EQ(base64_encode("f"), "Zg==");
  EXPECT_EQ(base64_encode("fo"), "Zm8=");
  EXPECT_EQ(base64_encode("foobar"), "Zm9vYmFy");
  std::string all;
  for (int i = 0; i < 256; ++i) all.push_back(static_cast<char>(i));
  auto back = base64_decode(base64_encode(all));
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(*back, all);
  EXPECT_FALSE(base64_decode("ab*d").ok());
}

TEST(ViewProtocol, JsonStringsAreEscaped) {
  EXPECT_EQ(json_string("a\"b\\c\n\x01"), "\"a\\\"b\\\\c\\n\\u0001\"");
  EXPECT_EQ(json_number(0.5), "0.5");
  EXPECT_EQ(json_number(std::nan("")), "null");
}

TEST(ViewProtocol, MessageFrameIsOpcodeSubscriptionTimeThenPayload) {
  const std::string f = message_frame(0x01020304, 0x1122334455667788ULL, "xyz");
  ASSERT_EQ(f.size(), 13u + 3u);
  EXPECT_EQ(static_cast<unsigned char>(f[0]), 0x01);
  EXPECT_EQ(static_cast<unsigned char>(f[1]), 0x04);  // little-endian
  EXPECT_EQ(static_cast<unsigned char>(f[4]), 0x01);
  EXPECT_EQ(static_cast<unsigned char>(f[5]), 0x88);
  EXPECT_EQ(static_cast<unsigned char>(f[12]), 0x11);
  auto m = parse_message_frame(f);
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->subscription_id, 0x01020304u);
  EXPECT_EQ(m->log_time_ns, 0x1122334455667788ULL);
  EXPECT_EQ(m->payload, "xyz");
  EXPECT_FALSE(parse_message_frame("\x01\x02").ok());
}

TEST(ViewProtocol, ClientOpsParse) {
  auto s = parse_client_message(
      R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":3},{"id":7,"channelId":1}]})");
  ASSERT_TRUE(s.ok()) << s.error();
  EXPECT_EQ(s->kind, ClientOp::Kind::kSubscribe);
  ASSERT_EQ(s->subscribe.size(), 2u);
  EXPECT_EQ(s->subscribe[0], std::make_pair(0u, 3u));
  EXPECT_EQ(s->subscribe[1], std::make_pair(7u, 1u));
  auto u = parse_client_message(R"({"op":"unsubscribe","subscriptionIds":[7]})");
  ASSERT_TRUE(u.ok());
  EXPECT_EQ(u->unsubscribe, std::vector<std::uint32_t>{7});
  EXPECT_EQ(parse_client_message(R"({"op":"getParameters","parameterNames":[]})")->kind,
            ClientOp::Kind::kOther);
  EXPECT_FALSE(parse_client_message("{not json").ok());
  EXPECT_FALSE(
      parse_client_message(R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":3}]})").ok());
  EXPECT_FALSE(parse_client_message(R"({"op":"subscribe"})").ok());
}

TEST(ViewProtocol, AdvertiseRoundTrips) {
  std::vector<Channel> in{
      {1, "a/b", "protobuf", "foxglove.Grid", "protobuf", "QUJD"},
      {2, "pomnet/status", "json", "pomnet.NodeStatus", "jsonschema", "{\"type\":\"object\"}"}};
  auto out = parse_advertise(advertise_json(in));
  ASSERT_TRUE(out.ok()) << out.error();
  ASSERT_EQ(out->size(), 2u);
  EXPECT_EQ((*out)[1].topic, "pomnet/status");
  EXPECT_EQ((*out)[1].schema, "{\"type\":\"object\"}");
  EXPECT_EQ((*out)[0].schema_name, "foxglove.Grid");
  EXPECT_EQ(op_of(server_info_json("x", "1")), "serverInfo");
}

// ---- client queue ------------------------------------------------------------

QueueEntry entry(std::uint32_t sub, std::uint64_t t, std::size_t bytes = 10) {
  return QueueEntry{sub, t, std::make_shared<const std::string>(bytes, 'x')};
}

TEST(ClientQueue, NewestWinsAndDropsAreCounted) {
  ClientQueue q({.max_entries = 4, .max_bytes = 1 << 20, .per_subscription = 0});
  std::size_t dropped = 0;
  for (std::uint64_t t = 0; t < 10; ++t) dropped += q.push(entry(1, t));
  EXPECT_EQ(dropped, 6u);
  EXPECT_EQ(q.dropped(), 6u);
  QueueEntry e;
  for (std::uint64_t t = 6; t < 10; ++t) {
    ASSERT_TRUE(q.pop(e));
    EXPECT_EQ(e.log_time_ns, t);
  }
  EXPECT_FALSE(q.pop(e));
  EXPECT_EQ(q.bytes(), 0u);
}

TEST(ClientQueue, AFastSubscriptionDisplacesItsOwnBacklogFirst) {
  ClientQueue q({.max_entries = 8, .max_bytes = 1 << 20, .per_subscription = 3});
  q.push(entry(2, 100));  // a slow channel's message
  for (std::uint64_t t = 0; t < 50; ++t) q.push(entry(1, t));
  EXPECT_EQ(q.size(), 4u);  // 3 of subscription 1, the one of 2
  QueueEntry e;
  ASSERT_TRUE(q.pop(e));
  EXPECT_EQ(e.subscription, 2u);
  ASSERT_TRUE(q.pop(e));
  EXPECT_EQ(e.log_time_ns, 47u);
}

TEST(ClientQueue, ByteBoundAndOversizedEntry) {
  ClientQueue q({.max_entries = 100, .max_bytes = 100, .per_subscription = 0});
  for (std::uint64_t t = 0; t < 10; ++t) q.push(entry(1, t, 30));
  EXPECT_EQ(q.size(), 3u);
  EXPECT_LE(q.bytes(), 100u);
  q.push(entry(2, 99, 500));  // alone
  EXPECT_EQ(q.size(), 1u);
  EXPECT_EQ(q.dropped(), 7u + 3u);
  q.remove_subscription(2);
  EXPECT_EQ(q.size(), 0u);
  EXPECT_EQ(q.bytes(), 0u);
}

// ---- camera states ------------------------------------------------------------

TEST(CameraStates, RateLastFrameAndSilence) {
  CameraStates cs({test_room()}, kNsPerSecond);
  const TimeNs t0 = 1'000 * kNsPerSecond;
  for (int i = 0; i < 50; ++i)
    cs.on_frame("test-room", "a", static_cast<std::uint64_t>(i), t0 + i * 40 * kNsPerMs,
                t0 + i * 40 * kNsPerMs + 3 * kNsPerMs);
  EXPECT_FALSE(cs.on_frame("test-room", "zz", 0, t0, t0));
  EXPECT_FALSE(cs.on_frame("other", "a", 0, t0, t0));
  const TimeNs now = t0 + 49 * 40 * kNsPerMs + 10 * kNsPerMs;
  auto states = cs.room("test-room", now);
  ASSERT_EQ(states.size(), 2u);
  EXPECT_EQ(states[0].id, "a");
  EXPECT_FALSE(states[0].silent);
  EXPECT_EQ(states[0].frames, 50u);
  EXPECT_EQ(states[0].last_frame, 49u);
  EXPECT_NEAR(states[0].rate_hz, 25, 1);
  EXPECT_TRUE(states[1].silent);  // b: never
  EXPECT_EQ(states[1].frames, 0u);
  auto later = cs.room("test-room", now + 1500 * kNsPerMs);
  EXPECT_TRUE(later[0].silent);
  EXPECT_EQ(later[0].rate_hz, 0);
  google::protobuf::Struct s;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(cs.room_json("test-room", now), &s).ok());
}

TEST(CameraStates, ImagesAtTheGivenRate) {
  CameraStates cs({test_room()}, kNsPerSecond);
  int taken = 0;
  for (int i = 0; i < 50; ++i)
    taken += cs.take_image_slot("test-room", "a", i * 40 * kNsPerMs, 5.0);
  EXPECT_EQ(taken, 10);  // 2 s at 5 Hz
  int all = 0;
  for (int i = 0; i < 50; ++i) all += cs.take_image_slot("test-room", "b", i * 40 * kNsPerMs, 0.0);
  EXPECT_EQ(all, 50);
}

// ---- the bridge ------------------------------------------------------------------

struct Frames {
  std::vector<std::pair<MessageData, std::string>> frames;  // parsed + owned bytes
  void drain(Bridge& b, Bridge::SessionId id) {
    std::string f;
    while (b.next_frame(id, f)) {
      frames.emplace_back(MessageData{}, f);
      auto m = parse_message_frame(frames.back().second);
      ASSERT_TRUE(m.ok());
      frames.back().first = *m;
    }
  }
};

TEST(Bridge, AdvertisesTheRoomsChannels) {
  dds::StatusRegistry reg;
  Bridge b({test_room()}, {}, reg);
  // grid, detections scene, tracks scene, cameras, 2 images, 4 cdr; status
  ASSERT_EQ(b.channels().size(), 11u);
  for (const auto& c : b.channels()) {
    EXPECT_FALSE(c.schema.empty()) << c.topic;
    if (c.schema_encoding == "protobuf") {
      auto bytes = base64_decode(c.schema);
      ASSERT_TRUE(bytes.ok());
      EXPECT_EQ(*bytes, record::foxglove_descriptor_set(c.schema_name));
    }
  }
  EXPECT_NE(b.channel_id("pomnet/test-room/occupancy/grid"), 0u);
  EXPECT_NE(b.channel_id("pomnet/test-room/cameras/b/silhouette"), 0u);
  EXPECT_NE(b.channel_id("pomnet/test-room/detections"), 0u);
  EXPECT_NE(b.channel_id("pomnet/status"), 0u);
  auto g = b.greeting(1);
  ASSERT_EQ(g.size(), 2u);
  EXPECT_EQ(op_of(g[0]), "serverInfo");
  EXPECT_EQ(parse_advertise(g[1])->size(), 11u);
  EXPECT_THROW(Bridge({test_room(), test_room()}, {}, reg), std::invalid_argument);
}

TEST(Bridge, SubscribedChannelsGetTheConvertedSamples) {
  dds::StatusRegistry reg;
  ManualClock clock(5 * kNsPerSecond);
  Bridge b({test_room()}, {}, reg, clock);
  int wakes = 0;
  const auto id = b.open_session([&] { ++wakes; });
  const auto scene = b.channel_id(detections_scene_topic("test-room"));
  const auto cdr = b.channel_id(cdr_topic("test-room", "detections"));
  // Nothing subscribed: nothing queued.
  b.on_sample(detections(1'000, 1.0, 2.0, "7"));
  EXPECT_EQ(b.queued(id), 0u);
  EXPECT_TRUE(b.handle_text(id, subscribe_json({{10, scene}, {11, cdr}})).empty());
  const auto d = detections(2'000'000'000, 1.25, 2.5, "7");
  b.on_sample(d);
  EXPECT_GE(wakes, 1);
  Frames out;
  out.drain(b, id);
  ASSERT_EQ(out.frames.size(), 2u);
  for (const auto& [m, bytes] : out.frames) {
    EXPECT_EQ(m.log_time_ns, 2'000'000'000u);
    if (m.subscription_id == 10) {
      EXPECT_EQ(std::string(m.payload), record::to_foxglove_scene_update(d));
      foxglove::SceneUpdate u;
      ASSERT_TRUE(u.ParseFromString(std::string(m.payload)));
      ASSERT_EQ(u.entities_size(), 1);
      EXPECT_EQ(u.entities(0).cylinders(0).pose().position().x(), 1.25);
    } else {
      EXPECT_EQ(m.subscription_id, 11u);
      pomnet::Detections back;
      ASSERT_TRUE(dds::from_cdr(std::string(m.payload), back));
      EXPECT_EQ(back.detections().at(0).y(), 2.5);
      EXPECT_EQ(back.detections().at(0).tag(), "7");
    }
  }
  // Unsubscribed: no more.
  b.handle_text(id, R"({"op":"unsubscribe","subscriptionIds":[10,11]})");
  b.on_sample(d);
  EXPECT_EQ(b.queued(id), 0u);
  EXPECT_EQ(reg.counter_value("sent"), 2u);
  b.close_session(id);
  EXPECT_EQ(b.sessions(), 0u);
}

TEST(Bridge, ClientErrorsGetAStatusReply) {
  dds::StatusRegistry reg;
  Bridge b({test_room()}, {}, reg);
  const auto id = b.open_session(nullptr);
  auto r = b.handle_text(id, "{broken");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(op_of(r[0]), "status");
  r = b.handle_text(id, subscribe_json({{1, 999}}));
  ASSERT_EQ(r.size(), 1u);
  r = b.handle_text(id, subscribe_json({{1, 1}, {1, 2}}));  // id reused
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(reg.counter_value("client_errors"), 3u);
}

TEST(Bridge, AClientThatDoesNotReadLosesTheOldestAndTheDropsAreCounted) {
  dds::StatusRegistry reg;
  BridgeOptions o;
  o.queue = {.max_entries = 8, .max_bytes = 1 << 20, .per_subscription = 8};
  Bridge b({test_room()}, o, reg);
  const auto stalled = b.open_session(nullptr);
  const auto reading = b.open_session(nullptr);
  const auto scene = b.channel_id(detections_scene_topic("test-room"));
  b.handle_text(stalled, subscribe_json({{1, scene}}));
  b.handle_text(reading, subscribe_json({{1, scene}}));
  Frames got;
  for (int i = 0; i < 100; ++i) {
    b.on_sample(detections(i * 40'000'000LL, 1, 1, ""));
    got.drain(b, reading);
  }
  EXPECT_EQ(got.frames.size(), 100u);  // the reading client got every one
  EXPECT_EQ(b.queued(stalled), 8u);
  EXPECT_EQ(reg.counter_value("dropped_client_queue_full"), 92u);
  Frames left;
  left.drain(b, stalled);
  ASSERT_EQ(left.frames.size(), 8u);
  EXPECT_EQ(left.frames.front().first.log_time_ns, 92u * 40'000'000u);  // newest won
  EXPECT_EQ(reg.snapshot().queue_depth, 0u);
}

TEST(Bridge, SilhouettesBecomeMonoImagesAtTheImageRate) {
  dds::StatusRegistry reg;
  ManualClock clock(0);
  BridgeOptions o;
  o.image_rate_hz = 5;
  Bridge b({test_room()}, o, reg, clock);
  const auto id = b.open_session(nullptr);
  b.handle_text(id, subscribe_json({{3, b.channel_id(image_topic("test-room", "a"))},
                                    {4, b.channel_id(cameras_topic("test-room"))}}));
  for (int i = 0; i < 25; ++i) {
    clock.set(i * 40 * kNsPerMs);
    b.on_sample(silhouette("a", i * 40 * kNsPerMs, static_cast<std::uint64_t>(i)));
  }
  b.publish_camera_states();
  Frames out;
  out.drain(b, id);
  int images = 0, states = 0;
  for (const auto& [m, bytes] : out.frames) {
    if (m.subscription_id == 3) {
      ++images;
      foxglove::RawImage img;
      ASSERT_TRUE(img.ParseFromString(std::string(m.payload)));
      EXPECT_EQ(img.encoding(), "mono8");
      ASSERT_EQ(img.width(), 160u);
      ASSERT_EQ(img.height(), 120u);
      EXPECT_EQ(img.frame_id(), "test-room/a");
      EXPECT_EQ(static_cast<unsigned char>(img.data()[60 * 160 + 75]), 255);
      EXPECT_EQ(static_cast<unsigned char>(img.data()[10 * 160 + 10]), 0);
    } else {
      ++states;
      EXPECT_NE(std::string(m.payload).find("\"id\":\"a\",\"state\":\"ok\""), std::string::npos)
          << std::string(m.payload);
    }
  }
  EXPECT_EQ(images, 5);
  EXPECT_EQ(states, 1);
  EXPECT_EQ(reg.counter_value("images_rate_limited"), 20u);
}

TEST(Bridge, NewStatusSubscribersGetEveryNodesLatestHeartbeat) {
  dds::StatusRegistry reg;
  Bridge b({test_room()}, {}, reg);
  for (const char* node : {"edge/a", "edge/b", "edge/a"}) {
    pomnet::NodeStatus s;
    s.node(node);
    s.kind("edge-camera");
    s.state("running");
    s.counters().push_back(pomnet::Counter());
    s.counters().back().name("dropped_x");
    s.counters().back().value(3);
    b.on_sample(s);
  }
  const auto id = b.open_session(nullptr);
  b.handle_text(id, subscribe_json({{0, b.channel_id("pomnet/status")}}));
  Frames out;
  out.drain(b, id);
  ASSERT_EQ(out.frames.size(), 2u);
  google::protobuf::Struct s;
  ASSERT_TRUE(
      google::protobuf::util::JsonStringToMessage(std::string(out.frames[0].first.payload), &s)
          .ok());
  EXPECT_EQ(s.fields().at("node").string_value(), "edge/a");
  EXPECT_EQ(s.fields().at("counters").struct_value().fields().at("dropped_x").number_value(), 3);
}

TEST(ViewJson, RoomsCarryTheFloorPlan) {
  google::protobuf::Struct s;
  const std::string json = "{\"rooms\":" + rooms_json({test_room()}) + "}";
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(json, &s).ok()) << json;
  const auto& room = s.fields().at("rooms").list_value().values(0).struct_value();
  EXPECT_EQ(room.fields().at("id").string_value(), "test-room");
  EXPECT_EQ(room.fields().at("grid").struct_value().fields().at("cells_x").number_value(), 16);
  const auto& cam = room.fields().at("cameras").list_value().values(0).struct_value();
  EXPECT_NEAR(cam.fields().at("x").number_value(), -0.2, 1e-9);
  EXPECT_NEAR(cam.fields().at("z").number_value(), 2.2, 1e-9);
  EXPECT_GT(cam.fields().at("dir_x").number_value(), 0.5);  // looks at the room's centre
  EXPECT_EQ(room.fields().at("channels").struct_value().fields().at("grid").string_value(),
            "pomnet/test-room/occupancy/grid");
}

// ---- page files and options ----------------------------------------------------

TEST(WebFiles, ServesTheFolderReadOnly) {
  const auto dir = find_web_dir("");
  ASSERT_TRUE(dir) << "tools/view/web not found";
  auto files = WebFiles::load(*dir);
  ASSERT_TRUE(files.ok()) << files.error();
  auto index = files->answer("GET", "/?x=1");
  EXPECT_EQ(index.status, 200);
  EXPECT_NE(index.body.find("view.js"), std::string::npos);
  EXPECT_EQ(files->answer("GET", "/view.js").content_type, "text/javascript; charset=utf-8");
  EXPECT_EQ(files->answer("GET", "/../CMakeLists.txt").status, 404);
  EXPECT_EQ(files->answer("GET", "/nothing.html").status, 404);
  EXPECT_EQ(files->answer("POST", "/").status, 405);
  EXPECT_FALSE(find_web_dir("/nonexistent"));
}

TEST(WebFiles, AnInstallFindsThePageBesideItsBin) {
  namespace fs = std::filesystem;
  const fs::path prefix =
      fs::temp_directory_path() / ("pomnet-view-prefix-" + std::to_string(::getpid()));
  fs::create_directories(prefix / "bin");
  fs::create_directories(prefix / "share" / "pomnet" / "web");
  std::ofstream(prefix / "share" / "pomnet" / "web" / "index.html") << "<html></html>";
  std::vector<std::string> looked;
  auto dir = find_web_dir("", &looked, prefix / "bin");
  ASSERT_TRUE(dir);
  EXPECT_EQ(*dir, prefix / "share" / "pomnet" / "web");
  fs::remove_all(prefix / "share");
  dir = find_web_dir("", &looked, prefix / "bin");  // not installed: the source tree's
  ASSERT_TRUE(dir);
  EXPECT_EQ(dir->filename(), "web");
  EXPECT_TRUE(fs::exists(*dir / "view.js"));
  fs::remove_all(prefix);
}

std::optional<int> parse(std::vector<std::string> args, ViewOptions& o,
                         std::string* err_text = nullptr) {
  args.insert(args.begin(), "view");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  std::ostringstream out, err;
  auto r = parse_view_options(static_cast<int>(argv.size()), argv.data(), o, out, err);
  if (err_text) *err_text = err.str();
  return r;
}

TEST(ViewOptions, DefaultsListenAndDds) {
  ViewOptions o;
  EXPECT_FALSE(parse({"--room", kRoomFile}, o));
  EXPECT_EQ(o.listen_address, "127.0.0.1");
  EXPECT_EQ(o.listen_port, 8765);
  ViewOptions p;
  EXPECT_FALSE(parse({"--room", kRoomFile, kRoomFile, "--listen", "0.0.0.0:9000", "--domain", "42",
                      "--profile", kRoomFile, "--image-rate", "0"},
                     p));
  EXPECT_EQ(p.room_files.size(), 2u);
  EXPECT_EQ(p.listen_address, "0.0.0.0");
  EXPECT_EQ(p.listen_port, 9000);
  EXPECT_EQ(p.dds.domain_id, 42);
  EXPECT_EQ(p.image_rate_hz, 0);
  std::string err;
  ViewOptions q;
  EXPECT_EQ(parse({}, q, &err), 2);  // --room is required
  EXPECT_EQ(parse({"--room", kRoomFile, "--listen", "nope"}, q, &err), 2);
  EXPECT_NE(err.find("--listen"), std::string::npos);
  EXPECT_EQ(parse({"--room", kRoomFile, "--domain", "300"}, q), 2);
  EXPECT_EQ(parse({"--help"}, q), 0);
}

// ---- the real sockets, in one process ---------------------------------------------

struct ServerUnderTest {
  dds::StatusRegistry reg;
  Bridge bridge;
  WebFiles files;
  WsServer server;
  explicit ServerUnderTest(BridgeOptions o = {}, WsServerOptions so = {})
      : bridge({test_room()}, o, reg),
        files(*WebFiles::load(*find_web_dir(""))),
        server(with_port0(so), handlers()) {
    server.start();
  }
  static WsServerOptions with_port0(WsServerOptions so) {
    so.port = 0;
    return so;
  }
  WsServer::Handlers handlers() {
    WsServer::Handlers h;
    h.open = [this](std::function<void()> wake) { return bridge.open_session(std::move(wake)); };
    h.greeting = [this](WsServer::SessionId id) { return bridge.greeting(id); };
    h.text = [this](WsServer::SessionId id, const std::string& t) {
      return bridge.handle_text(id, t);
    };
    h.next_frame = [this](WsServer::SessionId id, std::string& f) {
      return bridge.next_frame(id, f);
    };
    h.close = [this](WsServer::SessionId id) { bridge.close_session(id); };
    h.http = [this](const std::string& m, const std::string& r) { return files.answer(m, r); };
    return h;
  }
  std::string url() const { return "ws://127.0.0.1:" + std::to_string(server.port()) + "/"; }
};

// What a client received, for waiting on.
struct Inbox {
  std::mutex mutex;
  std::condition_variable cv;
  std::vector<std::string> texts, binaries;
  WsClient::Handlers handlers() {
    return {[this](const std::string& t) { add(texts, t); },
            [this](const std::string& b) { add(binaries, b); }};
  }
  void add(std::vector<std::string>& v, const std::string& s) {
    std::lock_guard lock(mutex);
    v.push_back(s);
    cv.notify_all();
  }
  bool wait(std::size_t texts_n, std::size_t binaries_n, std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex);
    return cv.wait_for(lock, timeout,
                       [&] { return texts.size() >= texts_n && binaries.size() >= binaries_n; });
  }
};

std::string http_get(int port, const std::string& path) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return {};
  }
  const std::string req =
      "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n";
  (void)!::write(fd, req.data(), req.size());
  std::string out;
  char buf[4096];
  for (ssize_t n; (n = ::read(fd, buf, sizeof buf)) > 0;)
    out.append(buf, static_cast<std::size_t>(n));
  ::close(fd);
  return out;
}

TEST(ViewSockets, HttpServesThePageAndAFoxgloveClientGetsSubscribedMessages) {
  ServerUnderTest s;
  const std::string page = http_get(s.server.port(), "/");
  EXPECT_NE(page.find("200 OK"), std::string::npos) << page.substr(0, 200);
  EXPECT_NE(page.find("pomnet view"), std::string::npos);
  EXPECT_NE(http_get(s.server.port(), "/missing").find("404"), std::string::npos);

  Inbox inbox;
  WsClient client(inbox.handlers());
  std::string err;
  ASSERT_TRUE(client.connect(s.url(), 5s, &err)) << err;
  ASSERT_TRUE(inbox.wait(2, 0, 5s));
  EXPECT_EQ(op_of(inbox.texts[0]), "serverInfo");
  auto channels = parse_advertise(inbox.texts[1]);
  ASSERT_TRUE(channels.ok());
  EXPECT_EQ(channels->size(), s.bridge.channels().size());
  client.send_text(subscribe_json({{5, s.bridge.channel_id(detections_scene_topic("test-room"))}}));
  // The subscription is in once a sample gets queued for the session.
  for (int i = 0; i < 200 && inbox.binaries.empty(); ++i) {
    s.bridge.on_sample(detections(123, 3.5, 0.5, "8"));
    inbox.wait(2, 1, 10ms);
  }
  ASSERT_TRUE(inbox.wait(2, 1, 2s));
  auto m = parse_message_frame(inbox.binaries[0]);
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->subscription_id, 5u);
  foxglove::SceneUpdate u;
  ASSERT_TRUE(u.ParseFromString(std::string(m->payload)));
  EXPECT_EQ(u.entities(0).texts(0).text(), "8");
}

TEST(ViewSockets, AStalledClientNeverBlocksTheSamplesAndIsBounded) {
  BridgeOptions o;
  o.image_rate_hz = 0;
  o.queue = {.max_entries = 32, .max_bytes = 4u << 20, .per_subscription = 16};
  ServerUnderTest s(o);
  Inbox stalled_in, live_in;
  WsClient stalled(stalled_in.handlers()), live(live_in.handlers());
  ASSERT_TRUE(stalled.connect(s.url(), 5s));
  ASSERT_TRUE(live.connect(s.url(), 5s));
  ASSERT_TRUE(stalled_in.wait(2, 0, 5s));
  ASSERT_TRUE(live_in.wait(2, 0, 5s));
  const auto image = s.bridge.channel_id(image_topic("test-room", "a"));
  const auto scene = s.bridge.channel_id(detections_scene_topic("test-room"));
  stalled.send_text(subscribe_json({{1, image}, {2, scene}}));
  live.send_text(subscribe_json({{1, scene}}));
  std::this_thread::sleep_for(200ms);
  stalled.stall();
  // 2000 images of 19 KB (38 MB) and 2000 detections: far beyond the stalled
  // client's socket buffers and queue.
  double worst_ms = 0;
  for (int i = 0; i < 2000; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    s.bridge.on_sample(silhouette("a", i * kNsPerMs, static_cast<std::uint64_t>(i)));
    s.bridge.on_sample(detections(i * kNsPerMs, 1, 1, ""));
    worst_ms = std::max(
        worst_ms,
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    if (i % 10 == 0) std::this_thread::sleep_for(1ms);
  }
  EXPECT_TRUE(live_in.wait(2, 1800, 10s))
      << live_in.binaries.size() << " of 2000 at the reading client";
  EXPECT_GT(s.reg.counter_value("dropped_client_queue_full"), 1000u);
  EXPECT_LE(s.reg.snapshot().queue_depth, 32u + 16u);
  std::printf("stalled client: %llu dropped, worst on_sample pair %.2f ms\n",
              static_cast<unsigned long long>(s.reg.counter_value("dropped_client_queue_full")),
              worst_ms);
  EXPECT_LT(worst_ms, 50.0);
}

TEST(ViewSockets, AClientWithoutTheSubprotocolIsRefused) {
  ServerUnderTest s;
  const std::string r = http_get(s.server.port(), "/");  // plain HTTP works
  EXPECT_NE(r.find("200"), std::string::npos);
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(s.server.port()));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  const std::string req =
      "GET / HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\nConnection: "
      "Upgrade\r\nSec-WebSocket-Version: 13\r\n"
      "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n\r\n";
  (void)!::write(fd, req.data(), req.size());
  char buf[512] = {};
  const ssize_t n = ::read(fd, buf, sizeof buf - 1);
  ::close(fd);
  ASSERT_GT(n, 0);
  EXPECT_NE(std::string(buf).find("400"), std::string::npos) << buf;
}

}  // namespace
}  // namespace pomnet::view
