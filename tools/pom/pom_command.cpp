// pomnet pom FILE.pom: runs the POM solver on a reference-format configuration
// and its PNG views, writing the same files as the original `pom` program.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "pomnet/pom/solver.hpp"
#include "pomnet/options/options.hpp"
#include "pomnet/pom_file.hpp"
#include "pomnet/tools/commands.hpp"

namespace pomnet::tools {
namespace {

namespace fs = std::filesystem;

constexpr const char* kDescription =
    "Runs the Probabilistic Occupancy Map on a reference-format .pom file, as the\n"
    "original POM program does: for every PROCESS line, reads each frame's views\n"
    "(INPUT_VIEW_FORMAT, one PNG per camera, a pixel's value (R+G+B)/(3*255), grey levels\n"
    "kept as the original does), solves, and writes RESULT_FORMAT (one \"location\n"
    "probability\" line per location, 6 significant digits),\n"
    "RESULT_VIEW_FORMAT (the average synthetic image over the view, per camera) and\n"
    "CONVERGENCE_VIEW_FORMAT (the same at every iteration) when the file sets them.\n"
    "In formats %c is the camera, %f the frame, %i the iteration. Relative paths are\n"
    "taken from the .pom file's directory (see --base-dir). A view that is missing or\n"
    "unreadable means that camera is missing for that frame (said on stderr).";

constexpr const char* kDefaults =
    "Parameters not set in the file take the original's defaults: PRIOR 0.01,\n"
    "SIGMA_IMAGE_DENSITY 0.01, SMOOTHING_COEFFICIENT 0.8, MAX_NB_SOLVER_ITERATIONS 100,\n"
    "ERROR_MAX 1e-4, NB_STABLE_ERROR_FOR_CONVERGENCE 5, PROBA_IGNORED 1.0.";

struct Options {
  std::string pom_path;
  pom::SolverKind solver = pom::SolverKind::fast;
  int threads = 1;
  bool simd = true;
  pom::KernelTarget kernels = pom::KernelTarget::automatic;
  std::optional<PomProcess> frames;
  std::optional<std::string> base_dir;
  std::optional<std::string> input_view_format, result_format, result_view_format, convergence_view_format;
  std::optional<double> proba_ignored;
  std::optional<int> max_iterations;
  bool quiet = false;
};

// Nothing: go on; otherwise the exit code.
std::optional<int> parse_args(int argc, char** argv, Options& o) {
  CLI::App app{kDescription, "pomnet pom"};
  options::setup(app, "FILE.pom [options]", kDefaults);
  app.add_option("pom", o.pom_path, "the reference-format .pom file")->option_text("FILE.pom")->required();
  options::add_choice(app, "--solver", o.solver, {{"naive", pom::SolverKind::naive}, {"fast", pom::SolverKind::fast}},
                      "solver implementation; same answers");
  app.add_option("--threads", o.threads, "solve cameras on up to N threads")->option_text("N")->check(options::whole(1, 256));
  app.add_flag_callback("--no-simd", [&o] { o.simd = false; },
                        "fast solver: use the portable kernels (same as --kernels scalar)");
  options::add_parsed(app, "--kernels", "auto|avx512|avx2|neon|sve|scalar",
                      "fast solver: which vector kernels (this CPU runs: auto, " +
                          pom::available_kernel_target_names() + ")",
                      [&o](const std::string& v) {
                        auto k = pom::parse_kernel_target(v);
                        if (!k) return k.status();
                        o.kernels = *k;
                        return Status::ok_status();
                      },
                      "auto");
  options::add_parsed(app, "--frames", "FIRST:COUNT",
                      "process these frames instead of the file's PROCESS lines (default: the PROCESS lines)",
                      [&o](const std::string& v) {
                        const auto colon = v.find(':');
                        std::string first = v.substr(0, colon), count = colon == std::string::npos ? "" : v.substr(colon + 1);
                        if (colon == std::string::npos || !options::whole(INT32_MIN, INT32_MAX)(first).empty() ||
                            !options::whole(0, INT32_MAX)(count).empty())
                          return Status::error("needs FIRST:COUNT, e.g. 160:10");
                        o.frames = PomProcess{std::stoi(first), std::stoi(count)};
                        return Status::ok_status();
                      });
  options::add_parsed(app, "--base-dir", "DIR", "resolve relative paths from DIR (default: the .pom file's directory)",
                      [&o](const std::string& v) {
                        o.base_dir = v;
                        return Status::ok_status();
                      });
  const auto format = [](std::optional<std::string>& target) {
    return [&target](const std::string& v) {
      if (Status s = check_pom_format(v); !s) return s;
      target = v;
      return Status::ok_status();
    };
  };
  options::add_parsed(app, "--input-view-format", "F", "override INPUT_VIEW_FORMAT (default: the file's)",
                      format(o.input_view_format));
  options::add_parsed(app, "--result-format", "F", "override RESULT_FORMAT ('' writes no result files; default: the file's)",
                      format(o.result_format));
  options::add_parsed(app, "--result-view-format", "F",
                      "override RESULT_VIEW_FORMAT ('' writes no result views; default: the file's)",
                      format(o.result_view_format));
  options::add_parsed(app, "--convergence-view-format", "F",
                      "override CONVERGENCE_VIEW_FORMAT ('' writes none; default: the file's)",
                      format(o.convergence_view_format));
  options::add_parsed(app, "--proba-ignored", "P", "override PROBA_IGNORED (default: the file's, else 1.0)",
                      [&o](const std::string& v) {
                        std::string t = v;
                        if (auto e = options::number(-1e300, 1e300)(t); !e.empty()) return Status::error("needs a number, not '" + v + "'");
                        o.proba_ignored = std::stod(v);
                        return Status::ok_status();
                      });
  options::add_parsed(app, "--max-iterations", "N",
                      "override MAX_NB_SOLVER_ITERATIONS (default: the file's, else 100)",
                      [&o](const std::string& v) {
                        std::string t = v;
                        if (auto e = options::whole(1, INT32_MAX)(t); !e.empty()) return Status::error(e);
                        o.max_iterations = std::stoi(v);
                        return Status::ok_status();
                      });
  app.add_flag("--quiet", o.quiet, "print nothing on stdout (errors still go to stderr)");
  return options::parse(app, argc, argv);
}

std::string resolve(const fs::path& base, const std::string& name) {
  const fs::path p(name);
  return p.is_absolute() ? name : (base / p).string();
}

// Reads a view as the original does: (R + G + B) / (3 * 255) per pixel.
// Returns false (with a reason) when the file is missing or unreadable.
bool read_view(const std::string& path, int w, int h, std::vector<float>& out, std::string& why) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    why = "not found";
    return false;
  }
  const cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  if (img.empty()) {
    why = "unreadable (not an image OpenCV can decode)";
    return false;
  }
  if (img.cols != w || img.rows != h) {
    why = "is " + std::to_string(img.cols) + "x" + std::to_string(img.rows) + ", the room's views are " +
          std::to_string(w) + "x" + std::to_string(h);
    return false;
  }
  out.resize(static_cast<std::size_t>(w) * h);
  for (int y = 0; y < h; ++y) {
    const cv::Vec3b* row = img.ptr<cv::Vec3b>(y);
    for (int x = 0; x < w; ++x) {
      const int sum = row[x][0] + row[x][1] + row[x][2];
      out[static_cast<std::size_t>(y) * w + x] = static_cast<float>(sum) / (3 * 255);
    }
  }
  return true;
}

