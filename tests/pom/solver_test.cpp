#include "pomnet/pom/solver.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>

// Counts heap allocations, to check that an iteration allocates nothing.
namespace {
std::atomic<long> g_allocations{0};
}
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace pomnet::pom {
namespace {

// A small synthetic room: cells on a grid nx x ny (cell k = iy * nx + ix,
// 1 m cells), pinhole cameras on the grid's sides looking across it.
// Camera 0 looks along +x from x = -4 (lateral coordinate y), camera 1 along +y
// from y = -4 (lateral coordinate x). A person is 0.5 m wide and 1.8 m tall,
// the camera 1 m above the floor.
struct Room {
  int w = 64, h = 48, nx = 5, ny = 5;
  Geometry geometry;
};

PomRect project(int w, int h, double lateral, double depth, double f) {
  const double u = w / 2.0 + f * lateral / depth;
  const double half = f * 0.25 / depth;
  const double v_foot = h / 2.0 + f * 1.0 / depth;
  const double v_head = h / 2.0 - f * 0.8 / depth;
  PomRect r{static_cast<int>(std::floor(u - half)), static_cast<int>(std::floor(v_head)),
            static_cast<int>(std::ceil(u + half)), static_cast<int>(std::ceil(v_foot))};
  r.xmin = std::max(r.xmin, 0);
  r.ymin = std::max(r.ymin, 0);
  r.xmax = std::min(r.xmax, w - 1);
  r.ymax = std::min(r.ymax, h - 1);
  return r.visible() ? r : PomRect::not_visible();
}

Room make_room(int cameras, int nx = 5, int ny = 5, int w = 64, int h = 48, double f = 40,
               double distance = 1.5) {
  Room room;
  room.w = w;
  room.h = h;
  room.nx = nx;
  room.ny = ny;
  room.geometry.view_width = room.w;
  room.geometry.view_height = room.h;
  room.geometry.nb_cells = room.nx * room.ny;
  room.geometry.rectangles.assign(static_cast<std::size_t>(cameras), {});
  for (int c = 0; c < cameras; ++c) {
    for (int iy = 0; iy < room.ny; ++iy) {
      for (int ix = 0; ix < room.nx; ++ix) {
        const double x = ix + 0.5 - room.nx / 2.0, y = iy + 0.5 - room.ny / 2.0;
        room.geometry.rectangles[static_cast<std::size_t>(c)].push_back(
            c == 0 ? project(room.w, room.h, y, x + distance + room.nx / 2.0, f)
                   : project(room.w, room.h, -x, y + distance + room.ny / 2.0, f));
      }
    }
  }
  return room;
}

// The view a set of people produce: the union of their rectangles.
std::vector<std::uint8_t> render(const Room& room, int camera, const std::vector<int>& people) {
  std::vector<std::uint8_t> v(static_cast<std::size_t>(room.w) * room.h, 0);
  for (int k : people) {
    const PomRect& r = room.geometry.rectangles[static_cast<std::size_t>(camera)][static_cast<std::size_t>(k)];
    for (int y = r.ymin; y <= r.ymax; ++y) {
      for (int x = r.xmin; x <= r.xmax; ++x) v[static_cast<std::size_t>(y) * room.w + x] = 1;
    }
  }
  return v;
}

std::unique_ptr<Solver> make(const Geometry& g, SolverKind kind, Params p = {}, int threads = 1,
                             bool simd = true) {
  auto s = Solver::create(g, p, SolverOptions{kind, threads, simd});
  EXPECT_TRUE(s.ok()) << s.error();
  return std::move(s).value();
}

std::vector<int> above_half(const Solution& s) {
  std::vector<int> out;
  for (std::size_t k = 0; k < s.occupancy.size(); ++k) {
    if (s.occupancy[k] > 0.5) out.push_back(static_cast<int>(k));
  }
  return out;
}

class BothSolvers : public ::testing::TestWithParam<SolverKind> {};

TEST_P(BothSolvers, OneCameraOnePerson) {
  const Room room = make_room(1);
  const int person = 2 * 5 + 1;  // ix 1, iy 2
  const auto v = render(room, 0, {person});
  const View views[] = {View::from_mask(v.data())};
  auto solver = make(room.geometry, GetParam());
  Solution s;
  ASSERT_TRUE(solver->solve(Frame{views, {}, {}}, s).ok());
  EXPECT_TRUE(s.converged);
  EXPECT_GT(s.iterations, 5);
  EXPECT_LT(s.iterations, 100);
  EXPECT_EQ(above_half(s), std::vector<int>{person});
  EXPECT_GT(s.occupancy[static_cast<std::size_t>(person)], 0.99);
}

TEST_P(BothSolvers, TwoPeopleOccludingEachOther) {
  // Both on the line iy = 2: in camera 0 the nearer hides the farther one
  // (its rectangle contains the other's); camera 1 sees them apart.
  const Room room = make_room(2);
  const int near = 2 * 5 + 0, far = 2 * 5 + 3;
  const PomRect& rn = room.geometry.rectangles[0][near];
  const PomRect& rf = room.geometry.rectangles[0][far];
  ASSERT_TRUE(rn.xmin <= rf.xmin && rn.xmax >= rf.xmax && rn.ymin <= rf.ymin && rn.ymax >= rf.ymax);
  const auto v0 = render(room, 0, {near, far});
  const auto v1 = render(room, 1, {near, far});
  const View views[] = {View::from_mask(v0.data()), View::from_mask(v1.data())};
  auto solver = make(room.geometry, GetParam());
  Solution s;
  ASSERT_TRUE(solver->solve(Frame{views, {}, {}}, s).ok());
  EXPECT_EQ(above_half(s), (std::vector<int>{near, far}));

  // Camera 0 alone cannot see the hidden one.
  const View only0[] = {View::from_mask(v0.data()), View::missing()};
  ASSERT_TRUE(solver->solve(Frame{only0, {}, {}}, s).ok());
  EXPECT_EQ(above_half(s), std::vector<int>{near});
}

TEST_P(BothSolvers, MissingCameraIsLeftOut) {
  const Room room = make_room(2);
  const auto v0 = render(room, 0, {7, 18});
  const View with_missing[] = {View::from_mask(v0.data()), View::missing()};
  auto solver = make(room.geometry, GetParam());
  Solution s;
  ASSERT_TRUE(solver->solve(Frame{with_missing, {}, {}}, s).ok());
  // Same as a room that only has camera 0.
  Geometry g0 = room.geometry;
  g0.rectangles.resize(1);
  auto solver0 = make(g0, GetParam());
  const View one[] = {View::from_mask(v0.data())};
  Solution s0;
  ASSERT_TRUE(solver0->solve(Frame{one, {}, {}}, s0).ok());
  EXPECT_EQ(s.iterations, s0.iterations);
  for (std::size_t k = 0; k < s.occupancy.size(); ++k) EXPECT_EQ(s.occupancy[k], s0.occupancy[k]) << k;

  // No camera at all: the prior stays.
  const View none[] = {View::missing(), View::missing()};
  ASSERT_TRUE(solver->solve(Frame{none, {}, {}}, s).ok());
  for (double q : s.occupancy) EXPECT_NEAR(q, 0.01, 1e-12);

  // The number of views must match the cameras.
  EXPECT_FALSE(solver->solve(Frame{one, {}, {}}, s).ok());
}

TEST_P(BothSolvers, LargeConstantTermSaturatesTheMap) {
  // The seed's warning (section III): a constant term much larger than the
  // cameras' terms makes its cells peak at once, saturates the synthetic
  // images, and the convergence ends in its first steps, whatever the images
  // say. A noisy, ambiguous room (10 % of the pixels flipped) that the cameras
  // alone resolve only slowly; then a strong "tag" on every third cell.
  const Room room = make_room(2, 10, 10, 80, 60, 50, 3);
  std::mt19937 rng(7);
  std::vector<std::vector<std::uint8_t>> v;
  for (int c = 0; c < 2; ++c) {
    v.push_back(render(room, c, {23, 27, 56, 72}));
    for (auto& px : v.back()) {
      if (std::uniform_real_distribution<double>(0, 1)(rng) < 0.1) px ^= 1;
    }
  }
  const View views[] = {View::from_mask(v[0].data()), View::from_mask(v[1].data())};
  auto solver = make(room.geometry, GetParam());
  Solution plain, saturated, nudged;
  ASSERT_TRUE(solver->solve(Frame{views, {}, {}}, plain).ok());
  std::vector<double> big(100, 0.0), small(100, 0.0);
  for (int k = 0; k < 100; k += 3) {
    big[static_cast<std::size_t>(k)] = 20;      // far above the cameras' early terms
    small[static_cast<std::size_t>(k)] = 0.05;  // well below them
  }
  ASSERT_TRUE(solver->solve(Frame{views, {}, big}, saturated).ok());
  ASSERT_TRUE(solver->solve(Frame{views, {}, small}, nudged).ok());
  EXPECT_GE(plain.iterations, 80);
  EXPECT_LE(saturated.iterations * 2, plain.iterations)
      << "plain " << plain.iterations << " iterations, saturated " << saturated.iterations;
  for (int k = 0; k < 100; k += 3) EXPECT_GT(saturated.occupancy[static_cast<std::size_t>(k)], 0.99) << k;
  // A small term leaves the cameras in charge: the same people come out.
  EXPECT_EQ(above_half(nudged), above_half(plain));
}

TEST_P(BothSolvers, ReportsEachIterationWithoutAllocating) {
  const Room room = make_room(2);
  const auto v0 = render(room, 0, {6, 18});
  const auto v1 = render(room, 1, {6, 18});
  const View views[] = {View::from_mask(v0.data()), View::from_mask(v1.data())};
  for (int threads : {1, 2}) {
    auto solver = make(room.geometry, GetParam(), {}, threads);
    struct Recorder : IterationObserver {
      std::vector<long> allocations;
      std::vector<double> changes;
      void on_iteration(const IterationInfo& info) override {
        allocations.push_back(g_allocations.load());
        EXPECT_EQ(info.iteration, static_cast<int>(changes.size()));
        EXPECT_EQ(info.absence.size(), 25u);
        EXPECT_EQ(info.camera_log_ratio.size(), 2u);
        changes.push_back(info.max_change);
      }
    } rec;
    rec.allocations.reserve(200);
    rec.changes.reserve(200);
    Solution s;
    ASSERT_TRUE(solver->solve(Frame{views, {}, {}}, s).ok());  // first frame sizes the buffers
    rec.allocations.clear();
    rec.changes.clear();
    ASSERT_TRUE(solver->solve(Frame{views, {}, {}}, s, &rec).ok());
    ASSERT_EQ(static_cast<int>(rec.changes.size()), s.iterations);
    for (std::size_t i = 1; i < rec.allocations.size(); ++i) {
      EXPECT_EQ(rec.allocations[i], rec.allocations[0]) << "allocation in iteration " << i;
    }
    // The last stable_iterations changes are under the tolerance.
    for (int i = s.iterations - 5; i < s.iterations; ++i) EXPECT_LT(rec.changes[static_cast<std::size_t>(i)], 1e-4);
  }
}

// A cell a camera does not see gets no log ratio from it: exactly 0, in
// every iteration, whichever kernels run.
TEST_P(BothSolvers, CellOutOfViewGetsNoRatioFromThatCamera) {
  Room room = make_room(2);
  const std::vector<int> hidden = {0, 7, 24};
  for (int k : hidden) room.geometry.rectangles[0][static_cast<std::size_t>(k)] = PomRect::not_visible();
  const auto v0 = render(room, 0, {6, 18});
  const auto v1 = render(room, 1, {6, 18});
  const View views[] = {View::from_mask(v0.data()), View::from_mask(v1.data())};
  for (bool simd : {true, false}) {
    auto solver = make(room.geometry, GetParam(), {}, 1, simd);
    struct Recorder : IterationObserver {
      std::vector<int> hidden;
      int iterations = 0;
      void on_iteration(const IterationInfo& info) override {
        ++iterations;
        for (int k : hidden) {
          EXPECT_EQ(info.camera_log_ratio[0][static_cast<std::size_t>(k)], 0.0)
              << "cell " << k << ", iteration " << info.iteration;
        }
        // The cells it sees do get one.
        EXPECT_NE(info.camera_log_ratio[0][6], 0.0);
      }
    } rec;
    rec.hidden = hidden;
    Solution s;
    ASSERT_TRUE(solver->solve(Frame{views, {}, {}}, s, &rec).ok());
    EXPECT_EQ(rec.iterations, s.iterations);
  }
}

INSTANTIATE_TEST_SUITE_P(Pom, BothSolvers, ::testing::Values(SolverKind::naive, SolverKind::fast),
                         [](const auto& p) { return std::string(solver_kind_name(p.param)); });

TEST(Solver, NaiveEqualsFastOnRandomRooms) {
  std::mt19937 rng(1234);
  double worst_simd = 0, worst_scalar = 0;
  for (int trial = 0; trial < 12; ++trial) {
    std::uniform_int_distribution<int> size(9, 90);
    Geometry g;
    g.view_width = size(rng);
    g.view_height = size(rng);
    g.nb_cells = std::uniform_int_distribution<int>(1, 120)(rng);
    const int cameras = std::uniform_int_distribution<int>(1, 4)(rng);
    g.rectangles.assign(static_cast<std::size_t>(cameras), {});
    for (auto& cam : g.rectangles) {
      for (int k = 0; k < g.nb_cells; ++k) {
        if (std::uniform_real_distribution<double>(0, 1)(rng) < 0.15) {
          cam.push_back(PomRect::not_visible());
          continue;
        }
        std::uniform_int_distribution<int> x(0, g.view_width - 1), y(0, g.view_height - 1);
        int x0 = x(rng), x1 = x(rng), y0 = y(rng), y1 = y(rng);
        cam.push_back(PomRect{std::min(x0, x1), std::min(y0, y1), std::max(x0, x1), std::max(y0, y1)});
      }
    }
    // Views: people on a few cells plus noise; grey levels in half the trials.
    std::vector<std::vector<float>> values(static_cast<std::size_t>(cameras));
    std::vector<View> views;
    for (int c = 0; c < cameras; ++c) {
      auto& v = values[static_cast<std::size_t>(c)];
      v.assign(static_cast<std::size_t>(g.view_width) * g.view_height, 0.0f);
      for (int p = 0; p < 3; ++p) {
        const PomRect& r = g.rectangles[static_cast<std::size_t>(c)][static_cast<std::size_t>(
            std::uniform_int_distribution<int>(0, g.nb_cells - 1)(rng))];
        for (int yy = r.ymin; yy <= r.ymax; ++yy) {
          for (int xx = r.xmin; xx <= r.xmax; ++xx) v[static_cast<std::size_t>(yy) * g.view_width + xx] = 1.0f;
        }
      }
      for (auto& px : v) {
        if (std::uniform_real_distribution<double>(0, 1)(rng) < 0.02) px = 1 - px;
        if (trial % 2 && std::uniform_real_distribution<double>(0, 1)(rng) < 0.1) px = 0.25f * static_cast<float>(rng() % 5);
      }
      views.push_back(trial % 5 == 4 && c == 0 ? View::missing() : View::from_values(v.data()));
    }
    Params p;
    p.proba_ignored = trial % 3 == 0 ? 0.99 : 1.0;
    std::vector<double> priors, term;
    if (trial % 4 == 1) {
      for (int k = 0; k < g.nb_cells; ++k) {
        priors.push_back(std::uniform_real_distribution<double>(0.001, 0.2)(rng));
        term.push_back(std::uniform_real_distribution<double>(-1, 2)(rng));
      }
    }
    const Frame frame{views, priors, term};
    Solution naive, fast, scalar, threaded;
    ASSERT_TRUE(make(g, SolverKind::naive, p)->solve(frame, naive).ok());
    ASSERT_TRUE(make(g, SolverKind::fast, p)->solve(frame, fast).ok());
    ASSERT_TRUE(make(g, SolverKind::fast, p, 1, false)->solve(frame, scalar).ok());
    ASSERT_TRUE(make(g, SolverKind::fast, p, 3)->solve(frame, threaded).ok());
    ASSERT_EQ(naive.occupancy.size(), static_cast<std::size_t>(g.nb_cells));
    EXPECT_EQ(naive.iterations, scalar.iterations) << "trial " << trial;
    for (int k = 0; k < g.nb_cells; ++k) {
      const auto i = static_cast<std::size_t>(k);
      worst_simd = std::max(worst_simd, std::abs(naive.occupancy[i] - fast.occupancy[i]));
      worst_scalar = std::max(worst_scalar, std::abs(naive.occupancy[i] - scalar.occupancy[i]));
      EXPECT_EQ(fast.occupancy[i], threaded.occupancy[i]) << "threads change the answer, trial " << trial;
    }
  }
  EXPECT_LT(worst_scalar, 1e-9);
  EXPECT_LT(worst_simd, 1e-9);  // double precision throughout (polynomial exp and log)
  std::printf("naive vs fast: max |dq| %.3g (vector kernels), %.3g (scalar kernels)\n", worst_simd, worst_scalar);
}

// Deep stacks of nearly surely occupied cells: the synthetic image's log goes
// far below what a double's exp can hold (N underflows to 0), and must come
// back when the stack ends. The fast solver multiplies N by each row's change
// and recomputes exp(col) there; both solvers must still agree.
TEST(Solver, NaiveEqualsFastWhereTheSyntheticImageUnderflows) {
  Geometry g;
  g.view_width = 40;
  g.view_height = 30;
  g.nb_cells = 60;
  g.rectangles.assign(1, {});
  for (int k = 0; k < g.nb_cells; ++k) {
    // Staggered columns of a lit block, so rectangles open and close on many rows.
    g.rectangles[0].push_back(PomRect{5 + k % 7, k % 5, 20 + k % 11, 10 + k % 13});
  }
  std::vector<float> v(static_cast<std::size_t>(g.view_width) * g.view_height, 0.0f);
  for (int y = 0; y < 23; ++y) {
    for (int x = 5; x < 31; ++x) v[static_cast<std::size_t>(y) * g.view_width + x] = 1.0f;
  }
  const View views[] = {View::from_values(v.data())};
  Params p;
  p.smoothing = 0.5;   // a_k of a surely present cell halves each iteration ...
  p.tolerance = 0;     // ... for all 100 iterations: about 1e-30
  std::vector<double> term(static_cast<std::size_t>(g.nb_cells), 0.0);
  for (std::size_t k = 0; k < term.size(); k += 2) term[k] = 200;  // strong evidence of presence
  const Frame frame{views, {}, term};
  Solution naive, fast, scalar;
  ASSERT_TRUE(make(g, SolverKind::naive, p)->solve(frame, naive).ok());
  ASSERT_TRUE(make(g, SolverKind::fast, p)->solve(frame, fast).ok());
  ASSERT_TRUE(make(g, SolverKind::fast, p, 1, false)->solve(frame, scalar).ok());
  // The stacks are deep: sum of log a over a pixel well below -600.
  double deepest = 0;
  for (int y = 0; y < g.view_height; ++y) {
    for (int x = 0; x < g.view_width; ++x) {
      double sum = 0;
      for (int k = 0; k < g.nb_cells; ++k) {
        const PomRect& r = g.rectangles[0][static_cast<std::size_t>(k)];
        if (x >= r.xmin && x <= r.xmax && y >= r.ymin && y <= r.ymax) {
          sum += std::log(1 - naive.occupancy[static_cast<std::size_t>(k)]);
        }
      }
      deepest = std::min(deepest, sum);
    }
  }
  EXPECT_LT(deepest, -600);
  EXPECT_EQ(naive.iterations, fast.iterations);
  for (int k = 0; k < g.nb_cells; ++k) {
    const auto i = static_cast<std::size_t>(k);
    EXPECT_NEAR(naive.occupancy[i], fast.occupancy[i], 1e-9) << "cell " << k;
    EXPECT_NEAR(naive.occupancy[i], scalar.occupancy[i], 1e-9) << "cell " << k;
  }
}

TEST(Solver, RejectsBadInput) {
  const Room room = make_room(1);
  Geometry g = room.geometry;
  g.rectangles[0][3] = PomRect{0, 0, room.w, 5};
  auto bad = Solver::create(g, {});
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error(), "pom solver: camera 0 cell 3: rectangle outside the 64x48 view");
  Params p;
  p.prior = 0;
  EXPECT_FALSE(Solver::create(room.geometry, p).ok());
  auto solver = make(room.geometry, SolverKind::fast);
  std::vector<std::uint8_t> v(static_cast<std::size_t>(room.w) * room.h, 0);
  v[5 * room.w + 7] = 3;
  const View views[] = {View::from_mask(v.data())};
  Solution s;
  const Status st = solver->solve(Frame{views, {}, {}}, s);
  EXPECT_EQ(st.message, "pom solver: view of camera 0 has value 3.000000 at pixel (7, 5); view values are in [0, 1]");
  v[5 * room.w + 7] = 0;
  // Grey-level views: a NaN (or anything outside [0, 1]) is named with its pixel.
  std::vector<float> grey(v.size(), 0.5f);
  grey[2 * room.w + 4] = std::nanf("");
  const View grey_views[] = {View::from_values(grey.data())};
  EXPECT_EQ(solver->solve(Frame{grey_views, {}, {}}, s).message,
            "pom solver: view of camera 0 has value nan at pixel (4, 2); view values are in [0, 1]");
  const std::vector<double> nan_term(25, std::nan(""));
  EXPECT_FALSE(solver->solve(Frame{views, {}, nan_term}, s).ok());
  const std::vector<double> short_priors(3, 0.1);
  EXPECT_FALSE(solver->solve(Frame{views, short_priors, {}}, s).ok());
}

}  // namespace
}  // namespace pomnet::pom
