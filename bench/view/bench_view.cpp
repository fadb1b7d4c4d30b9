// bench_view: pomnet view's figures (issue 21) with a real `pomnet view`
// process on the loopback profile.
//
//   bench_view [--rooms-list 1,8] [--seconds 10] [--warmup 3] [--image-rate 5]
//
// Per scenario (N rooms, one WebSocket client subscribed to every channel;
// then N rooms with no client): this process publishes, for each room (the
// paper room renamed bench-NN), what a live room sends at 25 sets/s: four
// cameras' silhouettes (320x240 views, three people walking, RLE), an
// OccupancyMap (36x35 cells), Detections (3 people, one tagged), Tracks (3),
// and UWB readings of 3 tags at 12.5 Hz; plus the stamp of each Detections
// (set_time_ns = the moment just before the DDS write).
// Figures, over the measured window after the warm-up:
//   - latency DDS -> WebSocket client: arrival at the client (the CDR
//     detections channel, decoded) minus set_time_ns, p50/p99; the same for
//     this process's own DDS reader; "added" = WebSocket arrival minus DDS
//     arrival of the same set, p50/p99 (target p99 <= 50 ms);
//   - the view process's CPU (utime + stime from /proc) in % of one core
//     (target <= 10 % for 8 rooms);
//   - what the client received (messages and bytes per second).
//
// CLI11's detail::split, inlined at -O2, trips GCC 12's -Wnull-dereference
// (a false positive inside /usr/include/CLI, where the system-header
// exemption no longer applies at that stage): off for this file.
#pragma GCC diagnostic ignored "-Wnull-dereference"
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../support/walking_frames.hpp"
#include "pomnet/child_process.hpp"
#include "pomnet/clock.hpp"
#include "pomnet/config/room.hpp"
#include "pomnet/dds/cdr.hpp"
#include "pomnet/dds/endpoint.hpp"
#include "pomnet/dds/participant.hpp"
#include "pomnet/dds/partition.hpp"
#include "pomnet/view/protocol.hpp"
#include "pomnet/view/ws_client.hpp"

