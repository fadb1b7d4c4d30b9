// bench_pom: the POM solvers, naive against fast, in one run.
//  (a) the original program's test (../shared/pom-reference: 2 cameras,
//      160x120, 1332 locations), frames 160-189;
//  (b) a generated room like the seed's: deploy/rooms/paper-room.textproto
//      (7.1 x 6.9 m, 20 cm cells, four corner cameras) with the views set to
//      640x480, three people walking, 1 % of the pixels flipped.
// Prints ms per frame (median, p90; thread CPU time and wall time),
// iterations, the ratio, the largest difference, peak RSS and whether each
// target holds (judged on CPU time). Run it pinned to one core: taskset -c 1 bench_pom.
#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "pomnet/config/room.hpp"
#include "pomnet/geometry.hpp"
#include "pomnet/pom/solver.hpp"
#include "pomnet/pom_file.hpp"

namespace {

using namespace pomnet;
namespace fs = std::filesystem;

struct Scene {
  std::string name;
  pom::Geometry geometry;
  pom::Params params;
  std::vector<std::vector<std::vector<float>>> frames;  // [frame][camera] values
};

double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

struct Figures {
  double median_ms = 0, p90_ms = 0, mean_iterations = 0;
  // The solving thread's CPU time (CLOCK_THREAD_CPUTIME_ID): less sensitive
  // than wall time to the other processes sharing this machine's cores.
  double cpu_median_ms = 0, cpu_p90_ms = 0, cpu_per_iteration_us = 0;
  std::vector<std::vector<double>> answers;
};

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size())) - 1));
  return v[i];
}

Figures run(const Scene& s, pom::SolverKind kind, std::size_t max_frames) {
  auto solver = pom::Solver::create(s.geometry, s.params, pom::SolverOptions{kind, 1, true});
  if (!solver) {
    std::fprintf(stderr, "bench_pom: %s\n", solver.error().c_str());
    std::exit(1);
  }
  Figures f;
  std::vector<double> ms, cpu;
  pom::Solution sol;
  std::vector<pom::View> views(static_cast<std::size_t>(s.geometry.nb_cameras()));
  double iterations = 0;
  const std::size_t n = std::min(max_frames, s.frames.size());
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t c = 0; c < views.size(); ++c) views[c] = pom::View::from_values(s.frames[i][c].data());
    const double c0 = thread_cpu_ms();
    const auto t0 = std::chrono::steady_clock::now();
    const Status st = (*solver)->solve(pom::Frame{views, {}, {}}, sol);
    const auto t1 = std::chrono::steady_clock::now();
    cpu.push_back(thread_cpu_ms() - c0);
    if (!st) {
      std::fprintf(stderr, "bench_pom: %s\n", st.message.c_str());
      std::exit(1);
    }
    ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    iterations += sol.iterations;
    f.answers.push_back(sol.occupancy);
  }
  f.median_ms = percentile(ms, 0.5);
  f.p90_ms = percentile(ms, 0.9);
  f.cpu_median_ms = percentile(cpu, 0.5);
  f.cpu_p90_ms = percentile(cpu, 0.9);
  f.mean_iterations = iterations / static_cast<double>(n);
  double cpu_total = 0;
  for (double c : cpu) cpu_total += c;
  f.cpu_per_iteration_us = cpu_total * 1e3 / iterations;
  return f;
}

bool reference_scene(Scene& s) {
  const fs::path dir = fs::path(POMNET_SHARED_DIR) / "pom-reference";
  auto pom = read_pom_file((dir / "test.pom").string());
  if (!pom) {
    std::printf("(a) skipped: %s\n", pom.error().c_str());
    return false;
  }
  s.name = "(a) reference test.pom, 2 cameras 160x120, 1332 locations, frames 160-189";
  s.geometry = {pom->view_width, pom->view_height, pom->nb_locations, pom->rectangles};
  if (pom->proba_ignored) s.params.proba_ignored = *pom->proba_ignored;
  for (int f = 160; f < 190; ++f) {
    std::vector<std::vector<float>> cams;
    for (int c = 0; c < pom->nb_cameras; ++c) {
      const std::string path = (dir / *format_pom_name(pom->input_view_format, c, f)).string();
      const cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
      if (img.empty()) {
        std::printf("(a) skipped: cannot read %s\n", path.c_str());
        return false;
      }
      std::vector<float> v(static_cast<std::size_t>(img.cols) * img.rows);
      for (int y = 0; y < img.rows; ++y) {
        for (int x = 0; x < img.cols; ++x) {
          const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
          v[static_cast<std::size_t>(y) * img.cols + x] = static_cast<float>(p[0] + p[1] + p[2]) / 765.0f;
        }
      }
      cams.push_back(std::move(v));
    }
    s.frames.push_back(std::move(cams));
  }
  return true;
}

