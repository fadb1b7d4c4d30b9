// pomnet demo: a whole simulated room on this machine, every process over DDS.
//
//   1. `pomnet sim` renders the scenario (default: the seed's experiment) into
//      videos, ideal masks, a UWB log and the ground truth;
//   2. pomnet-fusion-server, pomnet-edge-uwb and one pomnet-edge-camera per
//      camera start on the loopback DDS profile; the cameras replay their
//      videos in step from a common start time T0, and this process sends the
//      UWB log as live UDP location packets, shifted to T0, to edge-uwb;
//   3. this process subscribes to pomnet/detections, prints a progress line and
//      writes the live detections as an estimates CSV;
//   4. when the videos end it stops everything with SIGTERM, runs the fusion
//      offline on the ideal masks (camera-only and fused) for comparison, and
//      prints the seed-style tables of `pomnet eval` with the CDF picture.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <utility>
#include <vector>

#include "Detections.h"
#include "NodeStatus.h"
#include "Tracks.h"
#include "pomnet/child_process.hpp"
#include "pomnet/clock.hpp"
#include "pomnet/config/room.hpp"
#include "pomnet/dds/endpoint.hpp"
#include "pomnet/dds/participant.hpp"
#include "pomnet/dds/partition.hpp"
#include "pomnet/metrics/csv.hpp"
#include "pomnet/sim/uwb_sim.hpp"
#include "pomnet/options/options.hpp"
#include "pomnet/tools/commands.hpp"

namespace pomnet::tools {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

constexpr const char* kDescription = R"(Runs a whole simulated room on this machine, every process over DDS on the
loopback profile: simulates the scenario, starts pomnet-fusion-server,
pomnet-edge-uwb and one pomnet-edge-camera per camera, replays the videos and
the UWB readings (as live UDP location packets) in step, receives the
detections over DDS, then stops every process with SIGTERM and prints the
seed-style tables (UWB only, camera-only POM, fused; live and offline) and
the path of the error-CDF picture.)";

struct Options {
  double duration_s = 20;
  std::string scenario = POMNET_SOURCE_DIR "/deploy/scenarios/paper.textproto";
  std::string room = POMNET_SOURCE_DIR "/deploy/rooms/paper-room.textproto";
  fs::path out = "pomnet-demo";
  int domain = 42;
  std::string profile = POMNET_SOURCE_DIR "/deploy/profiles/loopback.xml";
  std::string bin_dir;
  bool keep_sim = false;
};

struct Executables {
  std::string pomnet, fusion_server, edge_camera, edge_uwb;
};

Executables find_executables(const std::string& bin_dir) {
  if (bin_dir.empty()) {
    return {fs::read_symlink("/proc/self/exe").string(), POMNET_FUSION_SERVER_EXE,
            POMNET_EDGE_CAMERA_EXE, POMNET_EDGE_UWB_EXE};
  }
  const fs::path d(bin_dir);
  return {(d / "pomnet").string(), (d / "pomnet-fusion-server").string(),
          (d / "pomnet-edge-camera").string(), (d / "pomnet-edge-uwb").string()};
}

int fail(const std::string& message) {
  std::fprintf(stderr, "\npomnet demo: %s\n", message.c_str());
  return 1;
}

// Runs a child to its end; false (with its log named) when it fails.
bool run_step(const std::vector<std::string>& argv, const fs::path& log, std::chrono::seconds timeout,
              std::string& error) {
  ChildProcess p(argv, log.string());
  if (!p.started()) {
    error = "cannot start " + argv[0];
    return false;
  }
  const auto code = p.wait_for_exit(timeout);
  if (!code || *code != 0) {
    error = argv[0] + " " + argv[1] + (code ? " exited with " + std::to_string(*code) : " timed out") +
            "; see " + log.string();
    return false;
  }
  return true;
}

// A free UDP port on 127.0.0.1 for edge-uwb to bind.
int free_udp_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  int port = 0;
  if (fd >= 0 && ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0)
    port = ntohs(a.sin_port);
  if (fd >= 0) ::close(fd);
  return port;
}

// Sends the UWB log as location packets in real time, shifted by `shift_ns`.
class UwbReplay {
 public:
  UwbReplay(std::vector<metrics::UwbSample> log, TimeNs shift_ns, int port)
      : log_(std::move(log)), shift_ns_(shift_ns), port_(port) {}
  ~UwbReplay() { stop(); }

  void start() {
    thread_ = std::thread([this] { run(); });
  }
  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  std::size_t sent() const { return sent_.load(); }

