// Every kernel target this build and CPU can run (KernelTarget: avx512, avx2,
// sve, neon, scalar), forced one at a time, against the naive solver on
// random rooms: same iterations, occupancies within 1e-12. The rooms cover
// what the kernels branch on: own view sizes and valid-pixel masks (the
// sweep's Masked path), proba_ignored, per-cell priors and constant terms,
// missing cameras, grey-level views, wide views (many whole 8-column steps)
// and synthetic images that underflow (the Checked path).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "pomnet/pom/solver.hpp"

namespace pomnet::pom {
namespace {

std::unique_ptr<Solver> make(const Geometry& g, const Params& p, SolverKind kind, KernelTarget target) {
  SolverOptions o;
  o.kind = kind;
  o.kernels = target;
  auto s = Solver::create(g, p, o);
  EXPECT_TRUE(s.ok()) << s.error();
  return s ? std::move(s).value() : nullptr;
}

struct Room {
  Geometry geometry;
  Params params;
  std::vector<std::vector<float>> values;
  std::vector<View> views;
  std::vector<double> priors, term;
};

// A random room; `trial` picks the variations.
Room random_room(std::mt19937& rng, int trial, int min_size, int max_size) {
  Room room;
  Geometry& g = room.geometry;
  auto uniform = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  std::uniform_int_distribution<int> size(min_size, max_size);
  g.view_width = size(rng);
  g.view_height = size(rng);
  g.nb_cells = std::uniform_int_distribution<int>(1, 160)(rng);
  const int cameras = std::uniform_int_distribution<int>(1, 4)(rng);
  const bool own_views = trial % 2 == 1;
  g.rectangles.assign(static_cast<std::size_t>(cameras), {});
  if (own_views) g.camera_views.assign(static_cast<std::size_t>(cameras), CameraView{});
  room.values.resize(static_cast<std::size_t>(cameras));
  for (int c = 0; c < cameras; ++c) {
    if (own_views && c > 0) {
      CameraView& cv = g.camera_views[static_cast<std::size_t>(c)];
      cv.width = size(rng);
      cv.height = size(rng);
    }
    const int w = g.width(c), h = g.height(c);
    if (own_views && c != 1) {
      // A blank border like an undistorted view's corners, and holes.
      CameraView& cv = g.camera_views[static_cast<std::size_t>(c)];
      cv.valid.assign(static_cast<std::size_t>(w) * h, 1);
      const int border = std::uniform_int_distribution<int>(0, std::min(w, h) / 3)(rng);
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          const bool corner = std::min(x, w - 1 - x) + std::min(y, h - 1 - y) < border;
          if (corner || uniform(0, 1) < 0.03) cv.valid[static_cast<std::size_t>(y) * w + x] = 0;
        }
      }
    }
    auto& rects = g.rectangles[static_cast<std::size_t>(c)];
    for (int k = 0; k < g.nb_cells; ++k) {
      if (uniform(0, 1) < 0.15) {
        rects.push_back(PomRect::not_visible());
        continue;
      }
      std::uniform_int_distribution<int> x(0, w - 1), y(0, h - 1);
      const int x0 = x(rng), x1 = x(rng), y0 = y(rng), y1 = y(rng);
      rects.push_back(PomRect{std::min(x0, x1), std::min(y0, y1), std::max(x0, x1), std::max(y0, y1)});
    }
    // People on a few cells, noise, grey levels in some trials.
    auto& v = room.values[static_cast<std::size_t>(c)];
    v.assign(static_cast<std::size_t>(w) * h, 0.0f);
    for (int p = 0; p < 3; ++p) {
      const PomRect& r = rects[static_cast<std::size_t>(std::uniform_int_distribution<int>(0, g.nb_cells - 1)(rng))];
      if (!r.visible()) continue;
      for (int yy = r.ymin; yy <= r.ymax; ++yy) {
        for (int xx = r.xmin; xx <= r.xmax; ++xx) v[static_cast<std::size_t>(yy) * w + xx] = 1.0f;
      }
    }
    for (auto& px : v) {
      if (uniform(0, 1) < 0.02) px = 1 - px;
      if (trial % 3 == 2 && uniform(0, 1) < 0.1) px = 0.25f * static_cast<float>(rng() % 5);
    }
  }
  for (int c = 0; c < cameras; ++c) {
    room.views.push_back(trial % 5 == 4 && c == 0 ? View::missing()
                                                  : View::from_values(room.values[static_cast<std::size_t>(c)].data()));
  }
  room.params.proba_ignored = trial % 3 == 0 ? 0.99 : 1.0;
  if (trial % 4 == 1) {
    for (int k = 0; k < g.nb_cells; ++k) {
      room.priors.push_back(uniform(0.001, 0.2));
      room.term.push_back(uniform(-1, 2));
    }
  }
  return room;
}

class EveryKernelTarget : public ::testing::TestWithParam<KernelTarget> {};

// Solves rooms with the naive solver and the target's; returns the largest
// difference.
double compare_on_random_rooms(KernelTarget target, unsigned seed, int trials, int min_size, int max_size) {
  std::mt19937 rng(seed);
  double worst = 0;
  for (int trial = 0; trial < trials; ++trial) {
    const Room room = random_room(rng, trial, min_size, max_size);
    const Frame frame{room.views, room.priors, room.term};
    Solution naive, fast;
    EXPECT_TRUE(make(room.geometry, room.params, SolverKind::naive, target)->solve(frame, naive).ok());
    auto solver = make(room.geometry, room.params, SolverKind::fast, target);
    EXPECT_EQ(solver->kernel_target(), target);
    EXPECT_TRUE(solver->solve(frame, fast).ok());
    EXPECT_EQ(naive.iterations, fast.iterations) << kernel_target_name(target) << " trial " << trial;
    for (std::size_t k = 0; k < naive.occupancy.size(); ++k) {
      worst = std::max(worst, std::abs(naive.occupancy[k] - fast.occupancy[k]));
    }
  }
  return worst;
}

