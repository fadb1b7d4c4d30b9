// bench_track: the online tracker's CPU time per frame set.
// Simulates people walking to random waypoints in a room (10 people in
// 10 x 10 m, 30 in 17 x 17 m: the same density), 25 sets/s for 60 s, with
// POM-like detections (noise 0.1 m, 10 % missed, people closer than 0.4 m
// merged into one blob, 0.5 phantoms/s) and one UWB tag per person (10 Hz,
// sigma 0.15 m, 5 % readings 1 m off, 2 s dropouts). Times each
// Tracker::update with the thread's CPU clock (the machine may be shared)
// and prints median, p99 and max in µs, against the 1 ms target for 10
// people, and the run's CLEAR MOT / IDF1 / tag-id accuracy (pomnet::metrics).
// Then the offline KSP on 10 s of 40 x 40 occupancy maps (0.25 m cells) of
// 5 walkers: wall time, nodes kept, trajectories found.
// Usage: bench_track [seconds] [--write DIR] (each run's truth_<people>.csv
// and tracks_<people>.csv go to DIR, for `pomnet eval --kind tracks`).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "pomnet/options/options.hpp"
#include "pomnet/clock.hpp"
#include "pomnet/metrics/csv.hpp"
#include "pomnet/metrics/tracking.hpp"
#include "pomnet/track/ksp.hpp"
#include "pomnet/track/tracker.hpp"

using namespace pomnet;

