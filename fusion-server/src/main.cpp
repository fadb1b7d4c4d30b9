// pomnet-fusion-server: aligns cameras and UWB by capture time, solves POM
// with the UWB term and publishes occupancy maps and detections, for one or
// more rooms; or, with --offline, does the same on files without DDS.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <optional>
#include <spdlog/spdlog.h>
#include <string>
#include <string_view>
#include <vector>

#include "pomnet/config/room.hpp"
#include "pomnet/dds/logging.hpp"
#include "pomnet/dds/participant.hpp"
#include "pomnet/dds/shutdown.hpp"
#include "pomnet/fusion/offline.hpp"
#include "pomnet/fusion/offline_mcap.hpp"
#include "pomnet/fusion/server.hpp"

namespace {

constexpr const char* kUsage = R"(usage: pomnet-fusion-server --room FILE [--room FILE ...] [options]
       pomnet-fusion-server --offline --room FILE --sim-dir DIR --estimates OUT.csv [options]
       pomnet-fusion-server --offline --room FILE --mcap REC.mcap --estimates OUT.csv [options]

Aligns the silhouettes of each room's cameras by capture time, takes each UWB
tag's reading nearest the frame set's time, solves POM with the UWB term and
publishes pomnet/occupancy and pomnet/detections per frame set, in the room's
DDS partition. Every room is solved on its own thread; a room it does not
serve is ignored. NodeStatus heartbeats: fusion-server/<room> per room and
fusion-server for the process.

Rooms and solver:
  --room FILE           room description (protobuf text); repeat for more rooms
  --solver fast|naive   POM implementation (default fast)
  --threads N           threads per room for the cameras of one set (default 1)
  --no-uwb              camera-only POM, whatever the room files say
  --node-name NAME      prefix of the NodeStatus node names (default fusion-server)
  --ownership-strength N  DDS ownership strength of this server's occupancy and
                        detections writers (default 100). Readers see only the
                        live server with the highest strength per room: run a
                        standby for the same rooms with a lower value (e.g. 50);
                        it takes over within ~1 s of the primary's death
  --max-wait-ms N        a ready set that waited longer than N ms for its room's
                        solver while a newer one is ready is skipped, counted
                        as sets_skipped_behind (default 40, one frame period:
                        the lowest latency an overloaded server keeps; sets
                        that arrive late together did not wait and are solved)
  --duration S          stop by itself after S seconds (default: run until SIGINT/SIGTERM)

DDS:
)";

constexpr const char* kUsageTail = R"(
Offline mode (no DDS; deterministic, byte-identical output on every run):
  --offline             run on files instead of DDS (exactly one --room)
  --sim-dir DIR         a `pomnet sim` output folder: DIR/masks, DIR/frames.csv, DIR/uwb.csv
  --masks DIR           masks, DIR/<camera>/<frame 6 digits>.png or mask_<frame>.png
                        (what pomnet-edge-camera --write-masks writes); overrides --sim-dir.
                        Each mask is at the camera's POM view size, or at its captured
                        image size (see --image-masks); any other size is an error
  --image-masks KIND    what an image-size mask is: raw (default: drawn on the captured,
                        distorted image; undistorted and scaled to the view exactly as
                        the edge does) or undistorted (already undistorted; only scaled)
  --frame-times FILE    CSV frame,time_ns (overrides --sim-dir)
  --uwb FILE            UWB log CSV tag,time_ns,x,y,z,sigma (overrides --sim-dir)
  --mcap FILE           a `pomnet record` recording instead: the room's silhouettes and
                        UWB readings, in log-time order, arrival = log time; re-solve it
                        with other options (--no-uwb, --solver, ...)
  --estimates FILE      where to write the detections CSV (frame,time_ns,x,y,p,tag)
  --tracks FILE         also write the tracks after every set (frame,time_ns,track,x,y,tag,state;
                        `pomnet eval --kind tracks` scores it)

Other:
  --log-level LEVEL     trace, debug, info, warn, error (default info)
  -h, --help            this text

Exit codes: 0 stopped cleanly (signal, --duration, or offline run done);
1 a room file, input file or DDS setup failed (one line says which);
2 bad usage.
)";

int usage_error(const std::string& message) {
  std::fprintf(stderr, "pomnet-fusion-server: %s (see --help)\n", message.c_str());
  return 2;
}

struct Args {
  std::vector<std::string> rooms;
  pomnet::dds::ParticipantOptions participant;
  pomnet::fusion::ServerOptions server;
  std::optional<double> duration_s;
  spdlog::level::level_enum log_level = spdlog::level::info;
  bool offline = false;
  std::string sim_dir, masks, frame_times, uwb, estimates, tracks, mcap;
  bool image_masks_undistorted = false;
};

// value as a whole number in [low, high], or nothing.
std::optional<long> whole_number(const std::string& value, long low, long high) {
  char* end = nullptr;
  const long n = std::strtol(value.c_str(), &end, 10);
  if (end == value.c_str() || *end != '\0' || n < low || n > high) return std::nullopt;
  return n;
}

