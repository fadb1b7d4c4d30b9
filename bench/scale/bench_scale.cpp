// bench_scale: many rooms at once across two real pomnet-fusion-server
// processes on this machine (issue 9, point 8). Prints per room the CPU of
// its server, frames sent, sets received, drops, and the capture-to-
// detections latency; and the DDS traffic at start-up (discovery) and in the
// steady state.
//
//   bench_scale [--rooms 16] [--cameras 4] [--fps 25] [--view 160x120]
//               [--servers 2] [--seconds 20] [--discovery-s 6]
//               [--discovery unicast|multicast|server] [--room FILE] [--no-netns]
//
// Set-up: one room file per room (the paper room, four cameras, with the
// given POM view size and id scale-NN), rooms assigned round-robin by
// configuration, each server given its rooms' --room files. One publisher
// PROCESS per camera (one DDS participant, as a camera box on a LAN would
// be): it publishes silhouettes of three people walking (1 % pixel noise,
// RLE) on a common 25 fps schedule stamped with the host clock, so the
// room's cameras align. This program's own participant reads Detections of
// every room and every NodeStatus.
//
// Phases: the servers and publishers start at once; publishers send nothing
// for --discovery-s seconds (only discovery runs); then they publish for
// --seconds; the first 3 s of that are warm-up, not measured.
//
// Traffic: when run as root, the whole bench runs in a network namespace of
// its own (unshare), where the only interface is lo and the only traffic is
// this bench's RTPS: the lo counters of /proc/net/dev give packets and bytes.
// Shared memory is switched off in the profile (every sample goes over UDP,
// as between boxes on a LAN). The start-up figure is everything sent during
// the discovery phase: SPDP and SEDP, plus reliable-writer heartbeats and the
// servers' NodeStatus heartbeats (1 s per room and per server), which also
// run then. Without root, traffic is not reported.
//
// CPU: utime + stime of each server process (and of all camera processes
// together) from /proc/<pid>/stat over the measured window, in % of one
// core. Per room, from its NodeStatus (scale-<server>/<room>) at the start
// and the end of the window: frames received (silhouettes_in), sets solved,
// sets skipped behind (a live server that falls behind solves the newest set
// and counts the older ones it skipped), and drops (every counter with
// "drop" in its name); sets/s read is what this reader received. Latency:
// arrival at this reader minus the set's time (its cameras' capture time),
// p50/p99; and the server's own capture-to-publish latency_ns.
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <regex>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <google/protobuf/text_format.h>

#include "Detections.h"
#include "NodeStatus.h"
#include "Silhouette.h"
#include "../support/walking_frames.hpp"
#include "pomnet/options/options.hpp"
#include "pomnet/child_process.hpp"
#include "pomnet/clock.hpp"
#include "pomnet/config/room.hpp"
#include "pomnet/dds/endpoint.hpp"
#include "pomnet/dds/participant.hpp"
#include "pomnet/dds/partition.hpp"
#include "pomnet/dds/shutdown.hpp"
#include "pomnet/geometry.hpp"
#include "pomnet/rle.hpp"

