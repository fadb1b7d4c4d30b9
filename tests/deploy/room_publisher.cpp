// deploy_room_publisher: stands in for a room's edge processes in the
// deployment tests. Publishes, for S seconds, a Silhouette of one person at
// (x, y) for every camera of the room at 25 fps and a UwbReading of tag 7
// there at 5 Hz, in the room's partition, with a NodeStatus heartbeat.
//   deploy_room_publisher --room FILE --seconds S [--x X --y Y] [--walk R] [--cameras a,b|none]
//                         [--uwb dds|none|udp://ADDR:PORT] [--node NAME] [--scene-offset S] [DDS options]
// --cameras: only these cameras (one camera box); none: UWB only.
// --walk R: the person walks a circle of radius R around (x, y), one turn in
//   8 s of UTC time, so that several publishers agree where she is.
// --scene-offset S: for a run under faketime shifted by S: the person is drawn
//   where she is at the true time (local clock - S) while capture times keep
//   the local clock, as a camera box with a skewed clock would stamp them.
// --uwb udp://ADDR:PORT: the readings go as 40-byte location packets to a
//   pomnet-edge-uwb listening there (the UWB gateway box) instead of DDS.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "Silhouette.h"
#include "UwbReading.h"
#include "pomnet/clock.hpp"
#include "pomnet/config/room.hpp"
#include "pomnet/dds/endpoint.hpp"
#include "pomnet/dds/participant.hpp"
#include "pomnet/dds/partition.hpp"
#include "pomnet/dds/shutdown.hpp"
#include "pomnet/dds/status_registry.hpp"
#include "pomnet/dds/status_reporter.hpp"
#include "pomnet/edge_uwb/parse.hpp"
#include "pomnet/geometry.hpp"
#include "pomnet/dds/participant_options.hpp"
#include "pomnet/options/options.hpp"
#include "pomnet/rle.hpp"
#include "../support/ideal_mask.hpp"