namespace {

struct Person {
  double x, y, tx, ty, speed;
  double dropout_until = -1;
};

struct Run {
  std::vector<double> us;  // CPU per update
  metrics::GroundTruth truth;
  std::vector<metrics::TrackPoint> tracks;
};

Run simulate(int people, double room, int sets, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> n(0.0, 1.0);
  auto rand_in = [&](double lo, double hi) { return lo + (hi - lo) * u(rng); };
  std::vector<Person> ps;
  for (int i = 0; i < people; ++i) {
    ps.push_back({rand_in(0.5, room - 0.5), rand_in(0.5, room - 0.5), rand_in(0.5, room - 0.5),
                  rand_in(0.5, room - 0.5), rand_in(0.8, 1.4)});
  }
  track::Tracker tracker;
  Run run;
  const double dt = 0.04;
  std::vector<track::Observation> obs;
  std::vector<track::TagObservation> readings;
  for (int k = 0; k < sets; ++k) {
    const double t = k * dt;
    const TimeNs t_ns = static_cast<TimeNs>(k) * 40'000'000;
    for (auto& p : ps) {
      const double dx = p.tx - p.x, dy = p.ty - p.y, d = std::hypot(dx, dy);
      if (d < 0.2) {
        p.tx = rand_in(0.5, room - 0.5);
        p.ty = rand_in(0.5, room - 0.5);
        p.speed = rand_in(0.8, 1.4);
      } else {
        p.x += p.speed * dt * dx / d;
        p.y += p.speed * dt * dy / d;
      }
    }
    // Detections: blobs of people closer than 0.4 m are one detection.
    obs.clear();
    std::vector<int> blob(people, -1);
    for (int i = 0; i < people; ++i) {
      if (blob[i] >= 0) continue;
      blob[i] = i;
      double sx = ps[i].x, sy = ps[i].y;
      int count = 1;
      for (int j = i + 1; j < people; ++j) {
        if (blob[j] < 0 && std::hypot(ps[i].x - ps[j].x, ps[i].y - ps[j].y) < 0.4) {
          blob[j] = i;
          sx += ps[j].x;
          sy += ps[j].y;
          ++count;
        }
      }
      if (u(rng) < 0.10) continue;
      obs.push_back({sx / count + 0.1 * n(rng), sy / count + 0.1 * n(rng),
                     std::min(1.0, 0.7 + 0.3 * u(rng)) * count});
    }
    if (u(rng) < 0.5 * dt) obs.push_back({rand_in(0, room), rand_in(0, room), 0.6});
    // Tags: 10 Hz each, phases spread; 2 s dropouts now and then.
    readings.clear();
    for (int i = 0; i < people; ++i) {
      auto& p = ps[i];
      if (p.dropout_until < t && u(rng) < 0.02 * dt) p.dropout_until = t + 2.0;
      if (t < p.dropout_until) continue;
      if ((k + i) % 5 != 0 && (k + i) % 5 != 2) continue;
      const bool wild = u(rng) < 0.05;
      readings.push_back({"tag" + std::to_string(i), p.x + 0.15 * n(rng) + (wild ? 1.0 : 0.0),
                          p.y + 0.15 * n(rng), 0.15, t_ns - 10'000'000});
    }
    const TimeNs c0 = thread_cpu_ns();
    const auto& tracks = tracker.update(t_ns, obs, readings);
    const TimeNs c1 = thread_cpu_ns();
    if (k >= 25) run.us.push_back(static_cast<double>(c1 - c0) * 1e-3);
    // For the scores.
    metrics::TruthFrame f{k, t_ns, {}};
    for (int i = 0; i < people; ++i) {
      f.points.push_back({"p" + std::to_string(i), "tag" + std::to_string(i), {ps[i].x, ps[i].y}});
    }
    run.truth.frames.push_back(std::move(f));
    for (const auto& tr : tracks) {
      const auto state =
          tr.state == track::TrackState::tentative ? metrics::TrackPointState::Tentative
          : tr.state == track::TrackState::lost    ? metrics::TrackPointState::Lost
                                                   : metrics::TrackPointState::Confirmed;
      run.tracks.push_back({k, t_ns, std::to_string(tr.id), {tr.x, tr.y}, tr.tag, state});
    }
  }
  return run;
}

void write_run(const Run& run, const std::string& dir, int people) {
  std::filesystem::create_directories(dir);
  const auto base = std::filesystem::path(dir);
  std::ofstream gt(base / ("truth_" + std::to_string(people) + ".csv"));
  std::ofstream tr(base / ("tracks_" + std::to_string(people) + ".csv"));
  gt << metrics::kTruthHeader << '\n';
  for (const auto& f : run.truth.frames) {
    for (const auto& p : f.points) metrics::write_truth_row(gt, f.frame, f.time_ns, p);
  }
  tr << metrics::kTracksHeader << '\n';
  for (const auto& t : run.tracks) metrics::write_track_row(tr, t);
  std::printf("  wrote %s and %s\n", (base / ("truth_" + std::to_string(people) + ".csv")).c_str(),
              (base / ("tracks_" + std::to_string(people) + ".csv")).c_str());
}

// 5 people on a 40 x 40 grid for `frames` frames: each a 3 x 3 blob of P.
void bench_ksp(int frames) {
  track::OccupancyMaps maps;
  maps.cells_x = 40;
  maps.cells_y = 40;
  maps.probability.assign(static_cast<std::size_t>(frames) * 1600, 0.0);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 5; ++i) {
    // Walkers bouncing inside the room (cells 3..36), ~1 m/s.
    double x = 5 + 6.0 * i, y = 4 + 7.0 * i, vx = (0.12 + 0.02 * i) * (i % 2 ? 1 : -1), vy = 0.1;
    for (int t = 0; t < frames; ++t) {
      x += vx;
      y += vy;
      if (x < 3 || x > 36) vx = -vx;
      if (y < 3 || y > 36) vy = -vy;
      if (u(rng) < 0.05) continue;  // a missed frame
      const int cx = static_cast<int>(x), cy = static_cast<int>(y);
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int ix = cx + dx, iy = cy + dy;
          if (ix < 0 || ix >= 40 || iy < 0 || iy >= 40) continue;
          auto& p = maps.probability[static_cast<std::size_t>(t) * 1600 + iy * 40 + ix];
          p = std::max(p, dx == 0 && dy == 0 ? 0.9 : 0.2);
        }
      }
    }
  }
  const auto nb = track::square_neighbourhood(1);
  const TimeNs c0 = thread_cpu_ns();
  auto r = track::k_shortest_paths(maps, nb);
  const TimeNs c1 = thread_cpu_ns();
  if (!r) {
    std::printf("ksp: %s\n", r.error().c_str());
    return;
  }
  std::printf(
      "ksp: %d frames of 40 x 40 cells, 5 people: %.1f ms CPU, %zu nodes kept of %d, %zu edges, "
      "%zu trajectories\n",
      frames, static_cast<double>(c1 - c0) * 1e-6, r->nodes, frames * 1600, r->edges,
      r->trajectories.size());
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1;
  return v[std::min(k, v.size() - 1)];
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 60;
  std::string write_dir;
  {
    CLI::App app{"Times the online tracker per set on simulated walkers (10 and 30 people).", "bench_track"};
    options::setup(app, "[SECONDS] [--write DIR]");
    options::add_seconds(app, "seconds", seconds, "seconds of walking (25 sets/s; at least 50 sets)", 0, 1e6)
        ->option_text("SECONDS");
    app.add_option("--write", write_dir, "also write the truth and tracks CSVs there (default: not)")
        ->option_text("DIR");
    if (const auto code = options::parse(app, argc, argv)) return *code;
  }
  const int sets = std::max(50, static_cast<int>(seconds * 25));
  std::printf("bench_track: %d sets (25/s), CPU time per Tracker::update (thread clock)\n", sets);
  std::printf("%7s %7s %10s %8s %8s %8s  %9s %9s %5s %9s %9s\n", "people", "room_m", "median_us",
              "p99_us", "max_us", "mean_us", "MOTA@0.5", "IDF1@0.5", "IDSW", "tag_acc", "tag_cov");
  bool target_met = true;
  for (const auto& [people, room] : {std::pair{10, 10.0}, std::pair{30, 17.3}}) {
    Run run = simulate(people, room, sets, 42);
    double mean = 0;
    for (double v : run.us) mean += v;
    mean /= static_cast<double>(run.us.size());
    const double med = quantile(run.us, 0.5), p99 = quantile(run.us, 0.99),
                 mx = quantile(run.us, 1.0);
    metrics::TrackEvalOptions options;
    options.radii_m = {0.5};
    auto ev = metrics::evaluate_tracks(run.truth, run.tracks, options);
    if (!ev) {
      std::fprintf(stderr, "bench_track: %s\n", ev.error().c_str());
      return 1;
    }
    const auto& s = ev->scores[0];
    std::printf("%7d %7.1f %10.1f %8.1f %8.1f %8.1f  %8.1f%% %8.1f%% %5ld %8.1f%% %8.1f%%\n",
                people, room, med, p99, mx, mean, 100 * s.mota, 100 * s.idf1, s.id_switches,
                100 * s.tag_accuracy, 100 * s.tag_coverage);
    if (people == 10 && p99 > 1000) target_met = false;
    if (!write_dir.empty()) write_run(run, write_dir, people);
  }
  std::printf("target <= 1000 us per set for 10 people (p99): %s\n",
              target_met ? "met" : "NOT met");
  bench_ksp(250);
  return target_met ? 0 : 1;
}