// The original's "stochastic view": the average synthetic image in blue/white
// (dark blue = surely on, white = surely off), the view's on pixels tinted
// green, a black dot at the bottom centre of every visible rectangle.
cv::Mat stochastic_view(const pom::Geometry& g, int camera, std::span<const double> occupancy,
                        const float* view, std::vector<double>& off) {
  pom::pixel_off_probability(g, camera, occupancy, off);
  const int w = g.view_width;
  const int h = g.view_height;
  std::vector<std::uint8_t> dots(static_cast<std::size_t>(w) * h, 0);
  for (const PomRect& r : g.rectangles[static_cast<std::size_t>(camera)]) {
    if (r.visible() && r.xmin > 0 && r.xmax < w - 1 && r.ymax < h - 1) {
      dots[static_cast<std::size_t>(r.ymax) * w + (r.xmax + r.xmin) / 2] = 1;
    }
  }
  cv::Mat img(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y) {
    cv::Vec3b* row = img.ptr<cv::Vec3b>(y);
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      const double a = off[i];
      double r = 0, gr = 0, b = 0;
      if (!dots[i]) {
        if (a < 0.5) {
          b = 2 * a;
        } else {
          r = gr = (a - 0.5) * 2;
          b = 1.0;
        }
      }
      const double c = view ? view[i] : 0.0;
      r = (1 - c) * r;
      gr = c * 0.8 + (1 - c) * gr;
      b = c * 0.6 + (1 - c) * b;
      row[x] = cv::Vec3b(static_cast<std::uint8_t>(255 * b), static_cast<std::uint8_t>(255 * gr),
                         static_cast<std::uint8_t>(255 * r));
    }
  }
  return img;
}

