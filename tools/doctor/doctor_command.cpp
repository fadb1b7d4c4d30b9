// pomnet doctor: what is alive on DDS, per room. Listens for S seconds to
// pomnet/status (transient local: every live node's last heartbeat arrives at
// once), pomnet/silhouettes, pomnet/uwb and pomnet/detections in every room's
// partition, then prints per room the nodes seen, the silhouette rate per
// camera, the reading rate per tag, the detections rate, and the cameras a
// room description expects but nobody publishes.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantFactoryQos.hpp>
#include <fastdds/rtps/builtin/data/ParticipantProxyData.h>
#include <fastdds/rtps/builtin/data/WriterProxyData.h>
#include <sstream>

#include "pomnet/config/room.hpp"
#include "pomnet/dds/endpoint.hpp"
#include "pomnet/dds/logging.hpp"
#include "pomnet/dds/participant.hpp"
#include "pomnet/dds/participant_options.hpp"
#include "pomnet/options/options.hpp"
#include "pomnet/dds/partition.hpp"
#include "pomnet/dds/shutdown.hpp"
#include "pomnet/dds/topics.hpp"
#include "pomnet/tools/commands.hpp"

namespace pomnet::tools {
namespace {

using namespace std::chrono_literals;

constexpr const char* kDescription =
    "Listens to DDS for a while and prints, per room: the pomnet processes seen\n"
    "(their last heartbeat on pomnet/status: kind, host, pid, state, rate and\n"
    "every nonzero drop/loss/error counter), the silhouette rate of each\n"
    "camera, the reading rate of each UWB tag, the detections rate, and the\n"
    "cameras that a room description expects but that publish nothing, and the\n"
    "fusion servers writing each room's detections with their ownership\n"
    "strength (readers use the strongest live one; the others are standbys).\n"
    "All rooms are watched (partition pomnet.room.*).";

constexpr const char* kNotes =
    "Use the same profile and domain as the processes (on an installed box:\n"
    "/etc/pomnet/pomnet.env sets FASTRTPS_DEFAULT_PROFILES_FILE).\n"
    "\n"
    "pomnet doctor in particular: exit 1 when nothing was seen, or an expected\n"
    "camera is missing; 3 also when the DDS setup failed.";

struct Options {
  double duration_s = 3.0;
  double stale_s = 3.0;
  double clock_warn_ms = 10.0;
  bool json = false;
  std::vector<std::string> room_files;
  std::string log_level = "warn";
  bool participants = false;
  dds::ParticipantOptions dds;
};

struct NodeSeen {
  pomnet::NodeStatus status;
  int heartbeats = 0;  // received while listening (the first may be history)
  // Least of (arrival - send time) over the heartbeats after the first (the
  // first may be the one DDS kept, sent long before): the network's delay
  // plus this host's clock minus the node's.
  std::optional<std::int64_t> min_delay_ns;
  // The node's clock minus this host's, ms (the delay counted as 0).
  std::optional<double> clock_offset_ms() const {
    if (!min_delay_ns) return std::nullopt;
    return -static_cast<double>(*min_delay_ns) / 1e6;
  }
};

// Arrivals of one stream. The rate is measured between its first and last
// arrival, so the time discovery took does not count.
struct Stream {
  std::uint64_t count = 0;
  std::chrono::steady_clock::time_point first, last;
  void add() {
    last = std::chrono::steady_clock::now();
    if (count++ == 0) first = last;
  }
  double rate(double listened_s) const {
    const double span = std::chrono::duration<double>(last - first).count();
    if (count >= 3 && span > 0) return static_cast<double>(count - 1) / span;
    return static_cast<double>(count) / listened_s;
  }
};

struct RoomSeen {
  std::map<std::string, Stream> camera_frames;  // silhouettes per camera
  std::map<std::string, Stream> tag_readings;   // readings per tag
  Stream detection_sets;
  Stream track_sets;
  std::vector<pomnet::Track> last_tracks;
  std::size_t last_people = 0;
  double last_latency_ms = 0.0;
  std::set<std::string> expected_cameras;
  bool described = false;  // a --room file names it
};

// Everything the readers saw, filled from the DDS listener threads.
class Observations {
 public:
  void status(const pomnet::NodeStatus& s) {
    const std::int64_t arrival = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                     std::chrono::system_clock::now().time_since_epoch())
                                     .count();
    std::lock_guard lock(mutex_);
    auto& n = nodes_[s.node()];
    n.status = s;
    if (n.heartbeats++ > 0) {
      const std::int64_t delay = arrival - s.time_ns();
      n.min_delay_ns = n.min_delay_ns ? std::min(*n.min_delay_ns, delay) : delay;
    }
  }
  void tracks(const pomnet::Tracks& t) {
    std::lock_guard lock(mutex_);
    auto& room = rooms_[t.room()];
    room.track_sets.add();
    room.last_tracks = t.tracks();
  }
  void silhouette(const pomnet::Silhouette& s) {
    std::lock_guard lock(mutex_);
    rooms_[s.room()].camera_frames[s.camera()].add();
  }
  void uwb(const pomnet::UwbReading& r) {
    std::lock_guard lock(mutex_);
    rooms_[r.room()].tag_readings[r.tag()].add();
  }
  void detections(const pomnet::Detections& d) {
    std::lock_guard lock(mutex_);
    auto& room = rooms_[d.room()];
    room.detection_sets.add();
    room.last_people = d.detections().size();
    room.last_latency_ms = static_cast<double>(d.latency_ns()) / 1e6;
  }
  void expect(const config::Room& room) {
    std::lock_guard lock(mutex_);
    auto& r = rooms_[room.id()];
    r.described = true;
    for (const auto& c : room.cameras()) r.expected_cameras.insert(c.id());
  }
  std::map<std::string, NodeSeen> nodes() const {
    std::lock_guard lock(mutex_);
    return nodes_;
  }
  std::map<std::string, RoomSeen> rooms() const {
    std::lock_guard lock(mutex_);
    return rooms_;
  }