// Returns 0 to go on, otherwise the exit code.
std::optional<int> parse(int argc, char** argv, Args& a) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "-h" || arg == "--help") {
      std::cout << kUsage << pomnet::dds::kParticipantOptionsHelp << kUsageTail;
      return 0;
    }
    if (arg == "--offline" || arg == "--no-uwb") {
      if (arg == "--offline") a.offline = true;
      if (arg == "--no-uwb") a.server.fusion.uwb_enabled = false;
      continue;
    }
    try {
      if (const int used = pomnet::dds::parse_participant_option(argc, argv, i, a.participant)) {
        i += used - 1;
        continue;
      }
    } catch (const std::exception& e) {
      return usage_error(e.what());
    }
    if (i + 1 >= argc) return usage_error("unknown option or missing value: " + std::string(arg));
    const std::string value = argv[++i];
    if (arg == "--room") {
      a.rooms.push_back(value);
    } else if (arg == "--solver") {
      auto kind = pomnet::pom::parse_solver_kind(value);
      if (!kind) return usage_error(kind.error());
      a.server.fusion.solver.kind = *kind;
    } else if (arg == "--threads") {
      const auto n = whole_number(value, 1, 256);
      if (!n) return usage_error("--threads needs a whole number from 1 to 256, not '" + value + "'");
      a.server.fusion.solver.threads = static_cast<int>(*n);
    } else if (arg == "--ownership-strength") {
      const auto n = whole_number(value, 0, 2147483647);
      if (!n) return usage_error("--ownership-strength needs a whole number >= 0, not '" + value + "'");
      a.server.ownership_strength = static_cast<std::uint32_t>(*n);
    } else if (arg == "--max-wait-ms") {
      const auto n = whole_number(value, 0, 60000);
      if (!n) return usage_error("--max-wait-ms needs a whole number from 0 to 60000, not '" + value + "'");
      a.server.max_wait = std::chrono::milliseconds(*n);
    } else if (arg == "--node-name") {
      a.server.node_prefix = value;
    } else if (arg == "--duration") {
      char* end = nullptr;
      const double s = std::strtod(value.c_str(), &end);
      if (end == value.c_str() || *end != '\0' || !(s > 0)) return usage_error("--duration needs seconds > 0");
      a.duration_s = s;
    } else if (arg == "--log-level") {
      const auto level = pomnet::dds::parse_log_level(value);
      if (!level) return usage_error("unknown log level '" + value + "'");
      a.log_level = *level;
    } else if (arg == "--sim-dir") {
      a.sim_dir = value;
    } else if (arg == "--masks") {
      a.masks = value;
    } else if (arg == "--image-masks") {
      if (value != "raw" && value != "undistorted")
        return usage_error("--image-masks is raw or undistorted, not '" + value + "'");
      a.image_masks_undistorted = value == "undistorted";
    } else if (arg == "--frame-times") {
      a.frame_times = value;
    } else if (arg == "--uwb") {
      a.uwb = value;
    } else if (arg == "--estimates") {
      a.estimates = value;
    } else if (arg == "--tracks") {
      a.tracks = value;
    } else if (arg == "--mcap") {
      a.mcap = value;
    } else {
      return usage_error("unknown option '" + std::string(arg) + "'");
    }
  }
  if (a.rooms.empty()) return usage_error("give at least one --room");
  return std::nullopt;
}

std::optional<std::vector<pomnet::config::Room>> load_rooms(const std::vector<std::string>& files) {
  std::vector<pomnet::config::Room> rooms;
  for (const auto& f : files) {
    auto room = pomnet::config::load_room(f);
    if (!room) {
      std::fprintf(stderr, "pomnet-fusion-server: %s\n", room.error().c_str());
      return std::nullopt;
    }
    for (const auto& r : rooms) {
      if (r.id() == room->id()) {
        std::fprintf(stderr, "pomnet-fusion-server: %s: room '%s' is already served (from another file)\n",
                     f.c_str(), r.id().c_str());
        return std::nullopt;
      }
    }
    rooms.push_back(std::move(room).value());
  }
  return rooms;
}

// One line per camera whose view is partly no evidence (blank after the
// undistortion, or outside its valid_mask), so that it is never a surprise.
std::vector<std::string> evidence_notes(const pomnet::config::Room& room) {
  std::vector<std::string> notes;
  auto g = pomnet::fusion::solver_geometry(room);
  if (!g) return notes;  // RoomFusion::create reports it
  for (int c = 0; c < g->nb_cameras(); ++c) {
    const std::uint8_t* valid = g->valid(c);
    if (valid == nullptr) continue;
    const std::size_t wh = static_cast<std::size_t>(g->width(c)) * g->height(c);
    const double share = static_cast<double>(std::count(valid, valid + wh, std::uint8_t{1})) / static_cast<double>(wh);
    char line[256];
    std::snprintf(line, sizeof line,
                  "room '%s' camera '%s': %.1f %% of the view is evidence (the rest is blank after "
                  "undistortion or outside its valid_mask)",
                  room.id().c_str(), room.cameras(c).id().c_str(), 100 * share);
    notes.emplace_back(line);
  }
  return notes;
}