bool write_png(const std::string& path, const cv::Mat& img) {
  try {
    if (cv::imwrite(path, img)) return true;
  } catch (const cv::Exception&) {
  }
  std::fprintf(stderr, "pomnet pom: cannot write %s\n", path.c_str());
  return false;
}

class ConvergenceWriter final : public pom::IterationObserver {
 public:
  ConvergenceWriter(const pom::Geometry& g, const std::string& format, const fs::path& base, int frame,
                    const std::vector<const float*>& views, bool quiet)
      : g_(g), format_(format), base_(base), frame_(frame), views_(views), quiet_(quiet) {}
  void on_iteration(const pom::IterationInfo& info) override {
    occupancy_.resize(info.absence.size());
    for (std::size_t k = 0; k < info.absence.size(); ++k) occupancy_[k] = 1 - info.absence[k];
    for (int c = 0; c < g_.nb_cameras(); ++c) {
      auto name = format_pom_name(format_, c, frame_, info.iteration);
      if (!name) continue;
      const std::string path = resolve(base_, *name);
      if (!quiet_) std::cout << "Saving " << path << "\n";
      if (!write_png(path, stochastic_view(g_, c, occupancy_, views_[static_cast<std::size_t>(c)], off_))) ok = false;
    }
  }
  bool ok = true;

 private:
  const pom::Geometry& g_;
  const std::string& format_;
  const fs::path& base_;
  int frame_;
  const std::vector<const float*>& views_;
  bool quiet_;
  std::vector<double> occupancy_, off_;
};

}  // namespace