namespace pomnet {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

const std::string kPaperRoom = POMNET_SOURCE_DIR "/deploy/rooms/paper-room.textproto";
const std::string kProfile = POMNET_SOURCE_DIR "/deploy/profiles/loopback.xml";

std::int64_t now_ns() { return SystemClock::instance().now_ns(); }

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

double cpu_seconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto close = s.rfind(')');
  if (close == std::string::npos) return 0;
  std::istringstream rest(s.substr(close + 2));
  std::string field;
  double utime = 0, stime = 0;
  for (int i = 3; i <= 15 && rest >> field; ++i) {
    if (i == 14) utime = std::stod(field);
    if (i == 15) stime = std::stod(field);
  }
  return (utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

struct RoomFeed {
  std::string id;
  config::Room room;
  std::vector<std::vector<std::vector<std::uint8_t>>> frames;  // per camera
  std::unique_ptr<dds::Writer<pomnet::Silhouette>> sil;
  std::unique_ptr<dds::Writer<pomnet::OccupancyMap>> occ;
  std::unique_ptr<dds::Writer<pomnet::Detections>> det;
  std::unique_ptr<dds::Writer<pomnet::Tracks>> trk;
  std::unique_ptr<dds::Writer<pomnet::UwbReading>> uwb;
};

struct Figures {
  int rooms = 0;
  bool client = false;
  double cpu_pct = 0;
  std::size_t sets = 0, at_client = 0, at_dds = 0;
  std::vector<double> ws_ms, dds_ms, added_ms;
  std::uint64_t client_messages = 0, client_bytes = 0;
};

// (room, set_number) -> arrival ns
using Arrivals = std::map<std::pair<std::string, std::uint64_t>, std::int64_t>;

Figures run(int rooms, bool with_client, double seconds, double warmup, double image_rate,
            const fs::path& dir, int domain, int port) {
  Figures f;
  f.rooms = rooms;
  f.client = with_client;
  auto base = config::load_room(kPaperRoom);
  if (!base.ok()) throw std::runtime_error(base.error());
  std::unique_ptr<dds::Participant> participant_owner;  // outlives the feeds' writers
  std::vector<RoomFeed> feeds(static_cast<std::size_t>(rooms));
  std::vector<std::string> view_args{POMNET_EXE,
                                     "view",
                                     "--listen",
                                     "127.0.0.1:" + std::to_string(port),
                                     "--quiet",
                                     "--image-rate",
                                     std::to_string(image_rate),
                                     "--profile",
                                     kProfile,
                                     "--domain",
                                     std::to_string(domain)};
  for (int r = 0; r < rooms; ++r) {
    char id[32];
    std::snprintf(id, sizeof id, "bench-%02d", r);
    auto& feed = feeds[static_cast<std::size_t>(r)];
    feed.id = id;
    feed.room = *base;
    feed.room.set_id(id);
    const fs::path file = dir / (feed.id + ".textproto");
    std::ofstream(file) << config::room_to_text(feed.room);
    view_args.push_back("--room");
    view_args.push_back(file.string());
    for (int c = 0; c < feed.room.cameras_size(); ++c)
      feed.frames.push_back(bench::walking_frames(feed.room, c, 50, 25));
  }
  ChildProcess view(view_args, (dir / ("view-" + std::to_string(rooms) + ".log")).string());
  bool up = false;
  for (int i = 0; i < 200 && !up; ++i) {
    view::WsClient probe({});
    up = probe.connect("ws://127.0.0.1:" + std::to_string(port) + "/", 1s);
    if (!up) std::this_thread::sleep_for(100ms);
  }
  if (!up) throw std::runtime_error("pomnet view did not come up: " + view.log());

  participant_owner =
      std::make_unique<dds::Participant>(dds::ParticipantOptions{domain, kProfile, "", "bench-view"});
  dds::Participant& participant = *participant_owner;
  for (auto& feed : feeds) {
    const dds::WriterOptions wo{{dds::partition_for_room(feed.id)}, {}};
    feed.sil = std::make_unique<dds::Writer<pomnet::Silhouette>>(participant, wo);
    feed.occ = std::make_unique<dds::Writer<pomnet::OccupancyMap>>(participant, wo);
    feed.det = std::make_unique<dds::Writer<pomnet::Detections>>(participant, wo);
    feed.trk = std::make_unique<dds::Writer<pomnet::Tracks>>(participant, wo);
    feed.uwb = std::make_unique<dds::Writer<pomnet::UwbReading>>(participant, wo);
  }
  std::mutex mutex;
  Arrivals dds_arrivals, ws_arrivals;
  std::map<std::pair<std::string, std::uint64_t>, std::int64_t> stamps;
  dds::Reader<pomnet::Detections> reader(participant, {dds::partitions_for_rooms({"*"}), {}},
                                         [&](const pomnet::Detections& d) {
                                           const auto t = now_ns();
                                           std::lock_guard lock(mutex);
                                           dds_arrivals[{d.room(), d.set_number()}] = t;
                                         });
  std::map<std::uint32_t, bool> detections_sub;  // subscription -> is a CDR detections channel
  std::atomic<std::uint64_t> messages{0}, bytes{0};
  std::vector<view::Channel> channels;
  std::mutex chan_mutex;
  view::WsClient client({[&](const std::string& t) {
                           if (view::op_of(t) != "advertise") return;
                           std::lock_guard lock(chan_mutex);
                           channels = *view::parse_advertise(t);
                         },
                         [&](const std::string& frame) {
                           const auto t = now_ns();
                           messages.fetch_add(1);
                           bytes.fetch_add(frame.size());
                           auto m = view::parse_message_frame(frame);
                           if (!m.ok() || !detections_sub.count(m->subscription_id)) return;
                           pomnet::Detections d;
                           if (!dds::from_cdr(std::string(m->payload), d)) return;
                           std::lock_guard lock(mutex);
                           ws_arrivals[{d.room(), d.set_number()}] = t;
                         }});
  if (with_client) {
    if (!client.connect("ws://127.0.0.1:" + std::to_string(port) + "/", 5s))
      throw std::runtime_error("client could not connect");
    for (int i = 0; i < 100; ++i) {
      {
        std::lock_guard lock(chan_mutex);
        if (!channels.empty()) break;
      }
      std::this_thread::sleep_for(20ms);
    }
    std::vector<std::pair<std::uint32_t, std::uint32_t>> subs;
    std::lock_guard lock(chan_mutex);
    for (const auto& c : channels) {
      subs.emplace_back(c.id, c.id);
      if (c.encoding == "cdr" && c.schema_name == "pomnet::Detections") detections_sub[c.id] = true;
    }
    client.send_text(view::subscribe_json(subs));
  }
  for (auto& feed : feeds) feed.det->wait_for_matched(2, 5s);  // the view and this reader
  std::this_thread::sleep_for(500ms);

  // 25 sets/s.
  const auto period = std::chrono::nanoseconds(40'000'000);
  const auto start = std::chrono::steady_clock::now();
  const auto measure_from = start + std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::duration<double>(warmup));
  const auto end = measure_from + std::chrono::duration_cast<std::chrono::nanoseconds>(
                                      std::chrono::duration<double>(seconds));
  double cpu0 = -1;
  std::uint64_t msg0 = 0, bytes0 = 0;
  std::int64_t window_from = 0, window_to = 0;
  const auto grid = geometry::grid_from_config(base->grid());
  for (std::uint64_t tick = 0;; ++tick) {
    const auto due = start + tick * period;
    if (due >= end) break;
    std::this_thread::sleep_until(due);
    if (cpu0 < 0 && std::chrono::steady_clock::now() >= measure_from) {
      cpu0 = cpu_seconds(view.pid());
      msg0 = messages.load();
      bytes0 = bytes.load();
      window_from = now_ns();
    }
    const std::int64_t capture = now_ns() - 20'000'000;  // cameras 20 ms before the set
    const double t = static_cast<double>(tick) / 25.0;
    for (auto& feed : feeds) {
      for (int c = 0; c < feed.room.cameras_size(); ++c) {
        pomnet::Silhouette s;
        s.room(feed.id);
        s.camera(feed.room.cameras(c).id());
        s.schema_version(1);
        s.capture_time_ns(capture);
        s.frame_number(tick);
        s.width(static_cast<std::uint16_t>(feed.room.cameras(c).view_width()));
        s.height(static_cast<std::uint16_t>(feed.room.cameras(c).view_height()));
        s.mask(feed.frames[static_cast<std::size_t>(c)][tick % 50]);
        feed.sil->write(s);
      }
      pomnet::OccupancyMap m;
      m.room(feed.id);
      m.schema_version(1);
      m.set_time_ns(capture);
      m.set_number(tick);
      m.cells_x(static_cast<std::uint32_t>(grid.cells_x));
      m.cells_y(static_cast<std::uint32_t>(grid.cells_y));
      m.origin_x(grid.origin_x + grid.cell_size / 2);
      m.origin_y(grid.origin_y + grid.cell_size / 2);
      m.cell_size(grid.cell_size);
      m.probability().assign(static_cast<std::size_t>(grid.count()), 0.01f);
      const double px[3] = {1.5 + 0.5 * std::sin(t), 3.5, 5.5 - 0.1 * t};
      const double py[3] = {1.5, 3.0 + 0.8 * std::cos(t), 5.0};
      pomnet::Tracks tr;
      tr.room(feed.id);
      tr.schema_version(1);
      tr.set_time_ns(capture);
      tr.set_number(tick);
      pomnet::Detections d;
      d.room(feed.id);
      d.schema_version(1);
      d.set_number(tick);
      for (int k = 0; k < 3; ++k) {
        if (auto cell = grid.cell_at(px[k], py[k]))
          m.probability()[static_cast<std::size_t>(*cell)] = 0.95f;
        pomnet::Detection det;
        det.x(px[k]);
        det.y(py[k]);
        det.probability(0.95f);
        det.mass(1.0f);
        det.tag(k == 0 ? "7" : "");
        d.detections().push_back(det);
        pomnet::Track track;
        track.id(static_cast<std::uint64_t>(k + 1));
        track.tag(k == 0 ? "7" : "");
        track.x(px[k]);
        track.y(py[k]);
        track.state(1);
        tr.tracks().push_back(track);
      }
      feed.occ->write(m);
      if (tick % 2 == 0) {
        for (int k = 0; k < 3; ++k) {
          pomnet::UwbReading u;
          u.room(feed.id);
          u.tag(std::to_string(7 + k));
          u.schema_version(1);
          u.capture_time_ns(capture);
          u.x(px[k]);
          u.y(py[k]);
          u.z(1.2);
          u.sigma(0.15);
          u.quality(0.9f);
          feed.uwb->write(u);
        }
      }
      const std::int64_t stamp = now_ns();
      d.set_time_ns(stamp);
      d.latency_ns(stamp - capture);
      feed.det->write(d);
      feed.trk->write(tr);
      if (cpu0 >= 0) stamps[{feed.id, tick}] = stamp;
    }
  }
  const double cpu1 = cpu_seconds(view.pid());
  window_to = now_ns();
  std::this_thread::sleep_for(500ms);  // the last ones arrive
  f.cpu_pct = 100.0 * (cpu1 - cpu0) / (static_cast<double>(window_to - window_from) / 1e9);
  f.client_messages = messages.load() - msg0;
  f.client_bytes = bytes.load() - bytes0;
  {
    std::lock_guard lock(mutex);
    f.sets = stamps.size();
    for (const auto& [key, stamp] : stamps) {
      const auto d = dds_arrivals.find(key);
      const auto w = ws_arrivals.find(key);
      if (d != dds_arrivals.end()) {
        ++f.at_dds;
        f.dds_ms.push_back(static_cast<double>(d->second - stamp) / 1e6);
      }
      if (w != ws_arrivals.end()) {
        ++f.at_client;
        f.ws_ms.push_back(static_cast<double>(w->second - stamp) / 1e6);
        if (d != dds_arrivals.end())
          f.added_ms.push_back(static_cast<double>(w->second - d->second) / 1e6);
      }
    }
  }
  view.stop(10s);
  for (auto& feed : feeds) feed = RoomFeed{};  // writers before the participant
  return f;
}

void print(const Figures& f, double seconds) {
  std::printf("\n%d room(s), %s:\n", f.rooms,
              f.client ? "1 WebSocket client subscribed to every channel" : "no client");
  std::printf("  view CPU: %.1f %% of one core (target <= 10 %% for 8 rooms)\n", f.cpu_pct);
  std::printf("  sets published %zu, at this DDS reader %zu, at the WebSocket client %zu\n", f.sets,
              f.at_dds, f.at_client);
  if (f.client) {
    std::printf("  latency DDS write -> WebSocket client: p50 %.2f ms, p99 %.2f ms, max %.2f ms\n",
                percentile(f.ws_ms, 0.5), percentile(f.ws_ms, 0.99), percentile(f.ws_ms, 1.0));
    std::printf("  latency DDS write -> a DDS reader:     p50 %.2f ms, p99 %.2f ms\n",
                percentile(f.dds_ms, 0.5), percentile(f.dds_ms, 0.99));
    std::printf(
        "  added by the bridge (WebSocket - DDS arrival): p50 %.2f ms, p99 %.2f ms (target p99 <= "
        "50 ms)\n",
        percentile(f.added_ms, 0.5), percentile(f.added_ms, 0.99));
    std::printf("  client received %.0f messages/s, %.2f MB/s\n",
                static_cast<double>(f.client_messages) / seconds,
                static_cast<double>(f.client_bytes) / seconds / 1e6);
  }
}

}  // namespace
}  // namespace pomnet

