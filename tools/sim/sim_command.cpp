// pomnet sim: simulate a room (see pomnet/sim/simulator.hpp for the outputs).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <string_view>

#include "pomnet/sim/simulator.hpp"
#include "pomnet/options/options.hpp"
#include "pomnet/tools/commands.hpp"

namespace pomnet::tools {
namespace {

constexpr const char* kDescription = R"(Simulates a room from a scenario file (protobuf text, schema
tools/sim/proto/scenario.proto; the seed's experiment is
deploy/scenarios/paper.textproto): every camera's colour video as the camera
sees it (textured lit room, lighting drift, sensor noise, lens distortion,
people hidden by furniture and by each other), the ideal silhouette masks
(undistorted, POM view size), UWB readings like a Ubisense system in a
cluttered room (noise, loosely tracking standard error, multipath outliers
behind metal furniture, dropouts) and the ground truth. Same seed, same bytes
(masks, UWB log, truth). Prints the rendering speed in frames/s.

What the scenario sets, it also renders (deploy/scenarios/paper-hard.textproto
has all of it): lights switching on and off, globally or one lamp
(render.lights, render.light_events), soft person shadows on the floor and
walls (render.person_shadows; colour frames only, never in the masks),
people standing still (people.pauses; in the truth and the masks) and
per-camera auto-exposure drifting back after a lighting change
(render.auto_exposure).)";

constexpr const char* kOutput = R"(Output folder (times UTC ns; frame f at start + round(f * 1e9 / fps) everywhere):
  manifest.txt         what was simulated
  frames.csv           frame,time_ns
  truth.csv            frame,time_ns,person,tag,x,y   (room metres; person id,
                       the UWB tag id worn or empty)
  uwb.csv              tag,time_ns,x,y,z,sigma        (RTLS frame of the room's uwb transform)
  video/<camera>.avi   MJPG colour video, image size
  frames/<camera>/     colour PNGs (with --png)
  masks/<camera>/      silhouette PNGs, 0 / 255, POM view size)";

}  // namespace

int run_sim(int argc, char** argv) {
  std::string scenario_path, out_dir, udp;
  double duration = 0;
  std::uint64_t seed = 0;
  std::string start_time;
  std::string room_file;
  sim::OutputOptions out_options;
  bool quiet = false;
  CLI::App app{kDescription, "pomnet sim"};
  options::setup(app, "SCENARIO --out DIR [options]", kOutput);
  app.add_option("scenario", scenario_path, "scenario file (protobuf text)")->option_text("SCENARIO")->required();
  app.add_option("--out", out_dir, "output folder (required; created if needed)")->option_text("DIR")->required();
  auto* duration_opt = options::add_seconds(app, "--duration", duration,
                                            "simulate S seconds (default: the scenario's)", 1e-9, 1e9);
  auto* seed_opt = app.add_option("--seed", seed, "random seed (default: the scenario's)")
                       ->option_text("N")
                       ->check(options::whole(0, INT64_MAX));
  app.add_option("--start-time", start_time,
                 "UTC ns of frame 0 (default: the scenario's, else\n"
                 "2024-01-01T00:00:00Z; \"now\" with --uwb-udp)")
      ->option_text("NS|now")
      ->check(CLI::Validator(
          [](std::string& v) -> std::string {
            if (v == "now") return {};
            std::string t = v;
            return options::whole(0, INT64_MAX)(t).empty() ? std::string() : "not UTC ns or 'now': '" + v + "'";
          },
          ""));
  app.add_option("--room", room_file, "room description to use instead of the scenario's")->option_text("FILE");
  app.add_flag_callback("--no-video", [&] { out_options.video = false; }, "do not write video/<camera>.avi");
  app.add_flag("--png", out_options.png, "also write the colour frames as frames/<camera>/NNNNNN.png (slow)");
  app.add_flag_callback("--no-masks", [&] { out_options.masks = false; }, "do not write masks/<camera>/NNNNNN.png");
  app.add_option("--uwb-udp", out_options.uwb_udp,
                 "also send each UWB reading as a 40-byte location packet\n"
                 "(protocol 0xE298, message 0x026B, tag u64, flags u32 = 1,\n"
                 "x y z variance float32, time u64 ns, big-endian), in real\n"
                 "time from the start of the run")
      ->option_text("HOST:PORT")
      ->check(options::host_port());
  app.add_option("--threads", out_options.threads, "rendering threads (default: OpenCV's)")
      ->option_text("N")
      ->check(options::whole(1, 1024));
  app.add_flag("--quiet", quiet, "no progress line");
  if (const auto code = options::parse(app, argc, argv)) return *code;
  std::optional<std::filesystem::path> room;
  if (!room_file.empty()) room = room_file;
  auto scene = sim::load_scenario(scenario_path, room);
  if (!scene) {
    std::fprintf(stderr, "pomnet sim: %s\n", scene.error().c_str());
    return kExitConfig;
  }
  if (duration_opt->count() > 0) scene->duration_s = duration;
  if (seed_opt->count() > 0) scene->seed = seed;
  if (!start_time.empty()) {
    scene->start_time_ns = start_time == "now" ? SystemClock::instance().now_ns() : std::stoll(start_time);
  } else if (!out_options.uwb_udp.empty()) {
    scene->start_time_ns = SystemClock::instance().now_ns();
  }
  out_options.out_dir = out_dir;
  if (!quiet) {
    out_options.progress = [](int done, int total) {
      if (done % 25 == 0 || done == total) std::fprintf(stderr, "\rpomnet sim: frame %d / %d", done, total);
      if (done == total) std::fputc('\n', stderr);
    };
  }
  const auto t0 = std::chrono::steady_clock::now();
  const sim::Simulator simulator(std::move(scene).value());
  const double setup = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  auto stats = sim::run_simulation(simulator, out_options, SystemClock::instance());
  if (!stats) {
    std::fprintf(stderr, "pomnet sim: %s\n", stats.error().c_str());
    return 1;
  }
  if (!out_options.video && !out_options.png && !out_options.masks) {
    std::printf("pomnet sim: %d frames of ground truth (no camera output), %zu UWB readings -> %s\n",
                stats->frames, stats->uwb_readings, out_dir.c_str());
    return 0;
  }
  const double sets_per_s = stats->render_seconds > 0 ? stats->frames / stats->render_seconds : 0;
  std::printf("pomnet sim: %d frames x %zu cameras in %.2f s (+ %.2f s setup): %.1f camera frames/s, "
              "%.2f x real time; %zu UWB readings%s -> %s\n",
              stats->frames, stats->cameras, stats->render_seconds, setup,
              stats->camera_frames_per_second(), sets_per_s / simulator.scene().fps(), stats->uwb_readings,
              out_options.uwb_udp.empty() ? "" : (", " + std::to_string(stats->udp_packets) + " sent by UDP").c_str(),
              out_dir.c_str());
  return 0;
}

}  // namespace pomnet::tools
