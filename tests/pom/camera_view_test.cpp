// Cameras with their own view size and valid-pixel region (CameraView):
// the fast solver's kernels against the naive solver, and the meaning of an
// invalid pixel (no evidence either way) against independent formulations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "pomnet/pom/solver.hpp"

namespace pomnet::pom {
namespace {

std::unique_ptr<Solver> make(const Geometry& g, SolverKind kind, bool simd = true) {
  auto s = Solver::create(g, Params{}, SolverOptions{kind, 1, simd});
  EXPECT_TRUE(s.ok()) << s.error();
  return s ? std::move(s).value() : nullptr;
}

double max_difference(const Solution& a, const Solution& b) {
  double worst = 0;
  for (std::size_t k = 0; k < a.occupancy.size(); ++k)
    worst = std::max(worst, std::abs(a.occupancy[k] - b.occupancy[k]));
  return worst;
}

// A random room whose cameras each have their own size and, for some, a
// valid mask (a blank border like an undistorted view's, plus holes).
struct RandomRoom {
  Geometry geometry;
  std::vector<std::vector<float>> values;
  std::vector<View> views;
};

RandomRoom random_room(std::mt19937& rng, bool masks) {
  RandomRoom room;
  Geometry& g = room.geometry;
  std::uniform_int_distribution<int> size(9, 90);
  g.view_width = 50;
  g.view_height = 40;
  g.nb_cells = std::uniform_int_distribution<int>(1, 120)(rng);
  const int cameras = std::uniform_int_distribution<int>(1, 4)(rng);
  g.rectangles = std::vector<std::vector<PomRect>>(static_cast<std::size_t>(cameras));
  g.camera_views.assign(static_cast<std::size_t>(cameras), CameraView{});
  room.values.resize(static_cast<std::size_t>(cameras));
  for (int c = 0; c < cameras; ++c) {
    CameraView& cv = g.camera_views[static_cast<std::size_t>(c)];
    // Camera 0 keeps the room's size (CameraView width 0).
    if (c > 0) {
      cv.width = size(rng);
      cv.height = size(rng);
    }
    const int w = g.width(c), h = g.height(c);
    if (masks && c != 1) {
      cv.valid.assign(static_cast<std::size_t>(w) * h, 1);
      const int border = std::uniform_int_distribution<int>(0, std::min(w, h) / 3)(rng);
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          // Corners cut like a barrel-distorted view's, and a few holes.
          const bool corner = std::min(x, w - 1 - x) + std::min(y, h - 1 - y) < border;
          const bool hole = std::uniform_real_distribution<double>(0, 1)(rng) < 0.03;
          if (corner || hole) cv.valid[static_cast<std::size_t>(y) * w + x] = 0;
        }
      }
    }
    auto& rects = g.rectangles[static_cast<std::size_t>(c)];
    for (int k = 0; k < g.nb_cells; ++k) {
      if (std::uniform_real_distribution<double>(0, 1)(rng) < 0.15) {
        rects.push_back(PomRect::not_visible());
        continue;
      }
      std::uniform_int_distribution<int> x(0, w - 1), y(0, h - 1);
      const int x0 = x(rng), x1 = x(rng), y0 = y(rng), y1 = y(rng);
      rects.push_back(PomRect{std::min(x0, x1), std::min(y0, y1), std::max(x0, x1), std::max(y0, y1)});
    }
    auto& v = room.values[static_cast<std::size_t>(c)];
    v.assign(static_cast<std::size_t>(w) * h, 0.0f);
    for (int p = 0; p < 3; ++p) {
      const PomRect& r = rects[static_cast<std::size_t>(std::uniform_int_distribution<int>(0, g.nb_cells - 1)(rng))];
      if (!r.visible()) continue;
      for (int yy = r.ymin; yy <= r.ymax; ++yy)
        for (int xx = r.xmin; xx <= r.xmax; ++xx) v[static_cast<std::size_t>(yy) * w + xx] = 1.0f;
    }
    for (auto& px : v)
      if (std::uniform_real_distribution<double>(0, 1)(rng) < 0.03) px = 1 - px;
  }
  for (auto& v : room.values) room.views.push_back(View::from_values(v.data()));
  return room;
}

TEST(CameraView, NaiveEqualsFastWithOwnViewSizesAndValidMasks) {
  std::mt19937 rng(99);
  double worst_simd = 0, worst_scalar = 0;
  for (int trial = 0; trial < 16; ++trial) {
    RandomRoom room = random_room(rng, trial % 4 != 0);
    const Frame frame{room.views, {}, {}};
    Solution naive, fast, scalar;
    ASSERT_TRUE(make(room.geometry, SolverKind::naive)->solve(frame, naive).ok());
    ASSERT_TRUE(make(room.geometry, SolverKind::fast)->solve(frame, fast).ok());
    ASSERT_TRUE(make(room.geometry, SolverKind::fast, false)->solve(frame, scalar).ok());
    EXPECT_EQ(naive.iterations, scalar.iterations) << "trial " << trial;
    worst_simd = std::max(worst_simd, max_difference(naive, fast));
    worst_scalar = std::max(worst_scalar, max_difference(naive, scalar));
  }
  EXPECT_LT(worst_simd, 1e-9);
  EXPECT_LT(worst_scalar, 1e-9);
  std::printf("own view sizes and valid masks, naive vs fast: max |dq| %.3g (vector), %.3g (scalar)\n", worst_simd,
              worst_scalar);
}