int run_offline(const Args& a, const pomnet::config::Room& room) {
  for (const auto& note : evidence_notes(room)) std::printf("%s\n", note.c_str());
  pomnet::fusion::OfflineInput input;
  const std::filesystem::path sim(a.sim_dir);
  input.masks_dir = !a.masks.empty() ? std::filesystem::path(a.masks) : sim / "masks";
  input.frame_times = !a.frame_times.empty() ? std::filesystem::path(a.frame_times) : sim / "frames.csv";
  input.image_masks_undistorted = a.image_masks_undistorted;
  if (!a.uwb.empty()) input.uwb_log = a.uwb;
  else if (!a.sim_dir.empty() && std::filesystem::exists(sim / "uwb.csv")) input.uwb_log = sim / "uwb.csv";
  if (a.mcap.empty() && a.sim_dir.empty() && (a.masks.empty() || a.frame_times.empty()))
    return usage_error("--offline needs --mcap, --sim-dir, or --masks and --frame-times");
  if (a.estimates.empty()) return usage_error("--offline needs --estimates FILE");

  pomnet::dds::StatusRegistry status;
  auto fusion = pomnet::fusion::RoomFusion::create(room, status, a.server.fusion);
  if (!fusion) {
    std::fprintf(stderr, "pomnet-fusion-server: %s\n", fusion.error().c_str());
    return 1;
  }
  std::ofstream out(a.estimates);
  if (!out) {
    std::fprintf(stderr, "pomnet-fusion-server: %s: cannot write\n", a.estimates.c_str());
    return 1;
  }
  std::ofstream tracks_out;
  if (!a.tracks.empty()) {
    tracks_out.open(a.tracks);
    if (!tracks_out) {
      std::fprintf(stderr, "pomnet-fusion-server: %s: cannot write\n", a.tracks.c_str());
      return 1;
    }
  }
  std::ostream* tracks = a.tracks.empty() ? nullptr : &tracks_out;
  const auto summary = a.mcap.empty() ? pomnet::fusion::run_offline(**fusion, input, out, tracks)
                                      : pomnet::fusion::run_offline_mcap(**fusion, room.id(), a.mcap, out, tracks);
  if (!summary) {
    std::fprintf(stderr, "pomnet-fusion-server: %s\n", summary.error().c_str());
    return 1;
  }
  const auto& s = *summary;
  std::printf("offline %s: %llu frames, %llu sets, %llu detections (%llu with a tag), %llu UWB readings, "
              "%llu missing masks, %.1f iterations per set (uwb %s)\n",
              room.id().c_str(), static_cast<unsigned long long>(s.frames),
              static_cast<unsigned long long>(s.sets), static_cast<unsigned long long>(s.detections),
              static_cast<unsigned long long>(s.tagged_detections),
              static_cast<unsigned long long>(s.uwb_readings),
              static_cast<unsigned long long>(s.missing_masks),
              s.sets ? static_cast<double>(s.total_iterations) / static_cast<double>(s.sets) : 0.0,
              (*fusion)->uwb_enabled() ? "on" : "off");
  const auto snapshot = status.snapshot();
  for (const auto& [name, value] : snapshot.counters)
    if (name.rfind("dropped_", 0) == 0 && value > 0)
      std::printf("  %s: %llu\n", name.c_str(), static_cast<unsigned long long>(value));
  for (const auto& e : snapshot.errors) std::printf("  error: %s\n", e.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  if (const auto code = parse(argc, argv, args)) return *code;
  const auto rooms = load_rooms(args.rooms);
  if (!rooms) return 1;
  if (args.offline) {
    if (rooms->size() != 1) return usage_error("--offline takes exactly one --room");
    return run_offline(args, rooms->front());
  }

  pomnet::dds::init_logging("fusion-server", args.log_level);
  for (const auto& room : *rooms)
    for (const auto& note : evidence_notes(room)) spdlog::info("{}", note);
  auto& stop = pomnet::dds::ShutdownSignal::install();
  // Named after the node, so `pomnet doctor` can tell a primary from a standby.
  if (args.participant.name.empty()) args.participant.name = args.server.node_prefix;
  try {
    pomnet::dds::Participant participant(args.participant);
    pomnet::fusion::FusionServer server(participant, *rooms, args.server);
    server.start();
    std::string names;
    for (const auto& r : *rooms) names += (names.empty() ? "" : ", ") + r.id();
    spdlog::info("serving {} room(s): {} (domain {})", rooms->size(), names, participant.domain_id());
    const auto until = args.duration_s
                           ? std::optional(std::chrono::steady_clock::now() +
                                           std::chrono::milliseconds(static_cast<long>(*args.duration_s * 1000)))
                           : std::nullopt;
    while (!stop.wait_for(std::chrono::milliseconds(100))) {
      if (until && std::chrono::steady_clock::now() >= *until) break;
    }
    server.stop();
    spdlog::info("stopped after {} published sets", server.sets_published());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pomnet-fusion-server: %s\n", e.what());
    return 1;
  }
  return 0;
}
