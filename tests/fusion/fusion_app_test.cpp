// pomnet-fusion-server's process in one process: its options (bad values are
// usage errors naming the option; --help lists defaults), configure() on room
// files, run() on a loopback DDS domain of the test's own while the test
// publishes silhouettes, stop(); and convert.cpp, the IDL <-> domain seam.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <future>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "Detections.h"
#include "Silhouette.h"
#include "UwbReading.h"
#include "pomnet/clock.hpp"
#include "pomnet/config/room.hpp"
#include "pomnet/dds/endpoint.hpp"
#include "pomnet/dds/participant.hpp"
#include "pomnet/dds/partition.hpp"
#include "pomnet/fusion/app.hpp"
#include "pomnet/fusion/convert.hpp"
#include "../support/ideal_mask.hpp"
#include "../support/test_domain.hpp"
#include "../support/wait.hpp"

namespace pomnet::fusion {
namespace {

using namespace std::chrono_literals;

const std::string kRoomFile = POMNET_SOURCE_DIR "/tests/data/test-room.textproto";
const std::string kProfile = POMNET_SOURCE_DIR "/deploy/profiles/loopback.xml";

options::Outcome parse(const std::vector<const char*>& args, AppOptions& o) {
  std::vector<const char*> argv{"pomnet-fusion-server"};
  argv.reserve(args.size() + 1);
  for (const char* a : args) argv.push_back(a);
  return try_parse_args(static_cast<int>(argv.size()), argv.data(), o);
}

// ---------------------------------------------------------------- options

TEST(FusionAppOptions, ParsesTheTable) {
  AppOptions o;
  const auto r = parse({"--room", "a.textproto", "--room", "b.textproto", "--solver", "naive", "--threads", "4",
                        "--no-uwb", "--ownership-strength", "50", "--max-wait-ms", "80", "--duration", "1500ms",
                        "--domain", "17", "--profile", "p.xml", "--node-name", "standby", "--log-level", "debug"},
                       o);
  ASSERT_EQ(r.kind, options::Outcome::Kind::kGoOn) << r.text;
  EXPECT_EQ(o.rooms, (std::vector<std::string>{"a.textproto", "b.textproto"}));
  EXPECT_EQ(o.server.fusion.solver.kind, pom::SolverKind::naive);
  EXPECT_EQ(o.server.fusion.solver.threads, 4);
  EXPECT_EQ(o.server.fusion.uwb_enabled, std::optional<bool>(false));
  EXPECT_EQ(o.server.ownership_strength, 50u);
  EXPECT_EQ(o.server.max_wait, 80ms);
  EXPECT_DOUBLE_EQ(o.duration_s, 1.5);
  EXPECT_EQ(o.participant.domain_id, 17);
  EXPECT_EQ(o.participant.profile_file, "p.xml");
  EXPECT_EQ(o.server.node_prefix, "standby");
  EXPECT_EQ(o.log_level, spdlog::level::debug);
}

TEST(FusionAppOptions, BadValuesAreUsageErrorsNamingTheOption) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"--max-wait-ms", {"-1", "many", "60001"}},
      {"--threads", {"0", "2x", "257"}},
      {"--ownership-strength", {"-1", "strong"}},
      {"--solver", {"quick"}},
      {"--duration", {"soon", "0"}},
      {"--domain", {"233"}},
      {"--image-masks", {"cooked"}},
      {"--log-level", {"loud"}}};
  for (const auto& [option, values] : cases) {
    for (const auto& value : values) {
      AppOptions o;
      const auto r = parse({"--room", "r.textproto", option.c_str(), value.c_str()}, o);
      EXPECT_EQ(r.kind, options::Outcome::Kind::kError) << option << " " << value;
      EXPECT_EQ(r.exit_code(), kExitUsage);
      EXPECT_NE(r.text.find(option), std::string::npos) << r.text;
      EXPECT_EQ(r.text.find('\n'), std::string::npos) << r.text;
    }
  }
  AppOptions o;
  auto r = parse({"--frobnicate"}, o);
  EXPECT_EQ(r.kind, options::Outcome::Kind::kError);
  EXPECT_NE(r.text.find("--frobnicate"), std::string::npos) << r.text;
  r = parse({"--solver", "fast"}, o);  // no --room
  EXPECT_EQ(r.kind, options::Outcome::Kind::kError);
  EXPECT_NE(r.text.find("--room"), std::string::npos) << r.text;
}

