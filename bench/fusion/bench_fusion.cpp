// bench_fusion: how many rooms one fusion server sustains at 25 frames/s, and
// the capture-to-publish latency, over real DDS between two participants of
// this process (loopback profile).
//
// Each room is the paper room (four cameras) with the POM view size given;
// a publisher thread sends, every 40 ms and for every room, one silhouette per
// camera (three people walking, 1 % pixel noise, RLE), stamped with the host
// clock. A FusionServer (the same class pomnet-fusion-server runs) solves the
// rooms, each on its own thread; a reader takes the Detections.
//
//   bench_fusion [--rooms N] [--view WxH] [--seconds S] [--missing-camera]
//                [--max-wait-ms N] [--profile FILE] [--domain N]
// A room is "sustained" when it published >= 95 % of the frame sets sent
// with no set skipped for being behind. "solve" is the median CPU time of
// the solver per set (last ten seconds), "iter" the last set's iterations.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "../support/walking_frames.hpp"
#include "Detections.h"
#include "Silhouette.h"
#include "pomnet/clock.hpp"
#include "pomnet/config/room.hpp"
#include "pomnet/dds/participant_options.hpp"
#include "pomnet/options/options.hpp"
#include "pomnet/dds/endpoint.hpp"
#include "pomnet/dds/participant.hpp"
#include "pomnet/dds/partition.hpp"
#include "pomnet/fusion/server.hpp"
#include "pomnet/geometry.hpp"
#include "pomnet/rle.hpp"

namespace pomnet {
namespace {

struct Args {
  int rooms = 1;
  int view_w = 320, view_h = 240;
  double seconds = 10;
  bool missing_camera = false;
  std::chrono::milliseconds max_wait = fusion::ServerOptions{}.max_wait;
  std::string profile = POMNET_SOURCE_DIR "/deploy/profiles/loopback.xml";
  int domain = 88;
};

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

}  // namespace

int bench_main(int argc, char** argv) {
  Args a;
  CLI::App app{"Runs the fusion server in this process on N simulated rooms over loopback DDS and prints\n"
               "its latency and throughput.", "bench_fusion"};
  options::setup(app, "[options]");
  app.add_option("--rooms", a.rooms, "rooms served")->option_text("N")->check(options::whole(1, 1000));
  options::add_parsed(
      app, "--view", "WxH", "POM view size of every camera",
      [&a](const std::string& v) {
        const auto x = v.find('x');
        std::string w = v.substr(0, x), h = x == std::string::npos ? "" : v.substr(x + 1);
        if (x == std::string::npos || !options::whole(1, 10000)(w).empty() || !options::whole(1, 10000)(h).empty())
          return Status::error("needs WxH, e.g. 320x240, not '" + v + "'");
        a.view_w = std::stoi(w);
        a.view_h = std::stoi(h);
        return Status::ok_status();
      },
      std::to_string(a.view_w) + "x" + std::to_string(a.view_h));
  options::add_seconds(app, "--seconds", a.seconds, "how long to publish", 0.1, 1e6);
  app.add_flag("--missing-camera", a.missing_camera, "one camera of each room publishes nothing");
  options::add_parsed(
      app, "--max-wait-ms", "N", "the server's --max-wait-ms",
      [&a](const std::string& v) {
        std::string t = v;
        if (auto e = options::whole(0, 60000)(t); !e.empty()) return Status::error(e);
        a.max_wait = std::chrono::milliseconds(std::stoi(v));
        return Status::ok_status();
      },
      std::to_string(a.max_wait.count()));
  std::string profile_name;
  dds::add_participant_options(app, a.profile, profile_name, a.domain);
  if (const auto code = options::parse(app, argc, argv)) return *code;
  auto base = config::load_room(POMNET_SOURCE_DIR "/deploy/rooms/paper-room.textproto");
  if (!base) {
    std::fprintf(stderr, "%s\n", base.error().c_str());
    return 1;
  }
  std::vector<config::Room> rooms;
  for (int r = 0; r < a.rooms; ++r) {
    config::Room room = *base;
    room.set_id("bench-" + std::to_string(r));
    for (auto& c : *room.mutable_cameras()) {
      c.set_view_width(static_cast<std::uint32_t>(a.view_w));
      c.set_view_height(static_cast<std::uint32_t>(a.view_h));
    }
    auto valid = config::validate_room(room, "bench room");
    if (!valid) {
      std::fprintf(stderr, "%s\n", valid.error().c_str());
      return 1;
    }
    rooms.push_back(*valid);
  }
  std::vector<std::vector<std::vector<std::uint8_t>>> frames;  // [camera][frame]
  for (int c = 0; c < rooms[0].cameras_size(); ++c) frames.push_back(bench::walking_frames(rooms[0], c, 100, 25));
  const int cameras = rooms[0].cameras_size() - (a.missing_camera ? 1 : 0);

  dds::Participant server_side({.domain_id = a.domain, .profile_file = a.profile, .profile_name = {}, .name = "bench-server"});
  dds::Participant edge_side({.domain_id = a.domain, .profile_file = a.profile, .profile_name = {}, .name = "bench-edges"});
  fusion::ServerOptions options;
  options.max_wait = a.max_wait;
  fusion::FusionServer server(server_side, rooms, options);
  server.start();

  std::mutex mutex;
  std::map<std::string, std::vector<double>> latency_ms;
  dds::Reader<pomnet::Detections> reader(edge_side, {.partitions = dds::partitions_for_rooms({"*"}), .qos = {}},
                                         [&](const pomnet::Detections& d) {
                                           std::lock_guard lock(mutex);
                                           latency_ms[d.room()].push_back(static_cast<double>(d.latency_ns()) / 1e6);
                                         });
  std::vector<std::unique_ptr<dds::Writer<pomnet::Silhouette>>> writers;
  for (const auto& room : rooms)
    writers.push_back(std::make_unique<dds::Writer<pomnet::Silhouette>>(
        edge_side, dds::WriterOptions{.partitions = {dds::partition_for_room(room.id())}, .qos = {}}));
  for (auto& w : writers) w->wait_for_matched(1, std::chrono::seconds(10));
  reader.wait_for_matched(a.rooms, std::chrono::seconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));