 private:
  mutable std::mutex mutex_;
  std::map<std::string, NodeSeen> nodes_;
  std::map<std::string, RoomSeen> rooms_;
};

// DDS participants and their writers as discovery reports them: also the
// ones that send no heartbeat (other vendors, foreign tools).
class DiscoveryWatch : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  struct Seen {
    std::string name;
    bool alive = true;
    std::set<std::string> writes;  // "topic [partition,...]"
  };
  // A writer of pomnet/detections in a room's partition: its ownership
  // strength (exclusive ownership: readers take the strongest live one).
  struct ResultWriter {
    std::string participant;  // key into seen()
    std::uint32_t strength = 0;
  };
  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using S = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
    std::lock_guard lock(mutex_);
    auto& p = seen_[key(info.info.m_guid.guidPrefix)];
    p.name = info.info.m_participantName.to_string();
    p.alive = !(info.status == S::REMOVED_PARTICIPANT || info.status == S::DROPPED_PARTICIPANT);
  }
  void on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    using S = eprosima::fastrtps::rtps::WriterDiscoveryInfo;
    const std::string topic = info.info.topicName().to_string();
    const auto names = info.info.m_qos.m_partition.names();
    if (topic == dds::kDetectionsTopic) {
      std::ostringstream guid;
      guid << info.info.guid();
      std::lock_guard lock(mutex_);
      for (const auto& n : names) {
        const std::string prefix(dds::kRoomPartitionPrefix);
        if (n.rfind(prefix, 0) != 0) continue;
        auto& writers = detections_writers_[n.substr(prefix.size())];
        if (info.status == S::REMOVED_WRITER)
          writers.erase(guid.str());
        else
          writers[guid.str()] = {key(info.info.guid().guidPrefix), info.info.m_qos.m_ownershipStrength.value};
      }
    }
    if (info.status != S::DISCOVERED_WRITER) return;
    std::string what = topic;
    if (!names.empty()) {
      what += " [";
      for (std::size_t i = 0; i < names.size(); ++i) what += (i ? "," : "") + names[i];
      what += "]";
    }
    std::lock_guard lock(mutex_);
    seen_[key(info.info.guid().guidPrefix)].writes.insert(what);
  }
  std::map<std::string, Seen> seen() const {
    std::lock_guard lock(mutex_);
    return seen_;
  }
  // Per room: "<participant name> strength N" of each detections writer,
  // strongest first, with "(gone)" for a participant discovery dropped.
  std::map<std::string, std::vector<std::string>> detections_writers() const {
    std::lock_guard lock(mutex_);
    std::map<std::string, std::vector<std::string>> out;
    for (const auto& [room, writers] : detections_writers_) {
      std::vector<std::pair<std::uint32_t, std::string>> list;
      for (const auto& [guid, w] : writers) {
        const auto p = seen_.find(w.participant);
        std::string name = p == seen_.end() || p->second.name.empty() ? w.participant : p->second.name;
        if (p != seen_.end() && !p->second.alive) name += " (gone)";
        list.emplace_back(w.strength, name);
      }
      std::sort(list.begin(), list.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
      for (const auto& [strength, name] : list) out[room].push_back(name + " strength " + std::to_string(strength));
    }
    return out;
  }

 private:
  static std::string key(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix) {
    std::ostringstream s;
    s << prefix;
    return s.str();
  }
  mutable std::mutex mutex_;
  std::map<std::string, Seen> seen_;
  std::map<std::string, std::map<std::string, ResultWriter>> detections_writers_;  // room -> writer guid ->
};

