// bench_sim: how fast `pomnet sim` renders the paper scenario (four 640x480
// cameras at 25 fps). Prints the setup time (ray-casting the static room),
// then per camera frame the cost of each stage, single-threaded, and the
// whole run (run_simulation: colour + MJPG video + masks as PNG, with
// OpenCV's thread pool) as camera frames/s and as a multiple of real time.
//
// Then the cost of what paper-hard.textproto adds (lights switching, person
// shadows, pauses, auto-exposure): the same stages for the hard scenario over
// a window that holds a lamp switching on (t = 98-102 s: the main lights on,
// the desk lamp ramping on at 100 s, shadows everywhere), the colour frame
// with its shadows turned off, and the colour frame's frames/s before (paper)
// and after (hard).
// Usage: bench_sim [seconds] [scenario] [hard scenario] (default 4 s,
// deploy/scenarios/paper.textproto, deploy/scenarios/paper-hard.textproto;
// "-" as hard scenario: skip it).

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "pomnet/options/options.hpp"
#include "pomnet/clock.hpp"
#include "pomnet/sim/simulator.hpp"

using namespace pomnet;
using Steady = std::chrono::steady_clock;

static double since(Steady::time_point t) { return std::chrono::duration<double>(Steady::now() - t).count(); }

// This thread's CPU time, s: the stage costs below are CPU time, so that they
// mean something on a shared, loaded machine.
static double cpu_now() {
  return ns_to_seconds(thread_cpu_ns());
}

namespace {

struct StageCosts {
  double parts = 0, colour = 0, mask = 0, video = 0, png = 0;  // s of CPU, all camera frames
  double camera_frames = 0;
  double per_frame(double t) const { return t / camera_frames; }
  double total() const { return (parts + colour + mask + video + png) / camera_frames; }
};

// Stage costs over frames [first, first + frames), one thread.
StageCosts stage_costs(const sim::Simulator& simulator, int first, int frames,
                       const std::filesystem::path& dir) {
  StageCosts s;
  const std::size_t cams = simulator.camera_count();
  cv::Mat colour, mask;
  cv::VideoWriter writer((dir / "v.avi").string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                         simulator.scene().fps(), cv::Size(640, 480));
  const std::vector<int> png{cv::IMWRITE_PNG_COMPRESSION, 1, cv::IMWRITE_PNG_BILEVEL, 1};
  double c0 = 0;
  for (int f = first; f < first + frames; ++f) {
    c0 = cpu_now();
    const auto parts = simulator.parts(f);
    s.parts += (cpu_now() - c0);
    for (std::size_t c = 0; c < cams; ++c) {
      c0 = cpu_now();
      simulator.render_colour(f, c, parts, colour);
      s.colour += (cpu_now() - c0);
      c0 = cpu_now();
      simulator.render_mask(f, c, parts, mask);
      s.mask += (cpu_now() - c0);
      c0 = cpu_now();
      if (c == 0) writer.write(colour);
      s.video += c == 0 ? (cpu_now() - c0) * static_cast<double>(cams) : 0;
      c0 = cpu_now();
      cv::imwrite((dir / "m.png").string(), mask, png);
      s.png += (cpu_now() - c0);
    }
  }
  writer.release();
  s.camera_frames = static_cast<double>(frames) * static_cast<double>(cams);
  return s;
}

// CPU time of the colour frames alone over [first, first + frames), s per camera frame.
double colour_cost(const sim::Simulator& simulator, int first, int frames) {
  cv::Mat colour;
  double total = 0;
  for (int f = first; f < first + frames; ++f) {
    const auto parts = simulator.parts(f);
    for (std::size_t c = 0; c < simulator.camera_count(); ++c) {
      const double c0 = cpu_now();
      simulator.render_colour(f, c, parts, colour);
      total += cpu_now() - c0;
    }
  }
  return total / (static_cast<double>(frames) * static_cast<double>(simulator.camera_count()));
}

void print_stages(const StageCosts& s, const sim::Simulator& simulator) {
  const double cams = static_cast<double>(simulator.camera_count());
  std::printf("  per camera frame, CPU time of one thread:\n");
  std::printf("    body parts                  %8.3f ms\n", 1e3 * s.per_frame(s.parts));
  std::printf("    colour frame                %8.3f ms\n", 1e3 * s.per_frame(s.colour));
  std::printf("    mask                        %8.3f ms\n", 1e3 * s.per_frame(s.mask));
  std::printf("    MJPG encode + write         %8.3f ms\n", 1e3 * s.per_frame(s.video));
  std::printf("    mask PNG write              %8.3f ms\n", 1e3 * s.per_frame(s.png));
  const double per = s.total();
  std::printf(
      "    total                       %8.3f ms = %.1f camera frames/s = %.2f x real time for %.0f "
      "cameras\n",
      1e3 * per, 1.0 / per, 1.0 / per / (cams * simulator.scene().fps()), cams);
}

// Ray-casts the scene's rooms; prints the setup line.
std::unique_ptr<sim::Simulator> build(sim::Scene scene, const char* what) {
  timespec p0{}, p1{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &p0);
  auto t = Steady::now();
  auto simulator = std::make_unique<sim::Simulator>(std::move(scene));
  const double setup = since(t);
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &p1);
  const double cpu = static_cast<double>(p1.tv_sec - p0.tv_sec) +
                     1e-9 * static_cast<double>(p1.tv_nsec - p0.tv_nsec);
  std::printf("  setup %-22s  %8.3f s wall, %.3f s CPU (all threads)\n", what, setup, cpu);
  return simulator;
}