  std::printf("bench_fusion: %d room(s) x %d cameras%s, %dx%d views, %.0f s at 25 frames/s, hardware threads %u\n",
              a.rooms, cameras, a.missing_camera ? " (one of four missing)" : "", a.view_w, a.view_h, a.seconds,
              std::thread::hardware_concurrency());
  auto& clock = SystemClock::instance();
  const TimeNs start = clock.now_ns();
  const int sets = static_cast<int>(a.seconds * 25);
  pomnet::Silhouette s;
  s.schema_version(1);
  s.width(static_cast<std::uint16_t>(a.view_w));
  s.height(static_cast<std::uint16_t>(a.view_h));
  for (int f = 0; f < sets; ++f) {
    clock.sleep_until(start + f * 40 * kNsPerMs);
    for (int r = 0; r < a.rooms; ++r) {
      s.room(rooms[static_cast<std::size_t>(r)].id());
      for (int c = 0; c < cameras; ++c) {
        s.camera(rooms[0].cameras(c).id());
        s.frame_number(static_cast<std::uint64_t>(f));
        s.capture_time_ns(clock.now_ns());
        s.mask(frames[static_cast<std::size_t>(c)][static_cast<std::size_t>(f % 100)]);
        writers[static_cast<std::size_t>(r)]->write(s);
      }
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  server.stop();

  int sustained = 0;
  std::vector<double> all;
  std::printf("%-9s %8s %8s %8s %10s %10s %12s %6s\n", "room", "sent", "solved", "skipped", "p50 [ms]", "p99 [ms]",
              "solve [ms]", "iter");
  for (std::size_t r = 0; r < rooms.size(); ++r) {
    const auto& status = server.room_status(r);
    const auto solved = status.counter_value("sets_published");
    const auto skipped = status.counter_value("sets_skipped_behind");
    std::vector<double> lat;
    {
      std::lock_guard lock(mutex);
      lat = latency_ms[rooms[r].id()];
    }
    all.insert(all.end(), lat.begin(), lat.end());
    const bool ok = solved >= static_cast<std::uint64_t>(sets * 95 / 100) && skipped == 0;
    sustained += ok ? 1 : 0;
    std::printf("%-9s %8d %8llu %8llu %10.1f %10.1f %12.1f %6.0f %s\n", rooms[r].id().c_str(), sets,
                static_cast<unsigned long long>(solved), static_cast<unsigned long long>(skipped),
                percentile(lat, 0.5), percentile(lat, 0.99), status.gauge_value("solve_cpu_ms_p50"),
                status.gauge_value("iterations"), ok ? "sustained" : "falls behind");
  }
  std::printf("all rooms: latency p50 %.1f ms, p99 %.1f ms; %d of %d rooms sustained 25 frames/s\n",
              percentile(all, 0.5), percentile(all, 0.99), sustained, a.rooms);
  if (!a.missing_camera)
    std::printf("target p99 < 60 ms with every camera: %s\n", percentile(all, 0.99) < 60 ? "MET" : "MISSED");
  else
    std::printf("target p99 < deadline (100 ms) + solve time with one camera missing: p99 %.1f ms\n",
                percentile(all, 0.99));
  return 0;
}

}  // namespace pomnet

int main(int argc, char** argv) { return pomnet::bench_main(argc, argv); }