bool generated_scene(Scene& s, int frames, int view_w, int view_h) {
  const fs::path path = fs::path(POMNET_SOURCE_DIR) / "deploy/rooms/paper-room.textproto";
  auto room = config::load_room(path);
  if (!room) {
    std::printf("(b) skipped: %s\n", room.error().c_str());
    return false;
  }
  for (auto& cam : *room->mutable_cameras()) {
    cam.set_view_width(view_w);
    cam.set_view_height(view_h);
  }
  auto cameras = geometry::cameras_from_config(*room);
  if (!cameras) {
    std::printf("(b) skipped: %s\n", cameras.error().c_str());
    return false;
  }
  const geometry::Grid grid = geometry::grid_from_config(room->grid());
  const geometry::PersonModel person = geometry::person_from_config(room->person());
  s.geometry.view_width = view_w;
  s.geometry.view_height = view_h;
  s.geometry.nb_cells = grid.count();
  s.geometry.rectangles = geometry::pom_rectangles(*cameras, grid, person);
  const int nc = static_cast<int>(cameras->size());
  char name[256];
  std::snprintf(name, sizeof name,
                "(b) generated paper room, %d cameras %dx%d, %d locations (%dx%d cells of %.0f cm), 3 people, 1 %% noise",
                nc, view_w, view_h, grid.count(), grid.cells_x, grid.cells_y, grid.cell_size * 100);
  s.name = name;
  const double sx = grid.cells_x * grid.cell_size, sy = grid.cells_y * grid.cell_size;
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(0, 1);
  for (int f = 0; f < frames; ++f) {
    const double t = static_cast<double>(f) / frames;
    // Three people on three lines, as in the seed's experiment.
    const Eigen::Vector2d people[] = {
        {grid.origin_x + sx * (0.2 + 0.6 * t), grid.origin_y + sy * 0.3},
        {grid.origin_x + sx * 0.7, grid.origin_y + sy * (0.8 - 0.5 * t)},
        {grid.origin_x + sx * (0.25 + 0.4 * t), grid.origin_y + sy * (0.45 + 0.4 * t)}};
    std::vector<std::vector<float>> cams;
    for (int c = 0; c < nc; ++c) {
      std::vector<float> v(static_cast<std::size_t>(view_w) * view_h, 0.0f);
      for (const auto& p : people) {
        const PomRect r = geometry::person_rectangle((*cameras)[static_cast<std::size_t>(c)], p, person);
        if (!r.visible()) continue;
        for (int y = r.ymin; y <= r.ymax; ++y) {
          for (int x = r.xmin; x <= r.xmax; ++x) v[static_cast<std::size_t>(y) * view_w + x] = 1.0f;
        }
      }
      for (auto& px : v) {
        if (u(rng) < 0.01) px = 1.0f - px;
      }
      cams.push_back(std::move(v));
    }
    s.frames.push_back(std::move(cams));
  }
  return true;
}

double max_difference(const Figures& a, const Figures& b) {
  double d = 0;
  for (std::size_t i = 0; i < std::min(a.answers.size(), b.answers.size()); ++i) {
    for (std::size_t k = 0; k < a.answers[i].size(); ++k) d = std::max(d, std::abs(a.answers[i][k] - b.answers[i][k]));
  }
  return d;
}

void print(const char* name, const Figures& f) {
  std::printf("  %-5s: cpu %8.2f ms/frame median, %8.2f p90 | wall %8.2f median, %8.2f p90 | %.1f iterations/frame, "
              "%.1f us cpu/iteration (%zu frames)\n",
              name, f.cpu_median_ms, f.cpu_p90_ms, f.median_ms, f.p90_ms, f.mean_iterations, f.cpu_per_iteration_us,
              f.answers.size());
}

struct Comparison {
  Figures naive, fast;
  bool with_naive = false;
  double cpu_ratio = 0, wall_ratio = 0, max_dq = 0;
};