void print_participants(const DiscoveryWatch& watch) {
  const auto seen = watch.seen();
  std::printf("\nDDS participants discovered: %zu\n", seen.size());
  for (const auto& [guid, p] : seen) {
    std::printf("  %-28s %s%s\n", p.name.empty() ? "(unnamed)" : p.name.c_str(), guid.c_str(),
                p.alive ? "" : "  (gone)");
    for (const auto& w : p.writes) std::printf("      writes %s\n", w.c_str());
  }
}

bool is_problem_counter(std::string_view name) {
  for (std::string_view word : {"drop", "lost", "error", "fail", "overflow", "reject", "late", "skip"})
    if (name.find(word) != std::string_view::npos) return true;
  return false;
}

const char* track_state_name(unsigned state) {
  switch (state) {
    case 0: return "tentative";
    case 1: return "confirmed";
    case 2: return "lost";
  }
  return "unknown";
}

// The POM kernels a fusion server's room runs ("avx512", "avx2", "neon", ...):
// its gauge "pom_kernels.<name>"; empty when it reports none.
std::string pom_kernels(const pomnet::NodeStatus& s) {
  for (const auto& g : s.gauges())
    if (g.name().rfind("pom_kernels.", 0) == 0) return g.name().substr(12);
  return {};
}

void print_node(const NodeSeen& n, std::int64_t now_ns, const Options& opt) {
  const auto& s = n.status;
  const double age_s = static_cast<double>(now_ns - s.time_ns()) / 1e9;
  std::printf("    %-32s %-14s host %-16s pid %-7d %-12s %7.1f Hz", s.node().c_str(), s.kind().c_str(),
              s.host().c_str(), s.pid(), s.state().c_str(), s.rate_hz());
  if (s.queue_depth() > 0) std::printf("  queue %u", s.queue_depth());
  if (const auto offset = n.clock_offset_ms()) {
    std::printf("  clock %+.1f ms", *offset);
  } else {
    std::printf("  clock ?");
  }
  if (s.state() != "stopped" && age_s > opt.stale_s) std::printf("  STALE (last heartbeat %.1f s ago)", age_s);
  std::printf("\n");
  if (const auto offset = n.clock_offset_ms(); offset && std::abs(*offset) > opt.clock_warn_ms) {
    std::printf("      WARNING clock: %s runs %.0f ms %s this host (more than %.0f ms): its capture times "
                "are off by as much; sync it (chrony, deploy/LAN.md)\n",
                s.host().c_str(), std::abs(*offset), *offset > 0 ? "ahead of" : "behind", opt.clock_warn_ms);
  }
  std::string problems;
  for (const auto& c : s.counters())
    if (c.value() > 0 && is_problem_counter(c.name()))
      problems += "  " + c.name() + "=" + std::to_string(c.value());
  if (!problems.empty()) std::printf("      counters:%s\n", problems.c_str());
  // A fusion server's rooms: what a set costs, the figure to size a server by.
  auto gauge = [&](std::string_view name) -> std::optional<double> {
    for (const auto& g : s.gauges())
      if (g.name() == name) return g.value();
    return std::nullopt;
  };
  const std::string kernels = pom_kernels(s);  // empty from servers before it was reported
  if (const auto p50 = gauge("solve_cpu_ms_p50")) {
    std::printf("      solver: %.1f ms p50, %.1f ms p99 CPU per set, %.0f iterations%s\n", *p50,
                gauge("solve_cpu_ms_p99").value_or(0), gauge("iterations").value_or(0),
                kernels.empty() ? "" : (", kernels " + kernels).c_str());
  } else if (!kernels.empty()) {
    std::printf("      solver: kernels %s\n", kernels.c_str());
  }
  if (!s.errors().empty()) std::printf("      last error: %s\n", s.errors().back().c_str());
}

