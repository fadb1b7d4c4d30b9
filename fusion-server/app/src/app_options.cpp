#include "pomnet/fusion/app_options.hpp"

#include <chrono>

#include "pomnet/dds/log_level_option.hpp"
#include "pomnet/dds/participant_options.hpp"

namespace pomnet::fusion {

namespace {

constexpr const char* kName = "pomnet-fusion-server";

constexpr const char* kUsage = R"(--room FILE [--room FILE ...] [options]
       pomnet-fusion-server --offline --room FILE --sim-dir DIR --estimates OUT.csv [options]
       pomnet-fusion-server --offline --room FILE --mcap REC.mcap --estimates OUT.csv [options])";

constexpr const char* kDescription = R"(Aligns the silhouettes of each room's cameras by capture time, takes each UWB
tag's reading nearest the frame set's time, solves POM with the UWB term and
publishes pomnet/occupancy and pomnet/detections per frame set, in the room's
DDS partition. Every room is solved on its own thread; a room it does not
serve is ignored. NodeStatus heartbeats: fusion-server/<room> per room and
fusion-server for the process. With --offline: the same on files, without DDS
(deterministic, byte-identical output on every run).)";

}  // namespace

void add_options(CLI::App& app, AppOptions& o) {
  options::setup(app, kUsage);
  app.description(kDescription);

  const std::string rooms = "Rooms and solver";
  // Required, checked after parsing so that an unknown option is named first.
  app.add_option("--room", o.rooms, "room description (protobuf text); repeat for more rooms")
      ->option_text("FILE")
      ->group(rooms);
  options::add_choice(app, "--solver", o.server.fusion.solver.kind,
                      {{"fast", pom::SolverKind::fast}, {"naive", pom::SolverKind::naive}},
                      "POM implementation")
      ->group(rooms);
  app.add_option("--threads", o.server.fusion.solver.threads, "threads per room for the cameras of one set")
      ->option_text("N")
      ->check(options::whole(1, 256))
      ->group(rooms);
  options::add_parsed(app, "--kernels", "auto|avx512|avx2|neon|sve|scalar",
                      "the fast solver's vector kernels (this CPU runs: auto, " +
                          pom::available_kernel_target_names() + "; pomnet doctor shows which)",
                      [&o](const std::string& v) {
                        auto k = pom::parse_kernel_target(v);
                        if (!k) return k.status();
                        o.server.fusion.solver.kernels = *k;
                        return Status::ok_status();
                      },
                      "auto")
      ->group(rooms);
  app.add_flag_callback(
         "--no-uwb", [&o] { o.server.fusion.uwb_enabled = false; }, "camera-only POM, whatever the room files say")
      ->group(rooms);
  app.add_option("--node-name", o.server.node_prefix, "prefix of the NodeStatus node names")
      ->option_text("NAME")
      ->group(rooms);
  app.add_option("--ownership-strength", o.server.ownership_strength,
                 "DDS ownership strength of this server's occupancy and\n"
                 "detections writers. Readers see only the live server with\n"
                 "the highest strength per room: run a standby for the same\n"
                 "rooms with a lower value (e.g. 50); it takes over within\n"
                 "~1 s of the primary's death")
      ->option_text("N")
      ->check(options::whole(0, 2147483647))
      ->group(rooms);
  options::add_parsed(
      app, "--max-wait-ms", "N",
      "a ready set that waited longer than N ms for its room's\n"
      "solver while a newer one is ready is skipped, counted as\n"
      "sets_skipped_behind (one frame period: the lowest latency an\n"
      "overloaded server keeps; sets that arrive late together did\n"
      "not wait and are solved)",
      [&o](const std::string& v) {
        std::string s = v;
        if (const std::string e = options::whole(0, 60000)(s); !e.empty()) return Status::error(e);
        o.server.max_wait = std::chrono::milliseconds(std::stoll(v));
        return Status::ok_status();
      },
      std::to_string(o.server.max_wait.count()))
      ->group(rooms);
  options::add_seconds(app, "--duration", o.duration_s,
                       "stop by itself after S seconds (default: run until SIGINT/SIGTERM)", 1e-3, 1e9)
      ->group(rooms);

  const std::string clocks = "Clocks (deploy/LAN.md)";
  options::add_parsed(
      app, "--clock-tolerance", "S",
      "a camera or UWB gateway whose capture-to-arrival delays, over\n"
      "2 s, are off the room's by more than S is named in NodeStatus\n"
      "(\"cam2 runs 0.250 s ahead of the room\") and its frames are\n"
      "counted in frames_clock_out_of_tolerance",
      [&o](const std::string& v) {
        auto s = options::seconds_from_text(v);
        if (!s || !(*s > 0) || *s > 60) return Status::error("needs a time in (0, 60 s], not '" + v + "'");
        o.server.fusion.clock.tolerance_ns = seconds_to_ns(*s);
        return Status::ok_status();
      },
      "10ms")
      ->group(clocks);
  options::add_choice(app, "--clock-correction", o.server.fusion.clock.correction,
                      {{"off", align::ClockCorrection::off}, {"estimate", align::ClockCorrection::estimate}},
                      "estimate: learn each source's clock offset from its arrival\n"
                      "times and correct its capture times (refused, with an error\n"
                      "line, while its arrivals spread more than the tolerance)")
      ->group(clocks);

  dds::add_participant_options(app, o.participant);

  const std::string offline = "Offline mode (no DDS; deterministic, byte-identical output on every run)";
  app.add_flag("--offline", o.offline, "run on files instead of DDS (exactly one --room)")->group(offline);
  app.add_option("--sim-dir", o.sim_dir, "a `pomnet sim` output folder: DIR/masks, DIR/frames.csv, DIR/uwb.csv")
      ->option_text("DIR")
      ->group(offline);
  app.add_option("--masks", o.masks,
                 "masks, DIR/<camera>/<frame 6 digits>.png or mask_<frame>.png\n"
                 "(what pomnet-edge-camera --write-masks writes); overrides --sim-dir.\n"
                 "Each mask is at the camera's POM view size, or at its captured\n"
                 "image size (see --image-masks); any other size is an error")
      ->option_text("DIR")
      ->group(offline);
  options::add_parsed(
      app, "--image-masks", "raw|undistorted",
      "what an image-size mask is: raw (default: drawn on the captured,\n"
      "distorted image; undistorted and scaled to the view exactly as\n"
      "the edge does) or undistorted (already undistorted; only scaled)",
      [&o](const std::string& v) {
        if (v != "raw" && v != "undistorted") return Status::error("is raw or undistorted, not '" + v + "'");
        o.image_masks_undistorted = v == "undistorted";
        return Status::ok_status();
      })
      ->group(offline);
  app.add_option("--frame-times", o.frame_times, "CSV frame,time_ns (overrides --sim-dir)")
      ->option_text("FILE")
      ->group(offline);
  app.add_option("--uwb", o.uwb, "UWB log CSV tag,time_ns,x,y,z,sigma (overrides --sim-dir)")
      ->option_text("FILE")
      ->group(offline);
  app.add_option("--mcap", o.mcap,
                 "a `pomnet record` recording instead: the room's silhouettes and\n"
                 "UWB readings, in log-time order, arrival = log time; re-solve it\n"
                 "with other options (--no-uwb, --solver, ...)")
      ->option_text("FILE")
      ->group(offline);
  app.add_option("--estimates", o.estimates, "where to write the detections CSV (frame,time_ns,x,y,p,tag)")
      ->option_text("FILE")
      ->group(offline);
  app.add_option("--tracks", o.tracks,
                 "also write the tracks after every set (frame,time_ns,track,x,y,tag,state;\n"
                 "`pomnet eval --kind tracks` scores it)")
      ->option_text("FILE")
      ->group(offline);

  dds::add_log_level_option(app, o.log_level)->group("Other");
}

options::Outcome try_parse_args(int argc, const char* const* argv, AppOptions& o) {
  CLI::App app{"", kName};
  add_options(app, o);
  auto outcome = options::try_parse(app, argc, argv);
  if (outcome.kind == options::Outcome::Kind::kGoOn && o.rooms.empty())
    return {options::Outcome::Kind::kError, "give at least one --room FILE"};
  return outcome;
}

std::optional<int> parse_args(int argc, const char* const* argv, AppOptions& o) {
  const auto outcome = try_parse_args(argc, argv, o);
  return options::report(outcome, kName);
}

std::string help_text() {
  AppOptions o;
  CLI::App app{"", kName};
  add_options(app, o);
  return options::help(app);
}

}  // namespace pomnet::fusion