namespace pomnet {
namespace {

using namespace std::chrono_literals;

struct Args {
  int rooms = 16, cameras = 4, fps = 25, view_w = 160, view_h = 120, servers = 2;
  double seconds = 20, discovery_s = 6;
  std::string discovery = "unicast";
  std::string room_file = POMNET_SOURCE_DIR "/deploy/rooms/paper-room.textproto";
  bool netns = true;
  int domain = 17;
};

std::int64_t now_ns() { return SystemClock::instance().now_ns(); }

// ---------------------------------------------------------------- publisher

// --publish ROOMFILE CAMERA START_NS SECONDS FPS PROFILE DOMAIN: one camera box.
int run_publisher(char** argv) {
  const std::string room_file = argv[0], camera_id = argv[1];
  const std::int64_t start = std::stoll(argv[2]);
  const double seconds = std::stod(argv[3]);
  const int fps = std::stoi(argv[4]);
  auto room = config::load_room(room_file);
  if (!room) {
    std::fprintf(stderr, "%s\n", room.error().c_str());
    return 1;
  }
  int c = 0;
  while (c < room->cameras_size() && room->cameras(c).id() != camera_id) ++c;
  const auto frames = bench::walking_frames(*room, c, 100, fps);
  dds::Participant participant({.domain_id = std::stoi(argv[6]), .profile_file = argv[5], .profile_name = {},
                                .name = "scale-camera-" + room->id() + "-" + camera_id});
  dds::Writer<pomnet::Silhouette> writer(participant,
                                         {.partitions = {dds::partition_for_room(room->id())}, .qos = {}});
  auto& stop = dds::ShutdownSignal::install();
  const std::int64_t period = 1'000'000'000 / fps;
  std::uint64_t sent = 0, failed = 0;
  pomnet::Silhouette s;
  s.room(room->id());
  s.camera(camera_id);
  s.schema_version(1);
  s.width(static_cast<std::uint16_t>(room->cameras(c).view_width()));
  s.height(static_cast<std::uint16_t>(room->cameras(c).view_height()));
  const std::int64_t end = start + static_cast<std::int64_t>(seconds * 1e9);
  for (std::uint64_t f = 0; !stop.stop_requested(); ++f) {
    const std::int64_t due = start + static_cast<std::int64_t>(f) * period;  // common schedule: cameras align
    if (due >= end) break;
    SystemClock::instance().sleep_until(due);
    s.capture_time_ns(now_ns());
    s.frame_number(f);
    s.mask(frames[f % frames.size()]);
    (writer.write(s) ? sent : failed)++;
  }
  std::printf("sent %llu failed %llu\n", static_cast<unsigned long long>(sent),
              static_cast<unsigned long long>(failed));
  return 0;
}

// ------------------------------------------------------------- orchestrator

struct LoCounters {
  std::uint64_t rx_bytes = 0, rx_packets = 0;
};

LoCounters read_lo() {
  std::ifstream in("/proc/net/dev");
  LoCounters c;
  for (std::string line; std::getline(in, line);) {
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string name = line.substr(0, colon);
    name.erase(0, name.find_first_not_of(' '));
    if (name != "lo") continue;
    std::istringstream f(line.substr(colon + 1));
    f >> c.rx_bytes >> c.rx_packets;
  }
  return c;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// utime + stime of a process, seconds.
double cpu_seconds(pid_t pid) {
  const std::string text = read_text("/proc/" + std::to_string(pid) + "/stat");
  const auto close = text.rfind(')');
  if (close == std::string::npos) return 0;
  std::istringstream f(text.substr(close + 2));
  std::string field;
  std::uint64_t utime = 0, stime = 0;
  for (int i = 3; i <= 15 && f >> field; ++i) {
    if (i == 14) utime = std::stoull(field);
    if (i == 15) stime = std::stoull(field);
  }
  return static_cast<double>(utime + stime) / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

std::string profile_text(const Args& a) {
  const char* file = a.discovery == "server"      ? "lan-discovery-server-client.xml"
                     : a.discovery == "multicast" ? "lan-multicast.xml"
                                                  : "loopback.xml";
  std::string text = read_text(POMNET_SOURCE_DIR "/deploy/profiles/" + std::string(file));
  // UDP only: every sample crosses the (loopback) network, as between boxes.
  text = std::regex_replace(text, std::regex(R"(\s*<transport_id>pomnet_shm</transport_id>\s*(?=</userTransports>))"),
                            "\n");
  // One participant per camera: discovery must probe enough participant ids.
  text = std::regex_replace(text, std::regex("<maxInitialPeersRange>[0-9]+</maxInitialPeersRange>"),
                            "<maxInitialPeersRange>" + std::to_string(a.rooms * a.cameras + a.servers + 8) +
                                "</maxInitialPeersRange>");
  text = std::regex_replace(text, std::regex(R"(192\.168\.10\.[0-9]+)"), "127.0.0.1");
  return text;
}

struct RoomSeen {
  std::uint64_t received = 0;
  std::vector<double> e2e_ms, server_ms;
};

int run_bench(const Args& a, const char* self) {
  bool netns = false;
  if (a.netns && ::geteuid() == 0 && ::unshare(CLONE_NEWNET) == 0) {
    netns = std::system("ip link set lo up") == 0;
    // Multicast discovery needs a multicast route; lo is the only interface here.
    if (netns && a.discovery == "multicast")
      netns = std::system("ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo") == 0;
  }
  const auto dir = std::filesystem::temp_directory_path() / ("pomnet-bench-scale-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  auto base = config::load_room(a.room_file);
  if (!base) {
    std::fprintf(stderr, "%s\n", base.error().c_str());
    return 1;
  }
  if (base->cameras_size() < a.cameras) {
    std::fprintf(stderr, "%s has %d cameras, fewer than --cameras %d\n", a.room_file.c_str(), base->cameras_size(),
                 a.cameras);
    return 2;
  }
  std::vector<std::string> room_ids, room_files;
  for (int r = 0; r < a.rooms; ++r) {
    config::Room room = *base;
    char id[32];
    std::snprintf(id, sizeof id, "scale-%02d", r);
    room.set_id(id);
    while (room.cameras_size() > a.cameras) room.mutable_cameras()->RemoveLast();
    for (auto& c : *room.mutable_cameras()) {
      c.set_view_width(static_cast<std::uint32_t>(a.view_w));
      c.set_view_height(static_cast<std::uint32_t>(a.view_h));
    }
    room.clear_uwb();
    std::string text;
    google::protobuf::TextFormat::PrintToString(room, &text);
    const auto file = dir / (std::string(id) + ".textproto");
    std::ofstream(file) << text;
    room_ids.push_back(id);
    room_files.push_back(file.string());
  }
  const auto profile = dir / "profile.xml";
  std::ofstream(profile) << profile_text(a);
  const std::string domain = std::to_string(a.domain);

  // Profile (c): the primary discovery server and its backup, as the profile lists them.
  std::vector<std::unique_ptr<ChildProcess>> discovery_servers;
  if (a.discovery == "server") {
    for (int i = 0; i < 2; ++i)
      discovery_servers.push_back(std::make_unique<ChildProcess>(
          std::vector<std::string>{"/usr/bin/fast-discovery-server", "-i", std::to_string(i), "-l", "127.0.0.1",
                                   "-p", std::to_string(11811 + i)},
          (dir / ("ds" + std::to_string(i) + ".log")).string()));
  }
  const LoCounters at_zero = read_lo();
  const auto t_zero = std::chrono::steady_clock::now();

  // Rooms to servers by configuration: room r on server r % servers.
  std::vector<std::unique_ptr<ChildProcess>> servers;
  std::vector<std::vector<int>> rooms_of(static_cast<std::size_t>(a.servers));
  for (int r = 0; r < a.rooms; ++r) rooms_of[static_cast<std::size_t>(r % a.servers)].push_back(r);
  for (int s = 0; s < a.servers; ++s) {
    std::vector<std::string> argv{POMNET_FUSION_SERVER, "--node-name", "scale-" + std::to_string(s), "--profile",
                                  profile.string(), "--domain", domain, "--log-level", "warn"};
    for (int r : rooms_of[static_cast<std::size_t>(s)]) {
      argv.push_back("--room");
      argv.push_back(room_files[static_cast<std::size_t>(r)]);
    }
    servers.push_back(std::make_unique<ChildProcess>(argv, (dir / ("server-" + std::to_string(s) + ".log")).string()));
  }

  dds::Participant participant({.domain_id = a.domain, .profile_file = profile.string(), .profile_name = {},
                                .name = "scale-bench"});
  std::mutex mutex;
  std::map<std::string, RoomSeen> seen;
  std::map<std::string, pomnet::NodeStatus> status;
  std::atomic<std::int64_t> measure_from{INT64_MAX}, measure_until{INT64_MAX};
  dds::Reader<pomnet::Detections> detections(
      participant, {.partitions = dds::partitions_for_rooms({"*"}), .qos = {}}, [&](const pomnet::Detections& d) {
        const std::int64_t now = now_ns();
        std::lock_guard lock(mutex);
        auto& r = seen[d.room()];
        if (d.set_time_ns() < measure_from.load() || d.set_time_ns() > measure_until.load()) return;
        ++r.received;
        r.e2e_ms.push_back(static_cast<double>(now - d.set_time_ns()) / 1e6);
        r.server_ms.push_back(static_cast<double>(d.latency_ns()) / 1e6);
      });
  dds::Reader<pomnet::NodeStatus> heartbeats(participant, {}, [&](const pomnet::NodeStatus& s) {
    std::lock_guard lock(mutex);
    status[s.node()] = s;
  });

  const std::int64_t start_ns = now_ns() + static_cast<std::int64_t>(a.discovery_s * 1e9);
  std::vector<std::unique_ptr<ChildProcess>> cameras;
  for (int r = 0; r < a.rooms; ++r)
    for (int c = 0; c < a.cameras; ++c)
      cameras.push_back(std::make_unique<ChildProcess>(
          std::vector<std::string>{self, "--publish", room_files[static_cast<std::size_t>(r)],
                                   base->cameras(c).id(), std::to_string(start_ns), std::to_string(a.seconds),
                                   std::to_string(a.fps), profile.string(), domain},
          (dir / ("camera-" + std::to_string(r) + "-" + std::to_string(c) + ".log")).string()));

  // Discovery phase: nothing is published yet.
  SystemClock::instance().sleep_until(start_ns);
  const LoCounters at_start = read_lo();
  const double discovery_wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_zero).count();
  SystemClock::instance().sleep_until(start_ns + 3'000'000'000LL);  // warm-up
  // The window starts once every room's heartbeat has arrived (on a loaded
  // machine discovery of all 67 participants can take longer than the
  // discovery phase).
  auto all_heartbeats = [&] {
    std::lock_guard lock(mutex);
    for (int r = 0; r < a.rooms; ++r)
      if (!status.count("scale-" + std::to_string(r % a.servers) + "/" + room_ids[static_cast<std::size_t>(r)]))
        return false;
    return true;
  };
  while (!all_heartbeats() && now_ns() < start_ns + static_cast<std::int64_t>(a.seconds * 1e9) - 4'000'000'000LL)
    std::this_thread::sleep_for(100ms);
  measure_from = now_ns();
  std::map<std::string, std::map<std::string, std::uint64_t>> at_warm_up;  // node -> counter -> value
  {
    std::lock_guard lock(mutex);
    for (const auto& [node, st] : status) {
      for (const auto& c : st.counters()) at_warm_up[node][c.name()] = c.value();
      at_warm_up[node]["time_ns"] = static_cast<std::uint64_t>(st.time_ns());
    }
  }
  const LoCounters at_warm = read_lo();
  std::vector<double> cpu0;
  for (auto& s : servers) cpu0.push_back(cpu_seconds(s->pid()));
  double cameras_cpu0 = 0;
  for (auto& c : cameras) cameras_cpu0 += cpu_seconds(c->pid());
  const double self_cpu0 = cpu_seconds(::getpid());
  const auto t0 = std::chrono::steady_clock::now();
  const std::int64_t end_ns = start_ns + static_cast<std::int64_t>(a.seconds * 1e9);
  SystemClock::instance().sleep_until(end_ns - 500'000'000LL);
  const double window = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  measure_until = now_ns();
  std::vector<double> cpu_pct;
  for (std::size_t s = 0; s < servers.size(); ++s)
    cpu_pct.push_back(100.0 * (cpu_seconds(servers[s]->pid()) - cpu0[s]) / window);
  double cameras_cpu = 0;
  for (auto& c : cameras) cameras_cpu += cpu_seconds(c->pid());
  cameras_cpu = 100.0 * (cameras_cpu - cameras_cpu0) / window;
  const double self_cpu = 100.0 * (cpu_seconds(::getpid()) - self_cpu0) / window;
  const LoCounters at_end = read_lo();
  // The heartbeats of the window's end (1 s period), then freeze them.
  std::this_thread::sleep_for(1200ms);
  std::map<std::string, std::map<std::string, std::uint64_t>> at_end_counters;
  {
    std::lock_guard lock(mutex);
    for (const auto& [node, st] : status) {
      for (const auto& c : st.counters()) at_end_counters[node][c.name()] = c.value();
      at_end_counters[node]["time_ns"] = static_cast<std::uint64_t>(st.time_ns());
    }
  }
  auto delta = [&](const std::string& node, const std::string& counter) {
    return at_end_counters[node][counter] - at_warm_up[node][counter];
  };
  // A counter's rate between the two heartbeats it was read from.
  auto rate = [&](const std::string& node, const std::string& counter) {
    const double span = static_cast<double>(delta(node, "time_ns")) / 1e9;
    return span > 0 ? static_cast<double>(delta(node, counter)) / span : 0.0;
  };

  std::uint64_t camera_frames = 0, camera_failed = 0;
  std::vector<std::uint64_t> room_frames(static_cast<std::size_t>(a.rooms), 0);
  for (std::size_t k = 0; k < cameras.size(); ++k) {
    cameras[k]->wait_for_exit(10s);
    unsigned long long sent = 0, failed = 0;
    if (std::sscanf(cameras[k]->log().c_str(), "sent %llu failed %llu", &sent, &failed) == 2) {
      camera_frames += sent;
      camera_failed += failed;
      room_frames[k / static_cast<std::size_t>(a.cameras)] += sent;
    }
  }

  std::printf("bench_scale: %d rooms x %d cameras at %d fps, POM view %dx%d, %d fusion servers, %s discovery, "
              "%.1f s measured after %.1f s of warm-up; one process per camera (%d), shared memory off\n",
              a.rooms, a.cameras, a.fps, a.view_w, a.view_h, a.servers, a.discovery.c_str(), window,
              static_cast<double>(measure_from.load() - start_ns) / 1e9,
              a.rooms * a.cameras);
  std::printf("machine: %u cores; load average at the end: ", std::thread::hardware_concurrency());
  {
    std::ifstream la("/proc/loadavg");
    std::string l;
    std::getline(la, l);
    std::printf("%s\n", l.c_str());
  }
  std::printf("camera processes: %llu frames sent, %llu refused by DDS\n\n",
              static_cast<unsigned long long>(camera_frames), static_cast<unsigned long long>(camera_failed));
  std::printf("per room, over the measured window (rates from the room's NodeStatus heartbeats at its start and "
              "end; expected: frames %d/s, sets %d/s):\n",
              a.cameras * a.fps, a.fps);
  std::printf("%-9s %-3s %6s %7s %8s %7s %7s %7s %6s %8s %8s %8s %8s\n", "room", "srv", "CPU %", "frames",
              "frames/s", "sets/s", "skipped", "sets/s", "drops", "e2e p50", "e2e p99", "srv p50", "srv p99");
  std::printf("%-9s %-3s %6s %7s %8s %7s %7s %7s %6s %8s %8s %8s %8s\n", "", "", "", "sent", "received",
              "solved", "behind/s", "read", "", "ms", "ms", "ms", "ms");
  std::lock_guard lock(mutex);
  std::uint64_t total_received = 0, total_drops = 0, total_skipped = 0;
  for (int r = 0; r < a.rooms; ++r) {
    const std::string& id = room_ids[static_cast<std::size_t>(r)];
    const int s = r % a.servers;
    const std::string node = "scale-" + std::to_string(s) + "/" + id;
    std::uint64_t drops = 0;
    for (const auto& [name, value] : at_end_counters[node])
      if (name.find("drop") != std::string::npos) drops += value - at_warm_up[node][name];
    const auto& rs = seen[id];
    total_received += rs.received;
    total_drops += drops;
    total_skipped += delta(node, "sets_skipped_behind");
    std::printf("%-9s %-3d %6.1f %7llu %8.1f %7.1f %7.1f %7.1f %6llu %8.1f %8.1f %8.1f %8.1f\n", id.c_str(), s,
                cpu_pct[static_cast<std::size_t>(s)],
                static_cast<unsigned long long>(room_frames[static_cast<std::size_t>(r)]),
                rate(node, "silhouettes_in"), rate(node, "sets_solved"), rate(node, "sets_skipped_behind"),
                static_cast<double>(rs.received) / window,
                static_cast<unsigned long long>(drops), percentile(rs.e2e_ms, 0.5), percentile(rs.e2e_ms, 0.99),
                percentile(rs.server_ms, 0.5), percentile(rs.server_ms, 0.99));
  }
  std::printf("\nservers:");
  for (std::size_t s = 0; s < servers.size(); ++s) std::printf("  scale-%zu %.1f %% of one core", s, cpu_pct[s]);
  std::printf("\ncamera processes (%zu): %.1f %% of one core together; this reader: %.1f %%\n", cameras.size(),
              cameras_cpu, self_cpu);
  std::printf("all rooms: %.1f sets/s read (%d sent), %llu skipped behind, %llu drops counted in NodeStatus\n",
              static_cast<double>(total_received) / window, a.rooms * a.fps,
              static_cast<unsigned long long>(total_skipped), static_cast<unsigned long long>(total_drops));
  for (const auto& [node, st] : status) {
    std::string nonzero;
    for (const auto& c : st.counters())
      if (c.value() > 0 && (c.name().find("drop") != std::string::npos || c.name().find("ignored") != std::string::npos ||
                            c.name().find("error") != std::string::npos))
        nonzero += " " + c.name() + "=" + std::to_string(c.value());
    if (!nonzero.empty()) std::printf("  %s:%s\n", node.c_str(), nonzero.c_str());
  }
  if (netns) {
    const double d_pk = static_cast<double>(at_start.rx_packets - at_zero.rx_packets);
    const double d_b = static_cast<double>(at_start.rx_bytes - at_zero.rx_bytes);
    std::printf("\ntraffic on lo (this bench alone, own network namespace):\n");
    std::printf("  start-up (discovery phase, %.1f s, %d participants, no samples yet): %.0f packets, %.2f MB "
                "(%.0f packets/s, %.1f kB/s)\n",
                discovery_wall, a.rooms * a.cameras + a.servers + 1, d_pk, d_b / 1e6, d_pk / discovery_wall,
                d_b / 1e3 / discovery_wall);
    const double s_pk = static_cast<double>(at_end.rx_packets - at_warm.rx_packets);
    const double s_b = static_cast<double>(at_end.rx_bytes - at_warm.rx_bytes);
    std::printf("  steady state (%.1f s): %.0f packets/s, %.2f MB/s\n", window, s_pk / window, s_b / 1e6 / window);
  } else {
    std::printf("\ntraffic: not measured (needs root for a network namespace of its own)\n");
  }

  for (auto& s : servers) s->stop(5s);
  for (auto& d : discovery_servers) d->stop(3s);
  std::filesystem::remove_all(dir);
  return 0;
}

}  // namespace
}  // namespace pomnet

int main(int argc, char** argv) {
  if (argc >= 9 && std::string_view(argv[1]) == "--publish") return pomnet::run_publisher(argv + 2);
  namespace options = pomnet::options;
  pomnet::Args a;
  CLI::App app{"Runs fusion servers for N rooms of M cameras, each camera its own publishing process\n"
               "(in its own network namespace), and prints the servers' load and latency.", "bench_scale"};
  options::setup(app, "[options]");
  app.add_option("--rooms", a.rooms, "rooms")->option_text("N")->check(options::whole(1, 10000));
  app.add_option("--cameras", a.cameras, "cameras per room")->option_text("N")->check(options::whole(1, 64));
  app.add_option("--fps", a.fps, "frames per second of each camera")->option_text("N")->check(options::whole(1, 1000));
  options::add_parsed(
      app, "--view", "WxH", "POM view size of every camera",
      [&a](const std::string& v) {
        const auto x = v.find('x');
        std::string w = v.substr(0, x), h = x == std::string::npos ? "" : v.substr(x + 1);
        if (x == std::string::npos || !options::whole(1, 10000)(w).empty() || !options::whole(1, 10000)(h).empty())
          return pomnet::Status::error("needs WxH, e.g. 160x120, not '" + v + "'");
        a.view_w = std::stoi(w);
        a.view_h = std::stoi(h);
        return pomnet::Status::ok_status();
      },
      std::to_string(a.view_w) + "x" + std::to_string(a.view_h));
  app.add_option("--servers", a.servers, "fusion servers sharing the rooms")
      ->option_text("N")
      ->check(options::whole(1, 1000));
  options::add_seconds(app, "--seconds", a.seconds, "how long the cameras publish", 5, 1e6);
  options::add_seconds(app, "--discovery-s", a.discovery_s, "time given to discovery before publishing", 0, 3600);
  app.add_option("--discovery", a.discovery, "DDS discovery")
      ->option_text("unicast|multicast|server")
      ->check(options::one_of({"unicast", "multicast", "server"}));
  app.add_option("--room", a.room_file, "the room every room copies")->option_text("FILE");
  app.add_flag_callback("--no-netns", [&a] { a.netns = false; }, "no network namespaces (all on loopback)");
  app.add_option("--domain", a.domain, "DDS domain id, 0..232")->option_text("N")->check(options::whole(0, 232));
  if (const auto code = options::parse(app, argc, argv)) return *code;
  try {
    return pomnet::run_bench(a, "/proc/self/exe");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_scale: %s\n", e.what());
    return 1;
  }
}