// Prints the report; returns the exit status.
// The report as one JSON object, for scripts.
std::string json_string(std::string_view s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

void print_json(const std::map<std::string, NodeSeen>& nodes, const std::map<std::string, RoomSeen>& rooms,
                double duration_s, std::int64_t now_ns, const Options& opt) {
  std::string out = "{\"listened_s\":" + json_number(duration_s) + ",\"clock_warn_ms\":" +
                    json_number(opt.clock_warn_ms) + ",\"nodes\":[";
  bool first = true;
  for (const auto& [name, n] : nodes) {
    const auto& s = n.status;
    const auto offset = n.clock_offset_ms();
    out += std::string(first ? "" : ",") + "{\"node\":" + json_string(name) + ",\"kind\":" + json_string(s.kind()) +
           ",\"host\":" + json_string(s.host()) + ",\"pid\":" + std::to_string(s.pid()) +
           ",\"room\":" + json_string(s.room()) + ",\"state\":" + json_string(s.state()) +
           ",\"rate_hz\":" + json_number(s.rate_hz()) +
           ",\"heartbeat_age_s\":" + json_number(static_cast<double>(now_ns - s.time_ns()) / 1e9) +
           ",\"clock_offset_ms\":" + (offset ? json_number(*offset) : "null") +
           ",\"clock_warning\":" + (offset && std::abs(*offset) > opt.clock_warn_ms ? "true" : "false") +
           (pom_kernels(s).empty() ? "" : ",\"pom_kernels\":" + json_string(pom_kernels(s))) +
           ",\"counters\":{";
    bool first_counter = true;
    for (const auto& c : s.counters()) {
      out += std::string(first_counter ? "" : ",") + json_string(c.name()) + ":" + std::to_string(c.value());
      first_counter = false;
    }
    out += "},\"errors\":[";
    for (std::size_t i = 0; i < s.errors().size(); ++i) out += (i ? "," : "") + json_string(s.errors()[i]);
    out += "]}";
    first = false;
  }
  out += "],\"rooms\":[";
  first = true;
  for (const auto& [id, room] : rooms) {
    out += std::string(first ? "" : ",") + "{\"room\":" + json_string(id) + ",\"cameras\":{";
    bool f = true;
    for (const auto& [cam, stream] : room.camera_frames) {
      out += std::string(f ? "" : ",") + json_string(cam) + ":" + json_number(stream.rate(duration_s));
      f = false;
    }
    out += "},\"missing_cameras\":[";
    f = true;
    for (const auto& cam : room.expected_cameras)
      if (!room.camera_frames.count(cam)) {
        out += std::string(f ? "" : ",") + json_string(cam);
        f = false;
      }
    out += "],\"tags\":{";
    f = true;
    for (const auto& [tag, stream] : room.tag_readings) {
      out += std::string(f ? "" : ",") + json_string(tag) + ":" + json_number(stream.rate(duration_s));
      f = false;
    }
    out += "},\"detection_sets_hz\":" + json_number(room.detection_sets.count ? room.detection_sets.rate(duration_s) : 0) +
           ",\"people\":" + std::to_string(room.last_people) +
           ",\"track_sets_hz\":" + json_number(room.track_sets.count ? room.track_sets.rate(duration_s) : 0) +
           ",\"tracks\":[";
    f = true;
    for (const auto& t : room.last_tracks) {
      out += std::string(f ? "" : ",") + "{\"id\":" + std::to_string(t.id()) + ",\"state\":" +
             json_string(track_state_name(t.state())) + ",\"tag\":" + json_string(t.tag()) +
             ",\"x\":" + json_number(t.x()) + ",\"y\":" + json_number(t.y()) + "}";
      f = false;
    }
    out += "]}";
    first = false;
  }
  out += "]}";
  std::printf("%s\n", out.c_str());
}

int report(const Observations& seen, const DiscoveryWatch& watch, double duration_s, const Options& opt) {
  const auto writers = watch.detections_writers();
  const auto nodes = seen.nodes();
  auto rooms = seen.rooms();
  const std::int64_t now_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                  std::chrono::system_clock::now().time_since_epoch())
                                  .count();
  std::map<std::string, std::vector<const NodeSeen*>> nodes_by_room;
  for (const auto& [name, n] : nodes) nodes_by_room[n.status.room()].push_back(&n);
  for (const auto& [room, list] : nodes_by_room)
    if (!room.empty()) rooms[room];  // a room known only from heartbeats
  bool any_missing = false;
  bool anything = !nodes.empty();
  for (const auto& [id, room] : rooms) {
    for (const auto& cam : room.expected_cameras)
      if (!room.camera_frames.count(cam)) any_missing = true;
    anything = anything || !room.camera_frames.empty() || !room.tag_readings.empty() || room.detection_sets.count > 0;
  }
  if (opt.json) {
    print_json(nodes, rooms, duration_s, now_ns, opt);
    return anything && !any_missing ? 0 : 1;
  }

  std::printf("pomnet doctor: listened %.1f s; %zu node(s), %zu room(s)\n", duration_s, nodes.size(),
              rooms.size());
  for (const auto& [id, room] : rooms) {
    std::printf("\nroom %s%s\n", id.c_str(), room.described ? "" : " (no room description given)");
    std::printf("  nodes:\n");
    const auto it = nodes_by_room.find(id);
    if (it == nodes_by_room.end()) {
      std::printf("    none\n");
    } else {
      for (const NodeSeen* n : it->second) print_node(*n, now_ns, opt);
    }
    std::printf("  cameras (silhouettes/s):");
    if (room.camera_frames.empty()) std::printf(" none");
    for (const auto& [cam, stream] : room.camera_frames) {
      std::printf(" %s %.1f", cam.c_str(), stream.rate(duration_s));
      if (room.described && !room.expected_cameras.count(cam)) std::printf(" (not in the room description)");
    }
    std::printf("\n");
    std::vector<std::string> missing;
    for (const auto& cam : room.expected_cameras)
      if (!room.camera_frames.count(cam)) missing.push_back(cam);
    if (!missing.empty()) {
      std::printf("  MISSING cameras:");
      for (const auto& cam : missing) std::printf(" %s", cam.c_str());
      std::printf("\n");
    }
    std::printf("  uwb tags (readings/s):");
    if (room.tag_readings.empty()) std::printf(" none");
    for (const auto& [tag, stream] : room.tag_readings) {
      std::printf(" %s %.1f", tag.c_str(), stream.rate(duration_s));
    }
    std::printf("\n");
    if (room.detection_sets.count == 0) {
      std::printf("  detections: none\n");
    } else {
      std::printf("  detections: %.1f sets/s, last set %zu people, latency %.1f ms\n",
                  room.detection_sets.rate(duration_s), room.last_people, room.last_latency_ms);
    }
    if (room.track_sets.count == 0) {
      std::printf("  tracks: none\n");
    } else {
      std::size_t confirmed = 0;
      std::string bound;
      for (const auto& t : room.last_tracks) {
        confirmed += t.state() == 1;
        if (!t.tag().empty())
          bound += " " + std::to_string(t.id()) + "=" + t.tag() + (t.person().empty() ? "" : " (" + t.person() + ")");
      }
      std::printf("  tracks: %.1f sets/s, last set %zu tracks (%zu confirmed); tags bound:%s\n",
                  room.track_sets.rate(duration_s), room.last_tracks.size(), confirmed,
                  bound.empty() ? " none" : bound.c_str());
    }
    // Exclusive ownership: of these, readers take the strongest live one; the
    // others are standbys (a dead primary's heartbeat above goes STALE).
    if (const auto w = writers.find(id); w != writers.end() && !w->second.empty()) {
      std::printf("  detections writers (ownership, strongest live one is used):");
      for (std::size_t i = 0; i < w->second.size(); ++i)
        std::printf("%s %s", i ? "," : "", w->second[i].c_str());
      std::printf("\n");
    }
  }
  const auto unscoped = nodes_by_room.find("");
  if (unscoped != nodes_by_room.end()) {
    std::printf("\nnodes serving no single room:\n");
    for (const NodeSeen* n : unscoped->second) print_node(*n, now_ns, opt);
  }
  if (!anything) std::printf("\nnothing seen: check the profile and domain (same as the processes?)\n");
  return anything && !any_missing ? 0 : 1;
}

}  // namespace