TEST_P(EveryKernelTarget, EqualsNaiveOnRandomRooms) {
  const double worst = compare_on_random_rooms(GetParam(), 1234, 24, 9, 90);
  EXPECT_LE(worst, 1e-12) << kernel_target_name(GetParam());
  std::printf("%s: max |q_naive - q| %.3g on 24 random rooms of 9..90 pixels a side\n", kernel_target_name(GetParam()),
              worst);
}

TEST_P(EveryKernelTarget, EqualsNaiveOnWideRandomRooms) {
  const double worst = compare_on_random_rooms(GetParam(), 77, 6, 150, 330);
  EXPECT_LE(worst, 1e-12) << kernel_target_name(GetParam());
  std::printf("%s: max |q_naive - q| %.3g on 6 random rooms of 150..330 pixels a side\n",
              kernel_target_name(GetParam()), worst);
}

// Deep stacks of nearly surely occupied cells: N underflows and must come
// back (the sweep's exact fallback), as in solver_test.
TEST_P(EveryKernelTarget, EqualsNaiveWhereTheSyntheticImageUnderflows) {
  Geometry g;
  g.view_width = 40;
  g.view_height = 30;
  g.nb_cells = 60;
  g.rectangles.assign(1, {});
  for (int k = 0; k < g.nb_cells; ++k) g.rectangles[0].push_back(PomRect{5 + k % 7, k % 5, 20 + k % 11, 10 + k % 13});
  std::vector<float> v(static_cast<std::size_t>(g.view_width) * g.view_height, 0.0f);
  for (int y = 0; y < 23; ++y) {
    for (int x = 5; x < 31; ++x) v[static_cast<std::size_t>(y) * g.view_width + x] = 1.0f;
  }
  // With a valid mask too: the Checked and Masked paths together.
  for (bool masked : {false, true}) {
    Geometry gm = g;
    if (masked) {
      gm.camera_views.assign(1, CameraView{});
      gm.camera_views[0].valid.assign(v.size(), 1);
      for (std::size_t i = 0; i < v.size(); i += 7) gm.camera_views[0].valid[i] = 0;
    }
    const View views[] = {View::from_values(v.data())};
    Params p;
    p.smoothing = 0.5;
    p.tolerance = 0;
    std::vector<double> term(static_cast<std::size_t>(g.nb_cells), 0.0);
    for (std::size_t k = 0; k < term.size(); k += 2) term[k] = 200;
    const Frame frame{views, {}, term};
    Solution naive, fast;
    ASSERT_TRUE(make(gm, p, SolverKind::naive, GetParam())->solve(frame, naive).ok());
    ASSERT_TRUE(make(gm, p, SolverKind::fast, GetParam())->solve(frame, fast).ok());
    EXPECT_EQ(naive.iterations, fast.iterations);
    for (std::size_t k = 0; k < naive.occupancy.size(); ++k) {
      EXPECT_NEAR(naive.occupancy[k], fast.occupancy[k], 1e-9) << "cell " << k << (masked ? ", masked" : "");
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Pom, EveryKernelTarget, ::testing::ValuesIn(available_kernel_targets()),
                         [](const auto& p) { return std::string(kernel_target_name(p.param)); });

TEST(KernelTarget, NamesParseBack) {
  for (KernelTarget t : {KernelTarget::automatic, KernelTarget::scalar, KernelTarget::avx2, KernelTarget::avx512,
                         KernelTarget::neon, KernelTarget::sve}) {
    auto parsed = parse_kernel_target(kernel_target_name(t));
    ASSERT_TRUE(parsed.ok()) << parsed.error();
    EXPECT_EQ(*parsed, t);
  }
  auto bad = parse_kernel_target("avx3");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().find("unknown kernels 'avx3'"), std::string::npos) << bad.error();
}

TEST(KernelTarget, AutomaticRunsTheBestAndScalarIsAlwaysThere) {
  const auto targets = available_kernel_targets();
  ASSERT_FALSE(targets.empty());
  EXPECT_EQ(targets.back(), KernelTarget::scalar);
  EXPECT_EQ(best_kernel_target(), targets.front());
  std::printf("kernel targets on this CPU: %s\n", available_kernel_target_names().c_str());
  Geometry g{8, 8, 1, {{PomRect{1, 1, 4, 6}}}, {}};
  auto solver = make(g, {}, SolverKind::fast, KernelTarget::automatic);
  EXPECT_EQ(solver->kernel_target(), targets.front());
  EXPECT_EQ(solver->uses_simd(), targets.front() != KernelTarget::scalar);
  // The older switch still means scalar.
  SolverOptions o;
  o.allow_simd = false;
  EXPECT_EQ(Solver::create(g, {}, o).value()->kernel_target(), KernelTarget::scalar);
}

TEST(KernelTarget, ATargetTheCpuOrBuildLacksIsRefused) {
  const auto targets = available_kernel_targets();
  for (KernelTarget t : {KernelTarget::avx2, KernelTarget::avx512, KernelTarget::neon, KernelTarget::sve}) {
    if (std::find(targets.begin(), targets.end(), t) != targets.end()) continue;
    SolverOptions o;
    o.kernels = t;
    auto s = Solver::create(Geometry{8, 8, 1, {{PomRect{1, 1, 4, 6}}}, {}}, {}, o);
    ASSERT_FALSE(s.ok()) << kernel_target_name(t);
    EXPECT_NE(s.error().find(std::string("kernels ") + kernel_target_name(t)), std::string::npos) << s.error();
  }
}

}  // namespace
}  // namespace pomnet::pom