namespace pomnet {
namespace {

int run(int argc, char** argv) {
  std::string room_file;
  double seconds = 5, x = 1.6, y = 2.4, walk = 0, scene_offset = 0;
  std::vector<std::string> cameras;
  std::string uwb_mode = "dds", node;
  dds::ParticipantOptions dds_options;
  dds_options.name = "deploy-room-publisher";
  {
    CLI::App app{"Stands in for a room's edge processes in the deployment tests.", "deploy_room_publisher"};
    options::setup(app, "--room FILE [options]");
    app.add_option("--room", room_file, "the room description")->option_text("FILE")->required();
    options::add_seconds(app, "--seconds", seconds, "how long to publish", 1e-9, 1e9);
    app.add_option("--x", x, "the person's position in the room, metres")->option_text("X")->check(options::non_negative());
    app.add_option("--y", y, "the person's position in the room, metres")->option_text("Y")->check(options::non_negative());
    app.add_option("--walk", walk, "walk a circle of this radius around (x, y), one turn in 8 s")
        ->option_text("R")
        ->check(options::non_negative());
    app.add_option("--scene-offset", scene_offset, "draw the person at the local clock minus S seconds (faketime runs)")
        ->option_text("S");
    options::add_list(app, "--cameras", "A,B", cameras, "only these cameras (one camera box); none: UWB only");
    app.add_option("--uwb", uwb_mode, "where the UWB readings go")
        ->option_text("dds|none|udp://ADDR:PORT")
        ->check(CLI::Validator(
            [](std::string& v) -> std::string {
              if (v == "dds" || v == "none") return {};
              std::string where = v.rfind("udp://", 0) == 0 ? v.substr(6) : std::string();
              if (where.empty() || !options::host_port()(where).empty())
                return "takes dds, none or udp://ADDR:PORT, not '" + v + "'";
              return {};
            },
            ""));
    app.add_option("--node", node, "the heartbeat's node name")->option_text("NAME");
    dds::add_participant_options(app, dds_options);
    if (const auto code = options::parse(app, argc, argv)) return *code;
  }
  auto loaded = config::load_room(room_file);
  if (!loaded.ok()) {
    std::fprintf(stderr, "deploy_room_publisher: %s: %s\n", room_file.c_str(), loaded.error().c_str());
    return 3;
  }
  const config::Room room = *loaded;
  struct Cam {
    int index;
    std::string id;
    int w, h;
    std::vector<std::uint8_t> mask;
  };
  // Where the person is at local time t.
  auto position = [&](TimeNs t) -> Eigen::Vector2d {
    if (walk <= 0) return {x, y};
    const double scene_s = static_cast<double>(t) / 1e9 - scene_offset;
    const double angle = 2 * 3.14159265358979 * std::fmod(scene_s, 8.0) / 8.0;
    return {x + walk * std::cos(angle), y + walk * std::sin(angle)};
  };
  std::vector<Cam> cams;
  for (int c = 0; c < room.cameras_size(); ++c) {
    auto listed = [&](const std::string& id) { return std::find(cameras.begin(), cameras.end(), id) != cameras.end(); };
    if (listed("none") || (!cameras.empty() && !listed(room.cameras(c).id())))
      continue;
    const int w = static_cast<int>(room.cameras(c).view_width());
    const int h = static_cast<int>(room.cameras(c).view_height());
    cams.push_back({c, room.cameras(c).id(), w, h, testing::ideal_mask_rle(room, c, {{x, y}})});
  }

  // The UWB gateway's input: DIMENSION4-style packets over UDP.
  int udp = -1;
  sockaddr_in to{};
  if (uwb_mode.rfind("udp://", 0) == 0) {
    const std::string where = uwb_mode.substr(6);
    const auto colon = where.rfind(':');
    to.sin_family = AF_INET;
    if (colon == std::string::npos || ::inet_pton(AF_INET, where.substr(0, colon).c_str(), &to.sin_addr) != 1) {
      std::fprintf(stderr, "deploy_room_publisher: --uwb %s: not udp://IPV4:PORT\n", uwb_mode.c_str());
      return 2;
    }
    to.sin_port = htons(static_cast<std::uint16_t>(std::stoi(where.substr(colon + 1))));
    udp = ::socket(AF_INET, SOCK_DGRAM, 0);
  }

  try {
  dds::Participant participant(dds_options);
  const std::vector<std::string> partition{dds::partition_for_room(room.id())};
  dds::Writer<pomnet::Silhouette> silhouettes(participant, {.partitions = partition, .qos = {}});
  dds::Writer<pomnet::UwbReading> uwb(participant, {.partitions = partition, .qos = {}});
  dds::StatusRegistry registry("running");
  auto& frames = registry.counter("frames_out");
  dds::StatusReporter reporter(participant, registry,
                               {.node = node.empty() ? "deploy-room-publisher/" + room.id() : node,
                                .kind = cams.empty() ? "edge-uwb" : "edge-camera",
                                .room = room.id(),
                                .period = std::chrono::milliseconds(1000),
                                .rate_counter = "frames_out",
                                .partitions = {}});
  reporter.start();
  auto& stop = dds::ShutdownSignal::install();
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  auto next = std::chrono::steady_clock::now();
  for (std::uint64_t f = 0; std::chrono::steady_clock::now() < end && !stop.stop_requested(); ++f) {
    const TimeNs t = SystemClock::instance().now_ns();
    const Eigen::Vector2d at = position(t);
    for (auto& c : cams) {
      if (walk > 0) c.mask = testing::ideal_mask_rle(room, c.index, {at});
      pomnet::Silhouette s;
      s.room(room.id());
      s.camera(c.id);
      s.schema_version(1);
      s.capture_time_ns(t);
      s.frame_number(f);
      s.width(static_cast<uint16_t>(c.w));
      s.height(static_cast<uint16_t>(c.h));
      s.mask(c.mask);
      silhouettes.write(s);
    }
    frames.inc();
    if (f % 5 == 0 && udp >= 0) {
      edge_uwb::PacketFields p;
      p.tag = 7;
      p.x = static_cast<float>(at.x());
      p.y = static_cast<float>(at.y());
      p.z = 1.0f;
      p.variance = 0.04f;
      p.time = t;
      std::array<std::uint8_t, edge_uwb::kPacketSize> bytes{};
      edge_uwb::encode_packet(p, bytes);
      ::sendto(udp, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
    } else if (f % 5 == 0 && uwb_mode == "dds") {
      pomnet::UwbReading r;
      r.room(room.id());
      r.tag("7");
      r.schema_version(1);
      r.capture_time_ns(t);
      r.x(at.x());
      r.y(at.y());
      r.z(1.0);
      r.sigma(0.2);
      uwb.write(r);
    }
    next += std::chrono::milliseconds(40);
    std::this_thread::sleep_until(next);
  }
  reporter.stop();
  if (udp >= 0) ::close(udp);
  std::printf("published %llu frames\n", static_cast<unsigned long long>(frames.value()));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "deploy_room_publisher: DDS: %s\n", e.what());
    return 3;
  }
  return 0;
}

}  // namespace
}  // namespace pomnet

int main(int argc, char** argv) { return pomnet::run(argc, argv); }