int run_doctor(int argc, char** argv) {
  Options opt;
  {
    CLI::App app{kDescription, "pomnet doctor"};
    options::setup(app, "[options]", kNotes);
    options::add_seconds(app, "--duration", opt.duration_s, "seconds to listen", 0.5, 3600);
    app.add_option("--room", opt.room_files,
                   "room description (protobuf text) whose cameras are\n"
                   "expected; repeat for more rooms. The room is listed\n"
                   "even when nothing of it is seen.")
        ->option_text("FILE");
    app.add_flag("--participants", opt.participants,
                 "also list every DDS participant discovery found (also\n"
                 "those that send no heartbeat, e.g. other DDS vendors)\n"
                 "and the topics and partitions each one writes");
    options::add_seconds(app, "--stale", opt.stale_s, "a heartbeat older than S seconds is marked STALE", 0.1, 3600);
    app.add_option("--clock-warn-ms", opt.clock_warn_ms,
                   "warn about a node whose clock is more than MS off\n"
                   "this host's (default 10: a quarter of a frame at\n"
                   "25 frames/s). The offset is the least of (arrival\n"
                   "time - the heartbeat's send time) over the\n"
                   "heartbeats heard live (not the one kept by DDS), so\n"
                   "queueing does not count; it includes the network's\n"
                   "delay, a fraction of a millisecond on a LAN. Listen\n"
                   "3 s or more: heartbeats come once a second")
        ->option_text("MS")
        ->check(options::number(0, 1e7));
    app.add_flag("--json", opt.json,
                 "print the report as one JSON object (nodes with their\n"
                 "clock offsets and counters; rooms with camera, tag,\n"
                 "detection and track rates and missing cameras)");
    app.add_option("--log-level", opt.log_level, "trace, debug, info, warn, error, critical or off")
        ->option_text("L")
        ->check(options::one_of({"trace", "debug", "info", "warn", "error", "critical", "off"}));
    dds::add_participant_options(app, opt.dds);
    if (const auto code = options::parse(app, argc, argv)) return *code;
  }
  dds::init_logging("doctor", *dds::parse_log_level(opt.log_level));

  Observations seen;
  for (const auto& file : opt.room_files) {
    auto room = config::load_room(file);
    if (!room.ok()) {
      std::fprintf(stderr, "pomnet doctor: room file %s: %s\n", file.c_str(), room.error().c_str());
      return 3;
    }
    seen.expect(*room);
  }

  if (opt.dds.name.empty()) opt.dds.name = "pomnet-doctor-" + std::to_string(::getpid());
  try {
    DiscoveryWatch watch;  // outlives the participant
    // Created disabled, so that the listener is in place before discovery
    // starts: otherwise participants found in between are never named.
    auto* factory = eprosima::fastdds::dds::DomainParticipantFactory::get_instance();
    eprosima::fastdds::dds::DomainParticipantFactoryQos factory_qos;
    factory->get_qos(factory_qos);
    const bool autoenable = factory_qos.entity_factory().autoenable_created_entities;
    factory_qos.entity_factory().autoenable_created_entities = false;
    factory->set_qos(factory_qos);
    std::optional<dds::Participant> created;
    try {
      created.emplace(opt.dds, dds::ParticipantRole::observer);
    } catch (...) {
      factory_qos.entity_factory().autoenable_created_entities = autoenable;
      factory->set_qos(factory_qos);
      throw;
    }
    factory_qos.entity_factory().autoenable_created_entities = autoenable;
    factory->set_qos(factory_qos);
    dds::Participant& participant = *created;
    participant.get().set_listener(&watch, eprosima::fastdds::dds::StatusMask::none());
    if (participant.get().enable() != ReturnCode_t::RETCODE_OK)
      throw std::runtime_error("cannot enable the DDS participant");
    const dds::ReaderOptions all_rooms{.partitions = dds::partitions_for_rooms({std::string(dds::kAllRooms)}),
                                       .qos = {}};
    // Heartbeats are published in the default partition; some nodes may
    // publish them in their room's: listen in both.
    dds::Reader<pomnet::NodeStatus> status(participant, {}, [&](const pomnet::NodeStatus& s) { seen.status(s); });
    dds::Reader<pomnet::NodeStatus> room_status(participant, all_rooms,
                                                [&](const pomnet::NodeStatus& s) { seen.status(s); });
    dds::Reader<pomnet::Silhouette> silhouettes(participant, all_rooms,
                                                [&](const pomnet::Silhouette& s) { seen.silhouette(s); });
    dds::Reader<pomnet::UwbReading> uwb(participant, all_rooms, [&](const pomnet::UwbReading& r) { seen.uwb(r); });
    dds::Reader<pomnet::Detections> detections(participant, all_rooms,
                                               [&](const pomnet::Detections& d) { seen.detections(d); });
    dds::Reader<pomnet::Tracks> tracks(participant, all_rooms, [&](const pomnet::Tracks& t) { seen.tracks(t); });
    auto& stop = dds::ShutdownSignal::install();
    const auto t0 = std::chrono::steady_clock::now();
    stop.wait_for(std::chrono::milliseconds(static_cast<long>(opt.duration_s * 1000)));
    const double listened =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const int code = report(seen, watch, std::max(listened, 0.001), opt);
    if (opt.participants && !opt.json) print_participants(watch);
    participant.get().set_listener(nullptr);
    return code;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pomnet doctor: DDS setup failed: %s\n", e.what());
    return 3;
  }
}

}  // namespace pomnet::tools