TEST(FusionAppOptions, HelpListsEveryOptionWithItsDefaultAndTheExitCodes) {
  AppOptions o;
  const auto r = parse({"--help"}, o);
  ASSERT_EQ(r.kind, options::Outcome::Kind::kHelp);
  EXPECT_EQ(r.exit_code(), kExitOk);
  EXPECT_EQ(r.text, help_text());
  for (const char* text :
       {"--room FILE", "--solver fast|naive", "(default fast)", "--threads N", "(default 1)", "--no-uwb",
        "--node-name NAME", "(default fusion-server)", "--ownership-strength N", "(default 100)", "--max-wait-ms N",
        "(default 40)", "--duration S", "--profile FILE", "--profile-name NAME", "--domain N", "(default 0)",
        "--offline", "--sim-dir DIR", "--masks DIR", "--image-masks", "--frame-times FILE", "--uwb FILE",
        "--mcap FILE", "--estimates FILE", "--tracks FILE", "--log-level LEVEL", "(default info)", "--help",
        "--version", "Exit codes:", "3  bad configuration"}) {
    EXPECT_NE(r.text.find(text), std::string::npos) << text << "\n" << r.text;
  }
  const auto v = parse({"--version"}, o);
  EXPECT_EQ(v.kind, options::Outcome::Kind::kVersion);
  EXPECT_NE(v.text.find("pomnet-fusion-server"), std::string::npos) << v.text;
}

// ---------------------------------------------------------------- configure

TEST(FusionApp, ConfigureReportsBadRoomFilesAndOfflineUsage) {
  AppOptions missing;
  missing.rooms = {"/nonexistent/room.textproto"};
  FusionApp a(missing);
  EXPECT_EQ(a.configure(), kExitConfig);
  EXPECT_NE(a.error().find("/nonexistent/room.textproto"), std::string::npos) << a.error();

  AppOptions twice;
  twice.rooms = {kRoomFile, kRoomFile};
  FusionApp b(twice);
  EXPECT_EQ(b.configure(), kExitConfig);
  EXPECT_NE(b.error().find("already served"), std::string::npos) << b.error();

  AppOptions offline;
  offline.rooms = {kRoomFile};
  offline.offline = true;
  offline.sim_dir = "/tmp";
  FusionApp c(offline);
  EXPECT_EQ(c.configure(), kExitUsage);
  EXPECT_NE(c.error().find("--estimates"), std::string::npos) << c.error();

  AppOptions good;
  good.rooms = {kRoomFile};
  FusionApp d(good);
  EXPECT_EQ(d.configure(), kExitOk) << d.error();
  ASSERT_EQ(d.rooms().size(), 1u);
}

// ---------------------------------------------------------------- run / stop

TEST(FusionApp, ServesARoomOnLoopbackDdsUntilStopped) {
  const int domain = pomnet::test::unique_domain();
  auto room = config::load_room(kRoomFile);
  ASSERT_TRUE(room.ok()) << room.error();

  AppOptions o;
  o.rooms = {kRoomFile};
  o.participant.domain_id = domain;
  o.participant.profile_file = kProfile;
  o.log_level = spdlog::level::warn;
  FusionApp app(o);
  ASSERT_EQ(app.configure(), kExitOk) << app.error();
  auto running = std::async(std::launch::async, [&app] { return app.run(); });

  dds::Participant participant(
      dds::ParticipantOptions{.domain_id = domain, .profile_file = kProfile, .profile_name = {}, .name = "test"});
  const std::vector<std::string> partition{dds::partition_for_room(room->id())};
  dds::Writer<pomnet::Silhouette> silhouettes(participant, dds::WriterOptions{.partitions = partition, .qos = {}});
  std::mutex mutex;
  std::vector<pomnet::Detections> received;
  dds::Reader<pomnet::Detections> detections(participant, dds::ReaderOptions{.partitions = partition, .qos = {}},
                                             [&](const pomnet::Detections& d) {
                                               std::lock_guard lock(mutex);
                                               received.push_back(d);
                                             });
  ASSERT_TRUE(silhouettes.wait_for_matched(1, 20s)) << app.error();
  ASSERT_TRUE(detections.wait_for_matched(1, 20s)) << app.error();
  EXPECT_TRUE(pomnet::test::wait_until([&app] { return app.serving(); }, 20s));

  const Eigen::Vector2d alice(1.6, 2.4);
  const auto count = [&] {
    std::lock_guard lock(mutex);
    return received.size();
  };
  for (int f = 0; f < 10; ++f) {
    const TimeNs t = SystemClock::instance().now_ns();
    for (int c = 0; c < room->cameras_size(); ++c) {
      pomnet::Silhouette s;
      s.room(room->id());
      s.camera(room->cameras(c).id());
      s.schema_version(1);
      s.capture_time_ns(t);
      s.frame_number(static_cast<std::uint64_t>(f));
      s.width(static_cast<uint16_t>(room->cameras(c).view_width()));
      s.height(static_cast<uint16_t>(room->cameras(c).view_height()));
      s.mask(testing::ideal_mask_rle(*room, c, {alice}));
      silhouettes.write(s);
    }
    std::this_thread::sleep_for(40ms);
  }
  EXPECT_TRUE(pomnet::test::wait_until([&] { return count() >= 5; }, 20s)) << count() << " detections";

  app.stop();
  ASSERT_EQ(running.wait_for(10s), std::future_status::ready) << "run() did not return after stop()";
  EXPECT_EQ(running.get(), kExitOk) << app.error();
  EXPECT_FALSE(app.serving());
  EXPECT_GE(app.sets_published(), 5u);
  std::lock_guard lock(mutex);
  ASSERT_FALSE(received.empty());
  bool near_alice = false;
  for (const auto& d : received)
    for (const auto& det : d.detections()) near_alice |= std::hypot(det.x() - alice.x(), det.y() - alice.y()) < 0.3;
  EXPECT_TRUE(near_alice);
}

