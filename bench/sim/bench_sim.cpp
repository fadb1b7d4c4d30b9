// bench_sim: how fast `pomnet sim` renders the paper scenario (four 640x480
// cameras at 25 fps). Prints the setup time (ray-casting the static room),
// then per camera frame the cost of each stage, single-threaded, and the
// whole run (run_simulation: colour + MJPG video + masks as PNG, with
// OpenCV's thread pool) as camera frames/s and as a multiple of real time.
// Usage: bench_sim [seconds of scenario] [scenario file] (default 4 s,
// deploy/scenarios/paper.textproto).

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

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

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 4.0;
  const std::string path = argc > 2 ? argv[2] : POMNET_SOURCE_DIR "/deploy/scenarios/paper.textproto";
  auto scene = sim::load_scenario(path);
  if (!scene) {
    std::fprintf(stderr, "bench_sim: %s\n", scene.error().c_str());
    return 1;
  }
  scene->duration_s = seconds;
  auto t = Steady::now();
  const sim::Simulator simulator(std::move(scene).value());
  const double setup = since(t);
  timespec pcpu{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &pcpu);
  const int frames = simulator.frame_count();
  const std::size_t cams = simulator.camera_count();
  std::printf("bench_sim: %s, %zu cameras, %d frames (%.1f s at %.0f fps), OpenCV threads %d\n",
              path.c_str(), cams, frames, seconds, simulator.scene().fps(), cv::getNumThreads());
  std::printf("  setup (ray-cast rooms, UWB)   %8.3f s wall, %.3f s CPU (all threads)\n", setup,
              static_cast<double>(pcpu.tv_sec) + 1e-9 * static_cast<double>(pcpu.tv_nsec));

  // Stage costs, one thread, over all frames and cameras.
  const auto dir = std::filesystem::temp_directory_path() / "pomnet_bench_sim";
  std::filesystem::create_directories(dir);
  double t_parts = 0, t_colour = 0, t_mask = 0, t_video = 0, t_png = 0;
  cv::Mat colour, mask;
  cv::VideoWriter writer((dir / "v.avi").string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                         simulator.scene().fps(), cv::Size(640, 480));
  const std::vector<int> png{cv::IMWRITE_PNG_COMPRESSION, 1, cv::IMWRITE_PNG_BILEVEL, 1};
  double c0 = 0;
  for (int f = 0; f < frames; ++f) {
    c0 = cpu_now();
    const auto parts = simulator.parts(f);
    t_parts += (cpu_now() - c0);
    for (std::size_t c = 0; c < cams; ++c) {
      c0 = cpu_now();
      simulator.render_colour(f, c, parts, colour);
      t_colour += (cpu_now() - c0);
      c0 = cpu_now();
      simulator.render_mask(f, c, parts, mask);
      t_mask += (cpu_now() - c0);
      c0 = cpu_now();
      if (c == 0) writer.write(colour);
      t_video += c == 0 ? (cpu_now() - c0) * static_cast<double>(cams) : 0;
      c0 = cpu_now();
      cv::imwrite((dir / "m.png").string(), mask, png);
      t_png += (cpu_now() - c0);
    }
  }
  writer.release();
  const double n = static_cast<double>(frames) * static_cast<double>(cams);
  std::printf("  per camera frame, CPU time of one thread:\n");
  std::printf("    body parts                  %8.3f ms\n", 1e3 * t_parts / n);
  std::printf("    colour frame                %8.3f ms\n", 1e3 * t_colour / n);
  std::printf("    mask                        %8.3f ms\n", 1e3 * t_mask / n);
  std::printf("    MJPG encode + write         %8.3f ms\n", 1e3 * t_video / n);
  std::printf("    mask PNG write              %8.3f ms\n", 1e3 * t_png / n);
  const double per = (t_parts + t_colour + t_mask + t_video + t_png) / n;
  std::printf("    total                       %8.3f ms = %.1f camera frames/s = %.2f x real time for %zu cameras\n",
              1e3 * per, 1.0 / per, 1.0 / per / (static_cast<double>(cams) * simulator.scene().fps()), cams);

  // The real thing.
  sim::OutputOptions opt;
  opt.out_dir = dir / "run";
  auto stats = sim::run_simulation(simulator, opt, SystemClock::instance());
  if (!stats) {
    std::fprintf(stderr, "bench_sim: %s\n", stats.error().c_str());
    return 1;
  }
  const double rt = stats->camera_frames_per_second() / (static_cast<double>(cams) * simulator.scene().fps());
  std::printf("  run_simulation (video + masks, thread pool): %.2f s wall, %.1f camera frames/s, %.2f x real time\n",
              stats->render_seconds, stats->camera_frames_per_second(), rt);
  std::printf("  (wall-clock figures depend on the machine's load; the CPU figures less so)\n");
  std::filesystem::remove_all(dir);
  return 0;
}
