// bench_eval: how long `pomnet eval` takes on the seed's amount of data.
// Writes 9,000 frames of 3 people (a ground truth, a POM-like detections file
// with noise, duplicates, phantoms and misses, a UWB log at 8 readings/s per
// tag) to a temporary directory, then times reading + scoring each.
// Usage: bench_eval [frames] (default 9000).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>

#include "pomnet/metrics/csv.hpp"
#include "pomnet/metrics/metrics.hpp"
#include "pomnet/options/options.hpp"
#include "pomnet/metrics/report.hpp"

using namespace pomnet;
using namespace pomnet::metrics;

int main(int argc, char** argv) {
  long frames = 9000;
  CLI::App app{"Times pomnet eval's metrics on a generated truth and detections.", "bench_eval"};
  options::setup(app, "[FRAMES]");
  app.add_option("frames", frames, "frames of the generated truth")->option_text("FRAMES")->check(options::whole(1, 100000000));
  if (const auto code = options::parse(app, argc, argv)) return *code;
  const auto dir = std::filesystem::temp_directory_path() / "pomnet_bench_eval";
  std::filesystem::create_directories(dir);
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, 0.15);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  {
    std::ofstream gt(dir / "truth.csv"), det(dir / "det.csv"), uwb(dir / "uwb.csv");
    gt << kTruthHeader << '\n';
    det << kDetectionsHeader << '\n';
    uwb << kUwbHeader << '\n';
    for (long f = 0; f < frames; ++f) {
      const TimeNs t = f * 40'000'000;
      for (int p = 0; p < 3; ++p) {
        const double a = 0.01 * static_cast<double>(f) + 2.1 * p;
        const Point2 pos{3.5 + 2.0 * std::cos(a), 3.4 + 2.0 * std::sin(a)};
        write_truth_row(gt, f, t, TruthPoint{"p" + std::to_string(p), std::to_string(100 + p), pos});
        const double r = u(rng);
        if (r > 0.08) write_detection_row(det, Detection{f, t, {pos.x + noise(rng), pos.y + noise(rng)}, 0.9, ""});
        if (r > 0.97) write_detection_row(det, Detection{f, t, {pos.x + 0.3, pos.y}, 0.7, ""});
        if (f % 3 == p) {
          write_uwb_row(uwb, UwbSample{std::to_string(100 + p), t + 5'000'000, pos.x + noise(rng),
                                       pos.y + noise(rng), 1.2, 0.15});
        }
      }
      if (u(rng) > 0.98) write_detection_row(det, Detection{f, t, {6.5, 0.5}, 0.6, ""});
    }
  }
  using Clock = std::chrono::steady_clock;
  auto seconds = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
  };
  const auto t0 = Clock::now();
  auto gt = read_truth_file((dir / "truth.csv").string());
  auto det = read_detections_file((dir / "det.csv").string());
  auto uwb = read_uwb_file((dir / "uwb.csv").string());
  if (!gt || !det || !uwb) {
    std::fprintf(stderr, "bench_eval: cannot read the generated files\n");
    return 1;
  }
  const auto t1 = Clock::now();
  auto pom = evaluate_detections(*gt, *det, EvalOptions{});
  const auto t2 = Clock::now();
  auto radio = evaluate_uwb(*gt, *uwb, EvalOptions{});
  const auto t3 = Clock::now();
  if (!pom || !radio) return 1;
  pom->label = "POM-like";
  radio->label = "UWB-like";
  const std::string table = format_table({*radio, *pom});
  const std::string svg = cdf_svg({*radio, *pom}, 1.0);
  const auto t4 = Clock::now();
  std::printf("bench_eval: %ld frames, %zu truth points, %zu detections, %zu UWB readings\n", frames,
              gt->point_count(), det->size(), uwb->size());
  std::printf("  parse 3 CSV files   %8.3f s\n", seconds(t0, t1));
  std::printf("  score detections    %8.3f s  (seed rules + CLEAR at 0.5 and 1 m)\n", seconds(t1, t2));
  std::printf("  score UWB log       %8.3f s\n", seconds(t2, t3));
  std::printf("  table + SVG         %8.3f s  (%zu bytes of SVG)\n", seconds(t3, t4), svg.size());
  std::printf("  total               %8.3f s\n", seconds(t0, t4));
  std::fputs(table.c_str(), stdout);
  std::filesystem::remove_all(dir);
  return 0;
}