bool run_whole(const sim::Simulator& simulator, const std::filesystem::path& dir,
               double& camera_fps) {
  sim::OutputOptions opt;
  opt.out_dir = dir;
  auto stats = sim::run_simulation(simulator, opt, SystemClock::instance());
  if (!stats) {
    std::fprintf(stderr, "bench_sim: %s\n", stats.error().c_str());
    return false;
  }
  camera_fps = stats->camera_frames_per_second();
  const double cams = static_cast<double>(simulator.camera_count());
  std::printf(
      "  run_simulation (video + masks, thread pool): %.2f s wall, %.1f camera frames/s, %.2f x "
      "real time\n",
      stats->render_seconds, camera_fps, camera_fps / (cams * simulator.scene().fps()));
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 4.0;
  std::string path = POMNET_SOURCE_DIR "/deploy/scenarios/paper.textproto";
  std::string hard_path = POMNET_SOURCE_DIR "/deploy/scenarios/paper-hard.textproto";
  {
    CLI::App app{"Times the simulator's rendering on the paper's scenario and its hard variant.", "bench_sim"};
    options::setup(app, "[SECONDS [SCENARIO [HARD_SCENARIO]]]");
    options::add_seconds(app, "seconds", seconds, "seconds of each scenario to simulate", 0.04, 1e6)
        ->option_text("SECONDS");
    app.add_option("scenario", path, "the scenario")->option_text("SCENARIO");
    app.add_option("hard", hard_path, "the hard scenario")->option_text("HARD_SCENARIO");
    if (const auto code = options::parse(app, argc, argv)) return *code;
  }
  auto scene = sim::load_scenario(path);
  if (!scene) {
    std::fprintf(stderr, "bench_sim: %s\n", scene.error().c_str());
    return 1;
  }
  scene->duration_s = seconds;
  std::printf("bench_sim: %s, %zu cameras, %.1f s at %.0f fps, OpenCV threads %d\n", path.c_str(),
              scene->cameras.size(), seconds, scene->fps(), cv::getNumThreads());
  const auto simulator = build(std::move(scene).value(), "(ray-cast rooms, UWB)");
  const int frames = simulator->frame_count();
  const auto dir = std::filesystem::temp_directory_path() / "pomnet_bench_sim";
  std::filesystem::create_directories(dir);
  print_stages(stage_costs(*simulator, 0, frames, dir), *simulator);
  double plain_fps = 0;
  if (!run_whole(*simulator, dir / "run", plain_fps)) return 1;

  if (hard_path != "-") {
    auto hard = sim::load_scenario(hard_path);
    if (!hard) {
      std::fprintf(stderr, "bench_sim: %s\n", hard.error().c_str());
      return 1;
    }
    // The window: seconds of scenario from t = 98 s (or the start, for a short scenario).
    const double from_s = hard->duration_s >= 98 + seconds ? 98.0 : 0.0;
    const int first = static_cast<int>(std::lround(from_s * hard->fps()));
    std::printf("\nnew features: %s, frames %d-%d (t = %.0f-%.0f s)\n", hard_path.c_str(), first,
                first + frames - 1, from_s, from_s + seconds);
    sim::Scene unshaded = *hard;
    unshaded.person_shadows.reset();
    sim::Scene short_hard = *hard;
    short_hard.duration_s = seconds;
    const auto with = build(std::move(hard).value(), "(hard, whole run)");
    const auto without = build(std::move(unshaded), "(hard, no shadows)");
    print_stages(stage_costs(*with, first, frames, dir), *with);
    const double base = colour_cost(*simulator, 0, frames);
    const double all = colour_cost(*with, first, frames);
    const double no_shadows = colour_cost(*without, first, frames);
    std::printf("  colour frame, CPU time of one thread:\n");
    std::printf("    paper (before)              %8.3f ms = %7.1f camera frames/s\n", 1e3 * base,
                1.0 / base);
    std::printf(
        "    hard, no person shadows     %8.3f ms = %7.1f camera frames/s  (lights, "
        "auto-exposure)\n",
        1e3 * no_shadows, 1.0 / no_shadows);
    std::printf(
        "    hard (after)                %8.3f ms = %7.1f camera frames/s  (%+.0f %% per frame)\n",
        1e3 * all, 1.0 / all, 100.0 * (all / base - 1.0));
    const auto whole = build(std::move(short_hard), "(hard, first seconds)");
    double hard_fps = 0;
    if (!run_whole(*whole, dir / "run-hard", hard_fps)) return 1;
    std::printf("  whole run, camera frames/s: paper %.1f, hard %.1f\n", plain_fps, hard_fps);
  }
  std::printf("  (wall-clock figures depend on the machine's load; the CPU figures less so)\n");
  std::filesystem::remove_all(dir);
  return 0;
}