// Whatever the view holds at an invalid pixel, the answer is the same.
TEST(CameraView, InvalidPixelsAreNoEvidenceEitherWay) {
  std::mt19937 rng(5);
  RandomRoom room = random_room(rng, true);
  for (SolverKind kind : {SolverKind::naive, SolverKind::fast}) {
    Solution before, after;
    ASSERT_TRUE(make(room.geometry, kind)->solve(Frame{room.views, {}, {}}, before).ok());
    auto flipped = room.values;
    std::vector<View> views;
    for (std::size_t c = 0; c < flipped.size(); ++c) {
      const auto& valid = room.geometry.camera_views[c].valid;
      for (std::size_t i = 0; i < valid.size(); ++i)
        if (!valid[i]) flipped[c][i] = 1 - flipped[c][i];
      views.push_back(View::from_values(flipped[c].data()));
    }
    ASSERT_TRUE(make(room.geometry, kind)->solve(Frame{views, {}, {}}, after).ok());
    EXPECT_EQ(before.occupancy, after.occupancy) << solver_kind_name(kind);
  }
}

// A mask that leaves out the bottom rows of a view is the same as a view
// cropped above them, with the rectangles clipped to it (cells whose
// rectangle lies wholly below are then not visible): two formulations, one answer.
TEST(CameraView, MaskedBottomRowsEqualACroppedView) {
  std::mt19937 rng(17);
  for (int trial = 0; trial < 6; ++trial) {
    RandomRoom room = random_room(rng, false);
    Geometry masked = room.geometry, cropped = room.geometry;
    std::vector<std::vector<float>> cropped_values = room.values;
    std::vector<View> cropped_views;
    for (int c = 0; c < masked.nb_cameras(); ++c) {
      const auto ci = static_cast<std::size_t>(c);
      const int w = masked.width(c), h = masked.height(c);
      const int keep = std::max(1, h * 2 / 3);
      masked.camera_views[ci].valid.assign(static_cast<std::size_t>(w) * h, 0);
      std::fill_n(masked.camera_views[ci].valid.begin(), static_cast<std::size_t>(w) * keep, std::uint8_t{1});
      cropped.camera_views[ci] = CameraView{w, keep, {}};
      for (PomRect& r : cropped.rectangles[ci]) {
        if (!r.visible()) continue;
        if (r.ymin >= keep) {
          r = PomRect::not_visible();
        } else {
          r.ymax = std::min(r.ymax, keep - 1);
        }
      }
      cropped_values[ci].resize(static_cast<std::size_t>(w) * keep);
      cropped_views.push_back(View::from_values(cropped_values[ci].data()));
    }
    for (SolverKind kind : {SolverKind::naive, SolverKind::fast}) {
      Solution a, b;
      ASSERT_TRUE(make(masked, kind)->solve(Frame{room.views, {}, {}}, a).ok());
      ASSERT_TRUE(make(cropped, kind)->solve(Frame{cropped_views, {}, {}}, b).ok());
      EXPECT_EQ(a.iterations, b.iterations);
      EXPECT_LT(max_difference(a, b), 1e-12) << solver_kind_name(kind) << " trial " << trial;
    }
  }
}

// A camera with no valid pixel says nothing: as if it were missing.
TEST(CameraView, AllInvalidCameraEqualsAMissingOne) {
  std::mt19937 rng(3);
  RandomRoom room = random_room(rng, false);
  while (room.geometry.nb_cameras() < 2) room = random_room(rng, false);
  Geometry blind = room.geometry;
  blind.camera_views[0].valid.assign(static_cast<std::size_t>(blind.width(0)) * blind.height(0), 0);
  auto missing = room.views;
  missing[0] = View::missing();
  for (SolverKind kind : {SolverKind::naive, SolverKind::fast}) {
    Solution a, b;
    ASSERT_TRUE(make(blind, kind)->solve(Frame{room.views, {}, {}}, a).ok());
    ASSERT_TRUE(make(room.geometry, kind)->solve(Frame{missing, {}, {}}, b).ok());
    EXPECT_LT(max_difference(a, b), 1e-12) << solver_kind_name(kind);
  }
}

TEST(CameraView, CreateRejectsMismatchedViews) {
  Geometry g;
  g.view_width = 10;
  g.view_height = 8;
  g.nb_cells = 1;
  g.rectangles = {{PomRect{0, 0, 9, 7}}, {PomRect{0, 0, 19, 7}}};
  auto r = Solver::create(g, Params{});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("camera 1 cell 0: rectangle outside the 10x8 view"), std::string::npos) << r.error();
  g.camera_views = {CameraView{}, CameraView{20, 8, {}}};
  EXPECT_TRUE(Solver::create(g, Params{}).ok());
  g.camera_views[1].valid.assign(10, 1);
  r = Solver::create(g, Params{});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("camera 1: valid-pixel mask has 10 pixels, the 20x8 view 160"), std::string::npos)
      << r.error();
  g.camera_views.pop_back();
  r = Solver::create(g, Params{});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("1 camera views for 2 cameras"), std::string::npos) << r.error();
}

}  // namespace
}  // namespace pomnet::pom
