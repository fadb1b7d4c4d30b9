// bench_pom: the POM solvers, naive against fast, in one run.
//  (a) the original program's test (../shared/pom-reference: 2 cameras,
//      160x120, 1332 locations), frames 160-189;
//  (b) a generated room like the seed's: deploy/rooms/paper-room.textproto
//      (7.1 x 6.9 m, 20 cm cells, four corner cameras) with the views set to
//      640x480, three people walking, 1 % of the pixels flipped.
// Prints ms per frame (median, p90; thread CPU time and wall time),
// iterations, the ratio, the largest difference, peak RSS and whether each
// target holds (judged on CPU time, best of --repeat solves per frame). Run it pinned to one core: taskset -c 1 bench_pom.
// --kernels avx512,avx2,scalar times the fast solver once per kernel target,
// frame by frame in turn (same load), and compares each with the first.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "pomnet/options/options.hpp"
#include "pomnet/clock.hpp"
#include "pomnet/config/room.hpp"
#include "pomnet/geometry.hpp"
#include "pomnet/geometry/view_mapper.hpp"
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
  return static_cast<double>(thread_cpu_ns()) / 1e6;
}

struct Figures {
  // Over the frames, of every solve: wall time, and the solving thread's CPU
  // time (CLOCK_THREAD_CPUTIME_ID), less sensitive to the other processes
  // sharing this machine's cores.
  double median_ms = 0, p90_ms = 0, cpu_median_ms = 0, cpu_p90_ms = 0;
  // Over the frames, of each frame's fastest solve (CPU time) out of its
  // repeats: the figure least disturbed by the load; the verdicts use it.
  double cpu_best_median_ms = 0;
  double mean_iterations = 0, cpu_per_iteration_us = 0;
  int repeats = 1;
  std::vector<std::vector<double>> answers;
  // Raw samples.
  std::vector<double> ms, cpu, cpu_best;
  double iterations = 0;
};

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size())) - 1));
  return v[i];
}

std::unique_ptr<pom::Solver> make_solver(const Scene& s, pom::SolverKind kind,
                                         pom::KernelTarget kernels = pom::KernelTarget::automatic) {
  pom::SolverOptions options{kind, 1, true};
  options.kernels = kernels;
  auto solver = pom::Solver::create(s.geometry, s.params, options);
  if (!solver) {
    std::fprintf(stderr, "bench_pom: %s\n", solver.error().c_str());
    std::exit(1);
  }
  return std::move(solver).value();
}

// Solves frame i `repeats` times, adding the samples to f.
void solve_frame(pom::Solver& solver, const Scene& s, std::size_t i, int repeats, Figures& f) {
  std::vector<pom::View> views(static_cast<std::size_t>(s.geometry.nb_cameras()));
  for (std::size_t c = 0; c < views.size(); ++c) views[c] = pom::View::from_values(s.frames[i][c].data());
  pom::Solution sol;
  double best = 1e300;
  for (int r = 0; r < repeats; ++r) {
    const double c0 = thread_cpu_ms();
    const auto t0 = std::chrono::steady_clock::now();
    const Status st = solver.solve(pom::Frame{views, {}, {}}, sol);
    const auto t1 = std::chrono::steady_clock::now();
    const double cpu = thread_cpu_ms() - c0;
    if (!st) {
      std::fprintf(stderr, "bench_pom: %s\n", st.message.c_str());
      std::exit(1);
    }
    f.cpu.push_back(cpu);
    f.ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    f.iterations += sol.iterations;
    best = std::min(best, cpu);
  }
  f.cpu_best.push_back(best);
  f.repeats = repeats;
  f.answers.push_back(sol.occupancy);
}