 private:
  void run() {
    const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    if (fd < 0) return;
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(static_cast<std::uint16_t>(port_));
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    auto& clock = SystemClock::instance();
    for (const auto& s : log_) {
      const TimeNs due = s.time_ns + shift_ns_;
      while (!stop_ && clock.now_ns() < due)
        clock.sleep_until(std::min(due, clock.now_ns() + 50 * kNsPerMs));
      if (stop_) break;
      sim::UwbReading r;
      r.tag = s.tag;
      r.tag_id = std::stoull(s.tag);
      r.time_ns = due;
      r.rtls = {s.x, s.y, s.z};
      r.sigma = s.sigma;
      const auto packet = sim::encode_location_packet(r);
      if (::sendto(fd, packet.data(), packet.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to) ==
          static_cast<ssize_t>(packet.size()))
        sent_.fetch_add(1);
    }
    ::close(fd);
  }

  std::vector<metrics::UwbSample> log_;
  TimeNs shift_ns_;
  int port_;
  std::atomic<bool> stop_{false};
  std::atomic<std::size_t> sent_{0};
  std::thread thread_;
};

// The live detections, as the estimates CSV of pomnet eval.
class LiveDetections {
 public:
  LiveDetections(TimeNs t0, TimeNs sim_start, double fps) : t0_(t0), sim_start_(sim_start), fps_(fps) {}

  void on_sample(const pomnet::Detections& d) {
    std::lock_guard lock(mutex_);
    ++sets_;
    cameras_ += d.cameras_used().size();
    latency_ms_.push_back(static_cast<double>(d.latency_ns()) / 1e6);
    const TimeNs offset = d.set_time_ns() - t0_;
    const auto frame = static_cast<std::int64_t>(std::llround(static_cast<double>(offset) * fps_ / 1e9));
    for (const auto& det : d.detections()) {
      metrics::Detection row;
      row.frame = frame;
      row.time_ns = sim_start_ + offset;
      row.pos = {det.x(), det.y()};
      row.p = det.probability();
      row.tag = det.tag();
      rows_.push_back(row);
      ++detections_;
      if (!det.tag().empty()) ++tagged_;
    }
  }

  std::string progress() {
    std::lock_guard lock(mutex_);
    char buf[160];
    std::snprintf(buf, sizeof buf, "%llu sets, %llu detections (%llu with a tag), %.1f cameras a set",
                  static_cast<unsigned long long>(sets_), static_cast<unsigned long long>(detections_),
                  static_cast<unsigned long long>(tagged_),
                  sets_ ? static_cast<double>(cameras_) / static_cast<double>(sets_) : 0.0);
    return buf;
  }

  bool write(const fs::path& path) {
    std::lock_guard lock(mutex_);
    std::ofstream out(path);
    out << metrics::kDetectionsHeader << '\n';
    for (const auto& r : rows_) metrics::write_detection_row(out, r);
    return static_cast<bool>(out);
  }

  std::string latency_summary() {
    std::lock_guard lock(mutex_);
    if (latency_ms_.empty()) return "no sets";
    auto sorted = latency_ms_;
    std::sort(sorted.begin(), sorted.end());
    auto at = [&](double p) { return sorted[static_cast<std::size_t>(p * static_cast<double>(sorted.size() - 1))]; };
    char buf[128];
    std::snprintf(buf, sizeof buf, "capture-to-publish latency p50 %.1f ms, p99 %.1f ms", at(0.5), at(0.99));
    return buf;
  }

  std::uint64_t sets() {
    std::lock_guard lock(mutex_);
    return sets_;
  }

 private:
  TimeNs t0_, sim_start_;
  double fps_;
  std::mutex mutex_;
  std::vector<metrics::Detection> rows_;
  std::vector<double> latency_ms_;
  std::uint64_t sets_ = 0, detections_ = 0, tagged_ = 0, cameras_ = 0;
};

// Where the fusion server says a set's capture-to-publish time goes: the
// stage gauges of its room's last heartbeat (p50/p99 over its last 250 sets).
class ServerStages {
 public:
  explicit ServerStages(std::string node) : node_(std::move(node)) {}

  void on_status(const pomnet::NodeStatus& s) {
    if (s.node() != node_) return;
    std::lock_guard lock(mutex_);
    gauges_.clear();
    for (const auto& g : s.gauges()) gauges_[g.name()] = g.value();
  }

