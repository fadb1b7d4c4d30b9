#include "pomnet/fusion/app.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>

#include <spdlog/spdlog.h>

#include "pomnet/dds/logging.hpp"
#include "pomnet/dds/participant.hpp"
#include "pomnet/fusion/offline.hpp"
#include "pomnet/fusion/offline_mcap.hpp"
#include "pomnet/fusion/server.hpp"

namespace pomnet::fusion {

namespace {

// One line per camera whose view is partly no evidence (blank after the
// undistortion, or outside its valid_mask), so that it is never a surprise.
std::vector<std::string> evidence_notes(const config::Room& room) {
  std::vector<std::string> notes;
  auto g = solver_geometry(room);
  if (!g) return notes;  // RoomFusion::create reports it
  for (int c = 0; c < g->nb_cameras(); ++c) {
    const std::uint8_t* valid = g->valid(c);
    if (valid == nullptr) continue;
    const std::size_t wh = static_cast<std::size_t>(g->width(c)) * g->height(c);
    const double share =
        static_cast<double>(std::count(valid, valid + wh, std::uint8_t{1})) / static_cast<double>(wh);
    char line[256];
    std::snprintf(line, sizeof line,
                  "room '%s' camera '%s': %.1f %% of the view is evidence (the rest is blank after "
                  "undistortion or outside its valid_mask)",
                  room.id().c_str(), room.cameras(c).id().c_str(), 100 * share);
    notes.emplace_back(line);
  }
  return notes;
}

}  // namespace

FusionApp::FusionApp(AppOptions options) : options_(std::move(options)) {}

int FusionApp::fail(int code, std::string message) {
  error_ = std::move(message);
  return code;
}

int FusionApp::configure() {
  configured_ = false;
  rooms_.clear();
  if (options_.rooms.empty()) return fail(kExitUsage, "give at least one --room");
  for (const auto& f : options_.rooms) {
    auto room = config::load_room(f);
    if (!room) return fail(kExitConfig, room.error());
    for (const auto& r : rooms_) {
      if (r.id() == room->id())
        return fail(kExitConfig, f + ": room '" + r.id() + "' is already served (from another file)");
    }
    rooms_.push_back(std::move(room).value());
  }
  if (options_.offline) {
    const AppOptions& a = options_;
    if (rooms_.size() != 1) return fail(kExitUsage, "--offline takes exactly one --room");
    if (a.mcap.empty() && a.sim_dir.empty() && (a.masks.empty() || a.frame_times.empty()))
      return fail(kExitUsage, "--offline needs --mcap, --sim-dir, or --masks and --frame-times");
    if (a.estimates.empty()) return fail(kExitUsage, "--offline needs --estimates FILE");
  }
  configured_ = true;
  return kExitOk;
}

int FusionApp::run(dds::ShutdownSignal* signal) {
  if (!configured_) return fail(kExitUsage, "run() before a successful configure()");
  return options_.offline ? run_offline() : run_online(signal);
}

void FusionApp::stop() {
  {
    std::lock_guard lock(mutex_);
    stop_requested_ = true;
  }
  wake_.notify_all();
}

int FusionApp::run_online(dds::ShutdownSignal* signal) {
  dds::init_logging("fusion-server", options_.log_level);
  for (const auto& room : rooms_)
    for (const auto& note : evidence_notes(room)) spdlog::info("{}", note);
  dds::ParticipantOptions participant_options = options_.participant;
  // Named after the node, so `pomnet doctor` can tell a primary from a standby.
  if (participant_options.name.empty()) participant_options.name = options_.server.node_prefix;
  try {
    dds::Participant participant(participant_options);
    FusionServer server(participant, rooms_, options_.server);
    server.start();
    serving_ = true;
    std::string names;
    for (const auto& r : rooms_) names += (names.empty() ? "" : ", ") + r.id();
    spdlog::info("serving {} room(s): {} (domain {})", rooms_.size(), names, participant.domain_id());
    const auto until = options_.duration_s > 0
                           ? std::optional(std::chrono::steady_clock::now() +
                                           std::chrono::microseconds(
                                               static_cast<long long>(options_.duration_s * 1e6)))
                           : std::nullopt;
    for (;;) {
      if (signal != nullptr && signal->stop_requested()) break;
      std::unique_lock lock(mutex_);
      if (stop_requested_) break;
      if (until && std::chrono::steady_clock::now() >= *until) break;
      wake_.wait_for(lock, std::chrono::milliseconds(50));
      sets_published_ = server.sets_published();
    }
    server.stop();
    sets_published_ = server.sets_published();
    serving_ = false;
    spdlog::info("stopped after {} published sets", server.sets_published());
  } catch (const std::exception& e) {
    serving_ = false;
    return fail(kExitRuntime, e.what());
  }
  return kExitOk;
}

int FusionApp::run_offline() {
  const AppOptions& a = options_;
  const config::Room& room = rooms_.front();
  for (const auto& note : evidence_notes(room)) std::printf("%s\n", note.c_str());
  OfflineInput input;
  const std::filesystem::path sim(a.sim_dir);
  input.masks_dir = !a.masks.empty() ? std::filesystem::path(a.masks) : sim / "masks";
  input.frame_times = !a.frame_times.empty() ? std::filesystem::path(a.frame_times) : sim / "frames.csv";
  input.image_masks_undistorted = a.image_masks_undistorted;
  if (!a.uwb.empty()) input.uwb_log = a.uwb;
  else if (!a.sim_dir.empty() && std::filesystem::exists(sim / "uwb.csv")) input.uwb_log = sim / "uwb.csv";

  dds::StatusRegistry status;
  auto fusion = RoomFusion::create(room, status, a.server.fusion);
  if (!fusion) return fail(kExitConfig, fusion.error());
  std::ofstream out(a.estimates);
  if (!out) return fail(kExitRuntime, a.estimates + ": cannot write");
  std::ofstream tracks_out;
  if (!a.tracks.empty()) {
    tracks_out.open(a.tracks);
    if (!tracks_out) return fail(kExitRuntime, a.tracks + ": cannot write");
  }
  std::ostream* tracks = a.tracks.empty() ? nullptr : &tracks_out;
  const auto summary = a.mcap.empty() ? fusion::run_offline(**fusion, input, out, tracks)
                                      : run_offline_mcap(**fusion, room.id(), a.mcap, out, tracks);
  if (!summary) return fail(kExitRuntime, summary.error());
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
  std::fflush(stdout);
  return kExitOk;
}

}  // namespace pomnet::fusion
