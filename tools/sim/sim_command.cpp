// pomnet sim: simulate a room (see pomnet/sim/simulator.hpp for the outputs).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <string_view>

#include "pomnet/sim/simulator.hpp"
#include "pomnet/tools/commands.hpp"

namespace pomnet::tools {
namespace {

constexpr const char* kUsage = R"(usage: pomnet sim SCENARIO --out DIR [options]

Simulates a room from a scenario file (protobuf text, schema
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
(render.auto_exposure).

Options:
  --out DIR            output folder (required; created if needed)
  --duration S         simulate S seconds (default: the scenario's)
  --seed N             random seed (default: the scenario's)
  --start-time NS|now  UTC ns of frame 0 (default: the scenario's, else
                       2024-01-01T00:00:00Z; "now" with --uwb-udp)
  --room FILE          room description to use instead of the scenario's
  --no-video           do not write video/<camera>.avi
  --png                also write the colour frames as frames/<camera>/NNNNNN.png (slow)
  --no-masks           do not write masks/<camera>/NNNNNN.png
  --uwb-udp HOST:PORT  also send each UWB reading as a 40-byte location packet
                       (protocol 0xE298, message 0x026B, tag u64, flags u32 = 1,
                       x y z variance float32, time u64 ns, big-endian), in real
                       time from the start of the run
  --threads N          rendering threads (default: OpenCV's)
  --quiet              no progress line
  --help               this text

Output folder (times UTC ns; frame f at start + round(f * 1e9 / fps) everywhere):
  manifest.txt         what was simulated
  frames.csv           frame,time_ns
  truth.csv            frame,time_ns,person,tag,x,y   (room metres; person id,
                       the UWB tag id worn or empty)
  uwb.csv              tag,time_ns,x,y,z,sigma        (RTLS frame of the room's uwb transform)
  video/<camera>.avi   MJPG colour video, image size
  frames/<camera>/     colour PNGs (with --png)
  masks/<camera>/      silhouette PNGs, 0 / 255, POM view size
)";

}  // namespace

int run_sim(int argc, char** argv) {
  std::string scenario_path, out_dir, udp;
  std::optional<double> duration;
  std::optional<std::uint64_t> seed;
  std::optional<std::string> start_time;
  std::optional<std::filesystem::path> room;
  sim::OutputOptions options;
  bool quiet = false;
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    auto value = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "pomnet sim: %s needs a value (see --help)\n", argv[i]);
        return nullptr;
      }
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (a == "--out") {
      const char* v = value();
      if (!v) return 2;
      out_dir = v;
    } else if (a == "--duration") {
      const char* v = value();
      if (!v) return 2;
      char* end = nullptr;
      const double d = std::strtod(v, &end);
      if (end == v || *end != '\0' || !(d > 0)) {
        std::fprintf(stderr, "pomnet sim: --duration: not a number of seconds > 0: '%s'\n", v);
        return 2;
      }
      duration = d;
    } else if (a == "--seed") {
      const char* v = value();
      if (!v) return 2;
      char* end = nullptr;
      const unsigned long long s = std::strtoull(v, &end, 10);
      if (end == v || *end != '\0') {
        std::fprintf(stderr, "pomnet sim: --seed: not an unsigned integer: '%s'\n", v);
        return 2;
      }
      seed = s;
    } else if (a == "--start-time") {
      const char* v = value();
      if (!v) return 2;
      start_time = v;
    } else if (a == "--room") {
      const char* v = value();
      if (!v) return 2;
      room = v;
    } else if (a == "--no-video") {
      options.video = false;
    } else if (a == "--png") {
      options.png = true;
    } else if (a == "--no-masks") {
      options.masks = false;
    } else if (a == "--uwb-udp") {
      const char* v = value();
      if (!v) return 2;
      options.uwb_udp = v;
    } else if (a == "--threads") {
      const char* v = value();
      if (!v) return 2;
      options.threads = std::atoi(v);
      if (options.threads <= 0) {
        std::fprintf(stderr, "pomnet sim: --threads: not a positive integer: '%s'\n", v);
        return 2;
      }
    } else if (a == "--quiet") {
      quiet = true;
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "pomnet sim: unknown option '%s' (see --help)\n", argv[i]);
      return 2;
    } else if (scenario_path.empty()) {
      scenario_path = argv[i];
    } else {
      std::fprintf(stderr, "pomnet sim: one scenario only ('%s' and '%s')\n", scenario_path.c_str(), argv[i]);
      return 2;
    }
  }
  if (scenario_path.empty() || out_dir.empty()) {
    std::fprintf(stderr, "pomnet sim: a SCENARIO and --out DIR are required (see --help)\n");
    return 2;
  }
  auto scene = sim::load_scenario(scenario_path, room);
  if (!scene) {
    std::fprintf(stderr, "pomnet sim: %s\n", scene.error().c_str());
    return 1;
  }
  if (duration) scene->duration_s = *duration;
  if (seed) scene->seed = *seed;
  if (start_time) {
    if (*start_time == "now") {
      scene->start_time_ns = SystemClock::instance().now_ns();
    } else {
      char* end = nullptr;
      const long long t = std::strtoll(start_time->c_str(), &end, 10);
      if (end == start_time->c_str() || *end != '\0' || t < 0) {
        std::fprintf(stderr, "pomnet sim: --start-time: not UTC ns or 'now': '%s'\n", start_time->c_str());
        return 2;
      }
      scene->start_time_ns = t;
    }
  } else if (!options.uwb_udp.empty()) {
    scene->start_time_ns = SystemClock::instance().now_ns();
  }
  options.out_dir = out_dir;
  if (!quiet) {
    options.progress = [](int done, int total) {
      if (done % 25 == 0 || done == total) std::fprintf(stderr, "\rpomnet sim: frame %d / %d", done, total);
      if (done == total) std::fputc('\n', stderr);
    };
  }
  const auto t0 = std::chrono::steady_clock::now();
  const sim::Simulator simulator(std::move(scene).value());
  const double setup = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  auto stats = sim::run_simulation(simulator, options, SystemClock::instance());
  if (!stats) {
    std::fprintf(stderr, "pomnet sim: %s\n", stats.error().c_str());
    return 1;
  }
  if (!options.video && !options.png && !options.masks) {
    std::printf("pomnet sim: %d frames of ground truth (no camera output), %zu UWB readings -> %s\n",
                stats->frames, stats->uwb_readings, out_dir.c_str());
    return 0;
  }
  const double sets_per_s = stats->render_seconds > 0 ? stats->frames / stats->render_seconds : 0;
  std::printf("pomnet sim: %d frames x %zu cameras in %.2f s (+ %.2f s setup): %.1f camera frames/s, "
              "%.2f x real time; %zu UWB readings%s -> %s\n",
              stats->frames, stats->cameras, stats->render_seconds, setup,
              stats->camera_frames_per_second(), sets_per_s / simulator.scene().fps(), stats->uwb_readings,
              options.uwb_udp.empty() ? "" : (", " + std::to_string(stats->udp_packets) + " sent by UDP").c_str(),
              out_dir.c_str());
  return 0;
}

}  // namespace pomnet::tools