  std::string summary() {
    std::lock_guard lock(mutex_);
    if (gauges_.empty()) return "no heartbeat from " + node_;
    std::string out = "stages p50/p99 ms:";
    for (const char* stage : {"transit", "set_wait", "queue", "solve", "publish"}) {
      char buf[64];
      std::snprintf(buf, sizeof buf, " %s %.1f/%.1f", stage, gauges_[std::string("stage_ms_p50.") + stage],
                    gauges_[std::string("stage_ms_p99.") + stage]);
      out += buf;
    }
    return out + " (transit: capture to the set's last arrival)";
  }

 private:
  std::string node_;
  std::mutex mutex_;
  std::map<std::string, double> gauges_;
};

// The live tracks, as the tracks CSV of pomnet eval --kind tracks.
class LiveTracks {
 public:
  LiveTracks(TimeNs t0, TimeNs sim_start, double fps) : t0_(t0), sim_start_(sim_start), fps_(fps) {}

  void on_sample(const pomnet::Tracks& t) {
    std::lock_guard lock(mutex_);
    const TimeNs offset = t.set_time_ns() - t0_;
    const auto frame = static_cast<std::int64_t>(std::llround(static_cast<double>(offset) * fps_ / 1e9));
    for (const auto& track : t.tracks()) {
      metrics::TrackPoint row;
      row.frame = frame;
      row.time_ns = sim_start_ + offset;
      row.track = std::to_string(track.id());
      row.pos = {track.x(), track.y()};
      row.tag = track.tag();
      row.state = track.state() == 0   ? metrics::TrackPointState::Tentative
                  : track.state() == 1 ? metrics::TrackPointState::Confirmed
                                       : metrics::TrackPointState::Lost;
      rows_.push_back(row);
    }
  }

  bool write(const fs::path& path) {
    std::lock_guard lock(mutex_);
    std::ofstream out(path);
    out << metrics::kTracksHeader << '\n';
    for (const auto& r : rows_) metrics::write_track_row(out, r);
    return static_cast<bool>(out);
  }

 private:
  TimeNs t0_, sim_start_;
  double fps_;
  std::mutex mutex_;
  std::vector<metrics::TrackPoint> rows_;
};

std::optional<TimeNs> read_sim_start(const fs::path& frames_csv) {
  std::ifstream in(frames_csv);
  std::string header, first;
  if (!std::getline(in, header) || !std::getline(in, first)) return std::nullopt;
  const auto comma = first.find(',');
  if (comma == std::string::npos) return std::nullopt;
  return std::stoll(first.substr(comma + 1));
}

std::optional<int> parse(int argc, char** argv, Options& o) {
  CLI::App app{kDescription, "pomnet demo"};
  options::setup(app, "[options]");
  options::add_seconds(app, "--duration", o.duration_s, "seconds of the room to simulate and run", 2, 1e6);
  app.add_option("--scenario", o.scenario, "pomnet sim scenario")->option_text("FILE");
  app.add_option("--room", o.room, "room description")->option_text("FILE");
  options::add_parsed(
      app, "--out", "DIR", "working folder, replaced",
      [&o](const std::string& v) {
        o.out = v;
        return Status::ok_status();
      },
      o.out.string());
  // The DDS settings of every process the demo starts (its own defaults).
  app.add_option("--domain", o.domain, "DDS domain id, 0..232")->option_text("N")->check(options::whole(0, 232))->group("DDS");
  app.add_option("--profile", o.profile, "Fast DDS profile of every process")->option_text("FILE")->group("DDS");
  app.add_option("--bin-dir", o.bin_dir, "where the pomnet executables are (default: where this build put them)")
      ->option_text("DIR");
  app.add_flag("--keep-sim", o.keep_sim, "reuse DIR/sim when it is there (same duration) instead of simulating again");
  return options::parse(app, argc, argv);
}

}  // namespace