int run_pom(int argc, char** argv) {
  Options o;
  if (const auto code = parse_args(argc, argv, o)) return *code;

  auto file = read_pom_file(o.pom_path);
  if (!file) {
    std::fprintf(stderr, "pomnet pom: %s\n", file.error().c_str());
    return 1;
  }
  PomFile& pf = *file;
  if (!pf.has_room()) {
    std::fprintf(stderr, "pomnet pom: %s: no ROOM line\n", o.pom_path.c_str());
    return 1;
  }
  if (o.input_view_format) pf.input_view_format = *o.input_view_format;
  if (o.result_format) pf.result_format = *o.result_format;
  if (o.result_view_format) pf.result_view_format = *o.result_view_format;
  if (o.convergence_view_format) pf.convergence_view_format = *o.convergence_view_format;
  if (o.frames) pf.processes = {*o.frames};
  if (pf.input_view_format.empty()) {
    std::fprintf(stderr, "pomnet pom: %s: no INPUT_VIEW_FORMAT (or --input-view-format)\n", o.pom_path.c_str());
    return 1;
  }
  const fs::path base = o.base_dir ? fs::path(*o.base_dir) : fs::path(o.pom_path).parent_path();

  pom::Params params;
  if (pf.prior) params.prior = *pf.prior;
  if (pf.sigma_image_density) params.sigma2 = *pf.sigma_image_density;
  if (pf.smoothing_coefficient) params.smoothing = *pf.smoothing_coefficient;
  if (pf.max_nb_solver_iterations) params.max_iterations = *pf.max_nb_solver_iterations;
  if (pf.error_max) params.tolerance = *pf.error_max;
  if (pf.nb_stable_error_for_convergence) params.stable_iterations = *pf.nb_stable_error_for_convergence;
  if (pf.proba_ignored) params.proba_ignored = *pf.proba_ignored;
  if (o.proba_ignored) params.proba_ignored = *o.proba_ignored;
  if (o.max_iterations) params.max_iterations = *o.max_iterations;

  pom::Geometry geometry;
  geometry.view_width = pf.view_width;
  geometry.view_height = pf.view_height;
  geometry.nb_cells = pf.nb_locations;
  geometry.rectangles = pf.rectangles;
  pom::SolverOptions so;
  so.kind = o.solver;
  so.threads = o.threads;
  so.allow_simd = o.simd;
  so.kernels = o.kernels;
  auto solver = pom::Solver::create(std::move(geometry), params, so);
  if (!solver) {
    std::fprintf(stderr, "pomnet pom: %s: %s\n", o.pom_path.c_str(), solver.error().c_str());
    return 1;
  }
  const pom::Geometry& g = (*solver)->geometry();
  const int nc = g.nb_cameras();
  std::vector<std::vector<float>> images(static_cast<std::size_t>(nc));
  std::vector<const float*> views(static_cast<std::size_t>(nc));
  std::vector<pom::View> solver_views(static_cast<std::size_t>(nc));
  pom::Solution sol;
  std::vector<double> off;
  int failures = 0;

  for (const PomProcess& proc : pf.processes) {
    for (int f = proc.first_frame; f < proc.first_frame + proc.nb_frames; ++f) {
      if (!o.quiet) std::cout << "Processing frame " << f << "\n";
      for (int c = 0; c < nc; ++c) {
        const std::string path = resolve(base, *format_pom_name(pf.input_view_format, c, f, 0));
        std::string why;
        if (read_view(path, g.view_width, g.view_height, images[static_cast<std::size_t>(c)], why)) {
          views[static_cast<std::size_t>(c)] = images[static_cast<std::size_t>(c)].data();
        } else {
          views[static_cast<std::size_t>(c)] = nullptr;
          std::fprintf(stderr, "pomnet pom: frame %d: view %s %s; camera %d missing for this frame\n", f,
                       path.c_str(), why.c_str(), c);
        }
      }
      for (int c = 0; c < nc; ++c) {
        solver_views[static_cast<std::size_t>(c)] = pom::View::from_values(views[static_cast<std::size_t>(c)]);
      }
      pom::Frame frame;
      frame.views = solver_views;
      std::optional<ConvergenceWriter> conv;
      if (!pf.convergence_view_format.empty()) conv.emplace(g, pf.convergence_view_format, base, f, views, o.quiet);
      if (Status s = (*solver)->solve(frame, sol, conv ? &*conv : nullptr); !s) {
        std::fprintf(stderr, "pomnet pom: frame %d: %s\n", f, s.message.c_str());
        return 1;
      }
      if (conv && !conv->ok) ++failures;
      if (!pf.result_view_format.empty()) {
        for (int c = 0; c < nc; ++c) {
          const std::string path = resolve(base, *format_pom_name(pf.result_view_format, c, f, 0));
          if (!o.quiet) std::cout << "Saving " << path << "\n";
          if (!write_png(path, stochastic_view(g, c, sol.occupancy, views[static_cast<std::size_t>(c)], off))) {
            ++failures;
          }
        }
      }
      if (!pf.result_format.empty()) {
        const std::string path = resolve(base, *format_pom_name(pf.result_format, 0, f, 0));
        std::ofstream out(path);
        if (!out) {
          std::fprintf(stderr, "pomnet pom: cannot open %s for writing\n", path.c_str());
          return 1;
        }
        if (!o.quiet) std::cout << "Saving " << path << "\n";
        for (int k = 0; k < g.nb_cells; ++k) out << k << " " << sol.occupancy[static_cast<std::size_t>(k)] << "\n";
        out.flush();
        if (!out) {
          std::fprintf(stderr, "pomnet pom: write error on %s\n", path.c_str());
          return 1;
        }
      }
    }
  }
  std::cout.flush();
  return failures ? 1 : 0;
}

}  // namespace pomnet::tools