void summarise(Figures& f) {
  if (f.cpu.empty()) return;
  f.median_ms = percentile(f.ms, 0.5);
  f.p90_ms = percentile(f.ms, 0.9);
  f.cpu_median_ms = percentile(f.cpu, 0.5);
  f.cpu_p90_ms = percentile(f.cpu, 0.9);
  f.cpu_best_median_ms = percentile(f.cpu_best, 0.5);
  f.mean_iterations = f.iterations / static_cast<double>(f.cpu.size());
  double cpu_total = 0;
  for (double c : f.cpu) cpu_total += c;
  f.cpu_per_iteration_us = cpu_total * 1e3 / f.iterations;
}

bool reference_scene(Scene& s) {
  const fs::path dir = fs::path(POMNET_SHARED_DIR) / "pom-reference";
  auto pom = read_pom_file((dir / "test.pom").string());
  if (!pom) {
    std::printf("(a) skipped: %s\n", pom.error().c_str());
    return false;
  }
  s.name = "(a) reference test.pom, 2 cameras 160x120, 1332 locations, frames 160-189";
  s.geometry = {pom->view_width, pom->view_height, pom->nb_locations, pom->rectangles, {}};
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

bool generated_scene(Scene& s, int frames, int view_w, int view_h, double k1) {
  const fs::path path = fs::path(POMNET_SOURCE_DIR) / "deploy/rooms/paper-room.textproto";
  auto room = config::load_room(path);
  if (!room) {
    std::printf("(b) skipped: %s\n", room.error().c_str());
    return false;
  }
  for (auto& cam : *room->mutable_cameras()) {
    cam.set_view_width(view_w);
    cam.set_view_height(view_h);
    if (k1 != 0) {
      cam.clear_distortion();
      for (double d : {k1, 0.0, 0.0, 0.0, 0.0}) cam.add_distortion(d);
    }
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
  double evidence = 0;
  for (const auto& cam : *cameras) {
    auto valid = geometry::valid_view_region(cam, true);
    evidence += valid->empty() ? 1.0
                               : static_cast<double>(std::count(valid->begin(), valid->end(), std::uint8_t{1})) /
                                     static_cast<double>(valid->size());
    s.geometry.camera_views.push_back(pom::CameraView{view_w, view_h, std::move(valid).value()});
  }
  char name[256];
  std::snprintf(name, sizeof name,
                "(b) generated paper room, %d cameras %dx%d, %d locations (%dx%d cells of %.0f cm), 3 people, 1 %% noise, "
                "%.1f %% of the views evidence",
                nc, view_w, view_h, grid.count(), grid.cells_x, grid.cells_y, grid.cell_size * 100, 100 * evidence / nc);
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
  std::printf("  %-5s: cpu %8.2f ms/frame median (best of %d: %8.2f), %8.2f p90 | wall %8.2f median, %8.2f p90 | "
              "%.1f iterations/frame, %.1f us cpu/iteration (%zu frames)\n",
              name, f.cpu_median_ms, f.repeats, f.cpu_best_median_ms, f.cpu_p90_ms, f.median_ms, f.p90_ms,
              f.mean_iterations, f.cpu_per_iteration_us, f.answers.size());
}

struct Comparison {
  Figures naive, fast;  // fast: the first kernel target's
  std::vector<Figures> targets;  // per kernel target, fast
  bool with_naive = false;
  double cpu_ratio = 0, best_ratio = 0, wall_ratio = 0, max_dq = 0;
};

// Runs the naive solver and the fast one with each kernel target on a
// scene, frame by frame in turn so that all see the same load (naive on the
// first naive_frames frames, none when 0), and prints the figures.
Comparison compare(const Scene& s, std::size_t naive_frames, int naive_repeats, int fast_repeats,
                   const std::vector<pom::KernelTarget>& kernels) {
  std::printf("%s\n", s.name.c_str());
  Comparison c;
  c.with_naive = naive_frames > 0;
  auto naive = make_solver(s, pom::SolverKind::naive);
  std::vector<std::unique_ptr<pom::Solver>> fast;
  for (pom::KernelTarget k : kernels) fast.push_back(make_solver(s, pom::SolverKind::fast, k));
  c.targets.resize(fast.size());
  for (std::size_t i = 0; i < s.frames.size(); ++i) {
    if (i < naive_frames) solve_frame(*naive, s, i, naive_repeats, c.naive);
    for (std::size_t t = 0; t < fast.size(); ++t) solve_frame(*fast[t], s, i, fast_repeats, c.targets[t]);
  }
  summarise(c.naive);
  for (auto& f : c.targets) summarise(f);
  c.fast = c.targets.front();
  if (c.with_naive) print("naive", c.naive);
  for (std::size_t t = 0; t < fast.size(); ++t) {
    const char* name = pom::kernel_target_name(fast[t]->kernel_target());
    print(name, c.targets[t]);
    if (t > 0) {
      const Figures& f0 = c.targets.front();
      const Figures& f = c.targets[t];
      std::printf("  %-6s / %-6s: cpu %.2fx (best of repeats: %.2fx), wall %.2fx; max |dq| %.2g\n", name,
                  pom::kernel_target_name(fast.front()->kernel_target()), f.cpu_median_ms / f0.cpu_median_ms,
                  f.cpu_best_median_ms / f0.cpu_best_median_ms, f.median_ms / f0.median_ms, max_difference(f0, f));
    }
  }
  std::printf("  fast (%s): %.1f frames/s by cpu time (best of %d: %.1f), %.1f by wall time\n",
              pom::kernel_target_name(fast.front()->kernel_target()), 1000 / c.fast.cpu_median_ms, c.fast.repeats,
              1000 / c.fast.cpu_best_median_ms, 1000 / c.fast.median_ms);
  if (c.with_naive) {
    c.cpu_ratio = c.naive.cpu_median_ms / c.fast.cpu_median_ms;
    c.best_ratio = c.naive.cpu_best_median_ms / c.fast.cpu_best_median_ms;
    c.wall_ratio = c.naive.median_ms / c.fast.median_ms;
    for (const auto& f : c.targets) c.max_dq = std::max(c.max_dq, max_difference(c.naive, f));
    std::printf("  ratio naive/fast (medians): cpu %.1fx (best of repeats: %.1fx), wall %.1fx; "
                "max |q_naive - q_fast| %.2g over %zu frames (every kernel target)\n",
                c.cpu_ratio, c.best_ratio, c.wall_ratio, c.max_dq, c.naive.answers.size());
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
  int repeats = 3;
  int view_w = 640, view_h = 480;
  double k1 = 0;
  std::vector<pom::KernelTarget> kernels{pom::KernelTarget::automatic};
  {
    namespace options = pomnet::options;
    CLI::App app{"Times the POM solvers per frame: naive and fast on the reference room (a) and a generated\n"
                 "room (b).", "bench_pom"};
    options::setup(app, "[options]",
                   "Times are per frame: the solving thread's CPU time and wall time, medians and\n"
                   "p90 over every solve, and the median over frames of each frame's fastest solve\n"
                   "(CPU time) of its repeats, which the verdicts use: the cores are shared and a\n"
                   "loaded machine slows every solve. The two solvers take turns frame by frame.\n"
                   "Run pinned to one core: taskset -c 1 bench_pom");
    app.add_option("--frames", frames_b, "frames of the generated room (b) for fast")
        ->option_text("N")
        ->check(options::whole(1, 1000000));
    app.add_option("--naive-frames", naive_frames_b, "how many of them naive solves, once each (~1-2 s each)")
        ->option_text("N")
        ->check(options::whole(1, 1000000));
    app.add_option("--repeat", repeats, "solves of each frame by fast, and by naive on (a)")
        ->option_text("R")
        ->check(options::whole(1, 1000000));
    options::add_parsed(
        app, "--view", "WxH", "POM view size of the generated room (b)",
        [&](const std::string& v) {
          const auto x = v.find('x');
          std::string w = v.substr(0, x), h = x == std::string::npos ? "" : v.substr(x + 1);
          if (x == std::string::npos || !options::whole(1, 100000)(w).empty() || !options::whole(1, 100000)(h).empty())
            return Status::error("wants WxH, e.g. 320x240, not '" + v + "'");
          view_w = std::stoi(w);
          view_h = std::stoi(h);
          return Status::ok_status();
        },
        std::to_string(view_w) + "x" + std::to_string(view_h));
    app.add_option("--k1", k1,
                   "give (b)'s cameras this radial distortion instead of theirs (e.g. 0.3:\n"
                   "blank undistorted corners, so each view has a valid-pixel mask) (default: theirs)")
        ->option_text("K")
        ->check(options::number(-1e6, 1e6));
    app.add_flag_callback("--fast-only", [&naive] { naive = false; },
                          "time the fast solver only (no ratios, no ratio verdicts)");
    options::add_parsed(
        app, "--kernels", "LIST",
        "the fast solver's kernel targets, comma-separated, each timed in\n"
        "turn frame by frame (default auto; the ratios and verdicts use the\n"
        "first); this CPU runs: auto, " + pom::available_kernel_target_names(),
        [&kernels](const std::string& list) {
          kernels.clear();
          for (std::size_t at = 0; at <= list.size();) {
            const std::size_t end = std::min(list.find(',', at), list.size());
            auto k = pom::parse_kernel_target(std::string_view(list).substr(at, end - at));
            if (!k) return k.status();
            kernels.push_back(*k);
            at = end + 1;
          }
          return Status::ok_status();
        });
    if (const auto code = options::parse(app, argc, argv)) return *code;
  }
  std::string names;
  for (pom::KernelTarget k : kernels) {
    pom::SolverOptions options;
    options.kernels = k;
    auto probe = pom::Solver::create(pom::Geometry{1, 1, 1, {{PomRect::not_visible()}}, {}}, {}, options);
    if (!probe) {
      std::fprintf(stderr, "bench_pom: --kernels: %s\n", probe.error().c_str());
      return 2;
    }
    names += std::string(names.empty() ? "" : ", ") + pom::kernel_target_name((*probe)->kernel_target());
  }
  std::printf("bench_pom: fast kernels %s (this CPU runs: %s), double precision, one thread; load average at "
              "start: %s\n",
              names.c_str(), pom::available_kernel_target_names().c_str(), load_average().c_str());
  bool ok = true;
  Scene a;
  if (reference_scene(a)) {
    const Comparison c = compare(a, naive ? a.frames.size() : 0, repeats, repeats, kernels);
    if (c.with_naive) {
      verdict("fast >= 5x naive on (a), cpu best-of-repeats medians", c.best_ratio >= 5, ok);
      verdict("max |q_naive - q_fast| <= 1e-4 on (a)", c.max_dq <= 1e-4, ok);
    }
  }
  Scene b;
  if (generated_scene(b, frames_b, view_w, view_h, k1)) {
    const Comparison c = compare(b, naive ? naive_frames_b : 0, 1, repeats, kernels);
    if (c.with_naive) {
      verdict("fast >= 20x naive on (b), cpu medians (naive solved once per frame)", c.cpu_ratio >= 20, ok);
      verdict("max |q_naive - q_fast| <= 1e-4 on (b)", c.max_dq <= 1e-4, ok);
    }
    char what[128];
    std::snprintf(what, sizeof what, "25 frames/s on one core on (b): cpu best-of-%d median %.2f ms <= 40 ms",
                  c.fast.repeats, c.fast.cpu_best_median_ms);
    verdict(what, c.fast.cpu_best_median_ms <= 40, ok);
  }
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  std::printf("peak RSS: %.1f MiB; load average at end: %s\n", static_cast<double>(ru.ru_maxrss) / 1024.0,
              load_average().c_str());
  return ok ? 0 : 1;
}