int run_room_demo(int argc, char** argv) {
  Options o;
  if (const auto code = parse(argc, argv, o)) return *code;
  const Executables exe = find_executables(o.bin_dir);
  auto room = config::load_room(o.room);
  if (!room) return fail(room.error());
  const fs::path sim_dir = o.out / "sim";
  const fs::path logs = o.out / "logs";
  std::error_code ec;
  if (!o.keep_sim) fs::remove_all(o.out, ec);
  fs::create_directories(logs, ec);
  if (ec) return fail(o.out.string() + ": " + ec.message());
  const std::string duration = std::to_string(o.duration_s);
  std::string error;

  std::printf("[1/4] simulating %.0f s of room '%s' (%d cameras) into %s\n", o.duration_s,
              room->id().c_str(), room->cameras_size(), sim_dir.c_str());
  std::fflush(stdout);
  if (!(o.keep_sim && fs::exists(sim_dir / "frames.csv")) &&
      !run_step({exe.pomnet, "sim", o.scenario, "--room", o.room, "--out", sim_dir.string(), "--duration",
                 duration, "--quiet"},
                logs / "sim.log", std::chrono::seconds(600), error))
    return fail(error);
  const auto sim_start = read_sim_start(sim_dir / "frames.csv");
  auto uwb_log = metrics::read_uwb_file((sim_dir / "uwb.csv").string());
  if (!sim_start) return fail((sim_dir / "frames.csv").string() + ": no frames");
  if (!uwb_log) return fail(uwb_log.error());

  std::printf("[2/4] starting the fusion server, edge-uwb and %d edge cameras over DDS (domain %d)\n",
              room->cameras_size(), o.domain);
  std::fflush(stdout);
  const std::vector<std::string> dds_args{"--profile", o.profile, "--domain", std::to_string(o.domain)};
  auto with_dds = [&](std::vector<std::string> command) {
    command.insert(command.end(), dds_args.begin(), dds_args.end());
    return command;
  };
  dds::Participant participant(
      {.domain_id = o.domain, .profile_file = o.profile, .profile_name = {}, .name = "pomnet-demo"});
  const TimeNs t_start = SystemClock::instance().now_ns();
  const TimeNs t0 = t_start + 5 * kNsPerSecond;  // every process up and discovered by then
  const double fps = room->cameras(0).fps();
  LiveDetections live(t0, *sim_start, fps);
  dds::Reader<pomnet::Detections> reader(
      participant, {.partitions = {dds::partition_for_room(room->id())}, .qos = {}},
      [&live](const pomnet::Detections& d) { live.on_sample(d); });
  LiveTracks live_tracks(t0, *sim_start, fps);
  dds::Reader<pomnet::Tracks> tracks_reader(
      participant, {.partitions = {dds::partition_for_room(room->id())}, .qos = {}},
      [&live_tracks](const pomnet::Tracks& t) { live_tracks.on_sample(t); });

  ServerStages stages("fusion-server/" + room->id());
  dds::Reader<pomnet::NodeStatus> status_reader(participant, {.partitions = {}, .qos = {}},
                                                [&stages](const pomnet::NodeStatus& s) { stages.on_status(s); });
  ChildProcess server(with_dds({exe.fusion_server, "--room", o.room, "--log-level", "warn"}),
                      (logs / "fusion-server.log").string());
  const int port = free_udp_port();
  ChildProcess uwb(with_dds({exe.edge_uwb, "--room", o.room, "--input",
                             "udp://127.0.0.1:" + std::to_string(port), "--log-level", "warn"}),
                   (logs / "edge-uwb.log").string());
  std::vector<std::unique_ptr<ChildProcess>> cameras;
  const std::string start = std::to_string(t0) + "ns";
  for (const auto& cam : room->cameras()) {
    cameras.push_back(std::make_unique<ChildProcess>(
        with_dds({exe.edge_camera, "--room", o.room, "--camera", cam.id(), "--source",
                  (sim_dir / "video" / (cam.id() + ".avi")).string(), "--start-time", start,
                  "--write-masks", (o.out / "edge-masks" / cam.id()).string(), "--log-level", "warn"}),
        (logs / ("edge-camera-" + cam.id() + ".log")).string()));
  }
  if (!server.started() || !uwb.started()) return fail("cannot start the fusion server or edge-uwb");
  UwbReplay replay(std::move(uwb_log).value(), t0 - *sim_start, port);
  replay.start();

  std::printf("[3/4] running: the room starts at T0 = now + 5 s\n");
  auto& clock = SystemClock::instance();
  const TimeNs end = t0 + seconds_to_ns(o.duration_s) + 2 * kNsPerSecond;
  bool cameras_done = false;
  while (clock.now_ns() < end + 10 * kNsPerSecond) {
    std::this_thread::sleep_for(500ms);
    const double t = ns_to_seconds(clock.now_ns() - t0);
    std::printf("\r  t = %6.1f s  %s   ", t, live.progress().c_str());
    std::fflush(stdout);
    cameras_done = std::all_of(cameras.begin(), cameras.end(), [](auto& c) { return !c->running(); });
    if (cameras_done && clock.now_ns() > t0) break;
    if (!server.running()) break;
  }
  std::printf("\n");
  replay.stop();
  std::this_thread::sleep_for(500ms);  // the last sets

  // Stop everything cleanly; every exit code is reported.
  int failures = 0;
  auto report_stop = [&](ChildProcess& p, const std::string& name, bool already_ended) {
    const auto code = already_ended ? p.wait_for_exit(5s) : p.stop(5s);
    const bool ok = code && *code == 0;
    if (!ok) ++failures;
    std::printf("  %-22s %s\n", name.c_str(),
                ok ? "stopped cleanly" : (code ? ("exit " + std::to_string(*code)).c_str() : "did not stop"));
  };
  for (std::size_t c = 0; c < cameras.size(); ++c)
    report_stop(*cameras[c], "edge-camera " + room->cameras(static_cast<int>(c)).id(), !cameras[c]->running());
  report_stop(uwb, "edge-uwb", false);
  report_stop(server, "fusion-server", false);
  std::printf("  %zu UWB packets sent; %s\n", replay.sent(), live.latency_summary().c_str());
  std::printf("  %s\n", stages.summary().c_str());
  const fs::path live_csv = o.out / "live-fused.csv";
  if (!live.write(live_csv)) return fail(live_csv.string() + ": cannot write");
  const fs::path live_tracks_csv = o.out / "live-tracks.csv";
  if (!live_tracks.write(live_tracks_csv)) return fail(live_tracks_csv.string() + ": cannot write");
  if (live.sets() == 0) return fail("no detections arrived over DDS; see the logs in " + logs.string());

  std::printf("[4/4] offline runs on the ideal masks, then the scores\n");
  std::fflush(stdout);
  const fs::path cam_csv = o.out / "offline-camera.csv", fused_csv = o.out / "offline-fused.csv";
  const fs::path fused_tracks_csv = o.out / "offline-tracks.csv";
  const fs::path edge_cam_csv = o.out / "offline-edge-camera.csv";
  if (!run_step({exe.fusion_server, "--offline", "--room", o.room, "--sim-dir", sim_dir.string(),
                 "--no-uwb", "--estimates", cam_csv.string()},
                logs / "offline-camera.log", std::chrono::seconds(1200), error) ||
      !run_step({exe.fusion_server, "--offline", "--room", o.room, "--sim-dir", sim_dir.string(),
                 "--masks", (o.out / "edge-masks").string(), "--no-uwb", "--estimates",
                 edge_cam_csv.string()},
                logs / "offline-edge-camera.log", std::chrono::seconds(1200), error) ||
      !run_step({exe.fusion_server, "--offline", "--room", o.room, "--sim-dir", sim_dir.string(),
                 "--estimates", fused_csv.string(), "--tracks", fused_tracks_csv.string()},
                logs / "offline-fused.log", std::chrono::seconds(1200), error))
    return fail(error);
  const fs::path cdf = o.out / "error-cdf.svg", table = o.out / "table.csv";
  ChildProcess eval({exe.pomnet, "eval", "--truth", (sim_dir / "truth.csv").string(),
                     "--estimates", (sim_dir / "uwb.csv").string(), "--kind", "uwb", "--label", "UWB",
                     "--estimates", cam_csv.string(), "--label", "Camera POM",
                     "--estimates", fused_csv.string(), "--label", "Fused",
                     "--estimates", edge_cam_csv.string(), "--label", "Edge POM",
                     "--estimates", live_csv.string(), "--label", "Fused live",
                     "--cdf", cdf.string(), "--out-csv", table.string()},
                    (logs / "eval.log").string());
  const auto code = eval.wait_for_exit(120s);
  std::printf("\n%s\n", eval.log().c_str());
  if (!code || *code != 0) return fail("pomnet eval failed; see " + (logs / "eval.log").string());
  ChildProcess track_eval({exe.pomnet, "eval", "--kind", "tracks", "--truth", (sim_dir / "truth.csv").string(),
                           "--estimates", fused_tracks_csv.string(), "--label", "Tracks offline",
                           "--estimates", live_tracks_csv.string(), "--label", "Tracks live"},
                          (logs / "eval-tracks.log").string());
  const auto track_code = track_eval.wait_for_exit(120s);
  std::printf("\nTracks (the fusion server's online tracker; offline: fused on the ideal masks, live: the DDS run)\n%s\n",
              track_eval.log().c_str());
  if (!track_code || *track_code != 0) return fail("pomnet eval --kind tracks failed; see " + (logs / "eval-tracks.log").string());
  std::printf("Camera POM and Fused: offline on the simulator's ideal masks. Edge POM: camera-only,\n"
              "offline on the masks the edge cameras made by background subtraction of the videos\n"
              "(--write-masks). Fused live: the DDS run above, from those same edge masks.\n"
              "Error CDF: %s   numbers: %s   logs: %s\n",
              cdf.c_str(), table.c_str(), logs.c_str());
  return failures == 0 ? 0 : 1;
}

}  // namespace pomnet::tools