TEST(FusionApp, BadProfileIsARuntimeFailureNamingIt) {
  AppOptions o;
  o.rooms = {kRoomFile};
  o.participant.domain_id = pomnet::test::unique_domain();
  o.participant.profile_file = "/nonexistent/profile.xml";
  o.log_level = spdlog::level::off;
  FusionApp app(o);
  ASSERT_EQ(app.configure(), kExitOk) << app.error();
  EXPECT_EQ(app.run(), kExitRuntime);
  EXPECT_NE(app.error().find("/nonexistent/profile.xml"), std::string::npos) << app.error();
}

// ---------------------------------------------------------------- convert.cpp

TEST(Convert, SilhouetteAndUwbReadingToDomain) {
  pomnet::Silhouette s;
  s.room("lab");
  s.camera("cam2");
  s.capture_time_ns(1'700'000'000'123'456'789);
  s.frame_number(42);
  s.width(160);
  s.height(120);
  s.mask({1, 2, 3, 4});
  const SilhouetteIn in = from_idl(s);
  EXPECT_EQ(in.camera, "cam2");
  EXPECT_EQ(in.capture_ns, 1'700'000'000'123'456'789);
  EXPECT_EQ(in.frame_number, 42u);
  EXPECT_EQ(in.width, 160);
  EXPECT_EQ(in.height, 120);
  ASSERT_EQ(in.mask.size(), 4u);
  EXPECT_EQ(in.mask.data(), s.mask().data()) << "a view into the sample, not a copy";

  pomnet::UwbReading u;
  u.room("lab");
  u.tag("7");
  u.person("alice");
  u.capture_time_ns(99);
  u.x(1.5);
  u.y(-2.25);
  u.z(1.1);
  u.sigma(0.2);
  const align::TagReading r = from_idl(u);
  EXPECT_EQ(r.tag, "7");
  EXPECT_EQ(r.person, "alice");
  EXPECT_EQ(r.time_ns, 99);
  EXPECT_DOUBLE_EQ(r.x, 1.5);
  EXPECT_DOUBLE_EQ(r.y, -2.25);
  EXPECT_DOUBLE_EQ(r.z, 1.1);
  EXPECT_DOUBLE_EQ(r.sigma, 0.2);
}

SetResult a_set() {
  SetResult r;
  r.set_number = 12;
  r.set_time_ns = 5'000;
  r.latest_capture_ns = 4'000;
  r.probability = {0.0, 0.25, 0.5, 1.0, 0.125, 0.75};
  r.iterations = 17;
  r.converged = true;
  r.cameras_used = {"a", "b"};
  r.cameras_missing = {"c"};
  r.tags_used = {"7"};
  TaggedDetection d;
  d.detection.position = {1.25, 2.5};
  d.detection.peak_probability = 0.875;
  d.detection.peak_cell = 3;
  d.detection.total_probability = 1.5;
  d.tag = "7";
  d.person = "alice";
  r.detections.push_back(d);
  for (auto state : {track::TrackState::tentative, track::TrackState::confirmed, track::TrackState::lost}) {
    TrackOut t;
    t.track.id = r.tracks.size() + 1;
    t.track.x = 1;
    t.track.y = 2;
    t.track.vx = 0.5;
    t.track.vy = -0.5;
    t.track.state = state;
    t.track.tag = "7";
    t.track.tag_confidence = 0.75;
    t.track.age_s = 3;
    t.track.since_seen_s = 0.25;
    t.person = "alice";
    r.tracks.push_back(t);
  }
  return r;
}