// Runs both solvers on a scene (naive on its first naive_frames frames, none
// when 0) and prints the figures.
Comparison compare(const Scene& s, std::size_t naive_frames) {
  std::printf("%s\n", s.name.c_str());
  Comparison c;
  c.with_naive = naive_frames > 0;
  if (c.with_naive) {
    c.naive = run(s, pom::SolverKind::naive, naive_frames);
    print("naive", c.naive);
  }
  c.fast = run(s, pom::SolverKind::fast, s.frames.size());
  print("fast", c.fast);
  std::printf("  fast: %.1f frames/s by cpu time, %.1f by wall time\n", 1000 / c.fast.cpu_median_ms,
              1000 / c.fast.median_ms);
  if (c.with_naive) {
    c.cpu_ratio = c.naive.cpu_median_ms / c.fast.cpu_median_ms;
    c.wall_ratio = c.naive.median_ms / c.fast.median_ms;
    c.max_dq = max_difference(c.naive, c.fast);
    std::printf("  ratio naive/fast (medians): cpu %.1fx, wall %.1fx; max |q_naive - q_fast| %.2g over %zu frames\n",
                c.cpu_ratio, c.wall_ratio, c.max_dq, c.naive.answers.size());
  }
  return c;
}

std::string load_average() {
  std::FILE* f = std::fopen("/proc/loadavg", "r");
  if (!f) return "unknown";
  char buf[128] = {};
  const bool ok = std::fgets(buf, sizeof buf, f) != nullptr;
  std::fclose(f);
  std::string out = ok ? buf : "unknown";
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return out;
}

bool verdict(const char* what, bool holds, bool& ok) {
  std::printf("  target %s: %s\n", what, holds ? "HOLDS" : "MISSED");
  ok = ok && holds;
  return holds;
}

}  // namespace

int main(int argc, char** argv) {
  int frames_b = 30;
  std::size_t naive_frames_b = 10;
  bool naive = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::printf(
          "usage: bench_pom [--frames N] [--naive-frames N] [--fast-only]\n"
          "  --frames N        frames of the generated room (b) for fast (default 30)\n"
          "  --naive-frames N  how many of them naive solves (default 10; ~1-2 s each)\n"
          "  --fast-only       time the fast solver only (no ratios, no ratio verdicts)\n"
          "Times are per frame: the solving thread's CPU time (the verdicts use it: the\n"
          "cores are shared) and wall time. Run pinned to one core: taskset -c 1 bench_pom\n");
      return 0;
    } else if (a == "--frames" && i + 1 < argc) {
      frames_b = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--naive-frames" && i + 1 < argc) {
      naive_frames_b = static_cast<std::size_t>(std::max(1, std::atoi(argv[++i])));
    } else if (a == "--fast-only") {
      naive = false;
    } else {
      std::fprintf(stderr, "bench_pom: unknown argument '%s' (see --help)\n", a.c_str());
      return 2;
    }
  }
  const bool simd = pom::Solver::create(pom::Geometry{1, 1, 1, {{PomRect::not_visible()}}}, {}).value()->uses_simd();
  std::printf("bench_pom: fast kernels %s, one thread; load average at start: %s\n",
              simd ? "AVX-512 (double)" : "scalar (no AVX-512)", load_average().c_str());
  bool ok = true;
  Scene a;
  if (reference_scene(a)) {
    const Comparison c = compare(a, naive ? a.frames.size() : 0);
    if (c.with_naive) {
      verdict("fast >= 5x naive on (a), cpu medians", c.cpu_ratio >= 5, ok);
      verdict("max |q_naive - q_fast| <= 1e-4 on (a)", c.max_dq <= 1e-4, ok);
    }
  }
  Scene b;
  if (generated_scene(b, frames_b, 640, 480)) {
    const Comparison c = compare(b, naive ? naive_frames_b : 0);
    if (c.with_naive) {
      verdict("fast >= 20x naive on (b), cpu medians", c.cpu_ratio >= 20, ok);
      verdict("max |q_naive - q_fast| <= 1e-4 on (b)", c.max_dq <= 1e-4, ok);
    }
    char what[128];
    std::snprintf(what, sizeof what, "25 frames/s on one core on (b): cpu median %.2f ms <= 40 ms",
                  c.fast.cpu_median_ms);
    verdict(what, c.fast.cpu_median_ms <= 40, ok);
  }
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  std::printf("peak RSS: %.1f MiB; load average at end: %s\n", static_cast<double>(ru.ru_maxrss) / 1024.0,
              load_average().c_str());
  return ok ? 0 : 1;
}