int main(int argc, char** argv) {
  CLI::App app("pomnet view's latency and CPU with a real pomnet view process (issue 21)",
               "bench_view");
  std::vector<int> rooms_list{1, 8};
  double seconds = 10, warmup = 3, image_rate = 5;
  int domain = 200 + static_cast<int>(::getpid() % 30),
      port = 23800 + static_cast<int>(::getpid() % 100);
  app.add_option("--rooms-list", rooms_list, "room counts to run, each with a client then without")
      ->delimiter(',');
  app.add_option("--seconds", seconds, "measured seconds per run")->check(CLI::PositiveNumber);
  app.add_option("--warmup", warmup, "seconds before measuring")->check(CLI::NonNegativeNumber);
  app.add_option("--image-rate", image_rate, "pomnet view --image-rate")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--domain", domain, "DDS domain")->check(CLI::Range(0, 232));
  app.add_option("--port", port, "view port")->check(CLI::Range(1, 65535));
  CLI11_PARSE(app, argc, argv);
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  const auto dir =
      std::filesystem::temp_directory_path() / ("bench_view_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::printf(
      "bench_view: 25 sets/s per room (4 cameras 320x240, 36x35 grid, 3 people), loopback profile, "
      "domain %d, image rate %.1f Hz, %d online CPUs, load %s\n",
      domain, image_rate, static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN)),
      [] {
        std::ifstream in("/proc/loadavg");
        std::string a;
        std::getline(in, a);
        return a;
      }()
          .c_str());
  try {
    for (const int rooms : rooms_list) {
      for (const bool client : {true, false}) {
        const auto f = pomnet::run(rooms, client, seconds, warmup, image_rate, dir, domain, port);
        pomnet::print(f, seconds);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_view: %s\n", e.what());
    return 1;
  }
  std::filesystem::remove_all(dir);
  return 0;
}