TEST(Convert, OccupancyMapCarriesTheGridAndTheSet) {
  geometry::Grid grid;
  grid.origin_x = -1;
  grid.origin_y = 2;
  grid.cell_size = 0.5;
  grid.cells_x = 3;
  grid.cells_y = 2;
  const auto m = to_occupancy_map("lab", grid, a_set());
  EXPECT_EQ(m.room(), "lab");
  EXPECT_EQ(m.schema_version(), 1);
  EXPECT_EQ(m.set_number(), 12u);
  EXPECT_EQ(m.set_time_ns(), 5'000);
  EXPECT_EQ(m.cells_x(), 3u);
  EXPECT_EQ(m.cells_y(), 2u);
  const auto c0 = grid.cell_centre(0);
  EXPECT_DOUBLE_EQ(m.origin_x(), c0.x()) << "origin is the centre of cell 0";
  EXPECT_DOUBLE_EQ(m.origin_y(), c0.y());
  EXPECT_DOUBLE_EQ(m.cell_size(), 0.5);
  ASSERT_EQ(m.probability().size(), 6u);
  EXPECT_FLOAT_EQ(m.probability()[1], 0.25f);
  EXPECT_FLOAT_EQ(m.probability()[3], 1.0f);
  EXPECT_EQ(m.iterations(), 17u);
  EXPECT_TRUE(m.converged());
  EXPECT_EQ(m.cameras_used(), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(m.cameras_missing(), (std::vector<std::string>{"c"}));
  EXPECT_EQ(m.tags_used(), (std::vector<std::string>{"7"}));
}

TEST(Convert, DetectionsAndTracksWithLatency) {
  const SetResult set = a_set();
  const auto d = to_detections("lab", set, 10'000);
  EXPECT_EQ(d.room(), "lab");
  EXPECT_EQ(d.set_number(), 12u);
  EXPECT_EQ(d.set_time_ns(), 5'000);
  EXPECT_EQ(d.latency_ns(), 6'000) << "publish time - latest capture";
  EXPECT_EQ(d.cameras_used(), (std::vector<std::string>{"a", "b"}));
  ASSERT_EQ(d.detections().size(), 1u);
  const auto& det = d.detections()[0];
  EXPECT_DOUBLE_EQ(det.x(), 1.25);
  EXPECT_DOUBLE_EQ(det.y(), 2.5);
  EXPECT_FLOAT_EQ(det.probability(), 0.875f);
  EXPECT_FLOAT_EQ(det.mass(), 1.5f);
  EXPECT_EQ(det.cell(), 3u);
  EXPECT_EQ(det.tag(), "7");
  EXPECT_EQ(det.person(), "alice");

  const auto t = to_tracks("lab", set, 10'000);
  EXPECT_EQ(t.room(), "lab");
  EXPECT_EQ(t.latency_ns(), 6'000);
  ASSERT_EQ(t.tracks().size(), 3u);
  EXPECT_EQ(t.tracks()[0].state(), 0) << "tentative";
  EXPECT_EQ(t.tracks()[1].state(), 1) << "confirmed";
  EXPECT_EQ(t.tracks()[2].state(), 2) << "lost";
  EXPECT_EQ(t.tracks()[1].id(), 2u);
  EXPECT_EQ(t.tracks()[1].tag(), "7");
  EXPECT_FLOAT_EQ(t.tracks()[1].tag_confidence(), 0.75f);
  EXPECT_EQ(t.tracks()[1].person(), "alice");
  EXPECT_DOUBLE_EQ(t.tracks()[1].vx(), 0.5);
  EXPECT_DOUBLE_EQ(t.tracks()[1].vy(), -0.5);
  EXPECT_FLOAT_EQ(t.tracks()[1].age_s(), 3.0f);
  EXPECT_FLOAT_EQ(t.tracks()[1].since_seen_s(), 0.25f);
}

}  // namespace
}  // namespace pomnet::fusion
