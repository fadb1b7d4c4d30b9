#include "pomnet/track/ksp.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

namespace pomnet::track {
namespace {

// A cells x cells grid over `frames` frames: background p, people's cells high.
OccupancyMaps empty_maps(int cells, int frames, double background) {
  OccupancyMaps m;
  m.cells_x = cells;
  m.cells_y = cells;
  m.probability.assign(static_cast<std::size_t>(frames) * cells * cells, background);
  for (int iy = 0; iy < cells; ++iy) {
    for (int ix = 0; ix < cells; ++ix) m.centres.push_back({0.25 * ix + 0.125, 0.25 * iy + 0.125});
  }
  return m;
}
void set_p(OccupancyMaps& m, int t, int ix, int iy, double p) {
  m.probability[static_cast<std::size_t>(t) * m.cells_x * m.cells_y + iy * m.cells_x + ix] = p;
}

TEST(Ksp, TwoCrossingTrajectoriesAreRecovered) {
  // 12 x 12 cells, 12 frames: one walks the diagonal, the other the
  // anti-diagonal; they cross between frames 5 and 6. Noise on every cell.
  const int n = 12;
  OccupancyMaps m = empty_maps(n, n, 0.0);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> bg(0.0, 0.08), fg(0.8, 0.99);
  for (double& p : m.probability) p = bg(rng);
  for (int t = 0; t < n; ++t) {
    set_p(m, t, t, t, fg(rng));
    set_p(m, t, t, n - 1 - t, fg(rng));
  }
  const auto nb = square_neighbourhood(1);
  auto r = k_shortest_paths(m, nb);
  ASSERT_TRUE(r.ok()) << r.error();
  ASSERT_EQ(r->trajectories.size(), 2u);
  for (const auto& tr : r->trajectories) {
    EXPECT_EQ(tr.first_frame, 0);
    ASSERT_EQ(tr.cells.size(), static_cast<std::size_t>(n));
    ASSERT_EQ(tr.positions.size(), tr.cells.size());
    EXPECT_LT(tr.cost, 0.0);
  }
  // Every frame: the two people's cells, one per trajectory.
  for (int t = 0; t < n; ++t) {
    const std::set<int> got{r->trajectories[0].cells[t], r->trajectories[1].cells[t]};
    const std::set<int> want{t * n + t, (n - 1 - t) * n + t};
    EXPECT_EQ(got, want) << "frame " << t;
  }
  // Away from the crossing the identities are those of the truth: the first
  // trajectory (lowest first cell) starts at (0, 0) and ends at (11, 11).
  EXPECT_EQ(r->trajectories[0].cells.front(), 0);
  // At the crossing they may as well have bounced (same cost): it ends at
  // (11, 11) or (11, 0).
  const int end = r->trajectories[0].cells.back();
  EXPECT_TRUE(end == n * n - 1 || end == n - 1) << end;
  EXPECT_NEAR(r->total_cost, r->trajectories[0].cost + r->trajectories[1].cost, 1e-9);
  EXPECT_GT(r->nodes, 0u);
  EXPECT_GT(r->edges, r->nodes);
}

TEST(Ksp, APersonMissedForAFrameInsideTheRoomIsOneTrajectory) {
  // Entries and exits only at the border: a miss in the middle of the room is
  // bridged (p low for one frame) rather than cut into two trajectories.
  const int n = 10;
  OccupancyMaps m = empty_maps(n, 10, 0.01);
  for (int t = 0; t < 10; ++t) set_p(m, t, 5, std::min(t, 8) + 1, t == 4 ? 0.02 : 0.95);
  auto r = k_shortest_paths(m, square_neighbourhood(1));
  ASSERT_TRUE(r.ok()) << r.error();
  ASSERT_EQ(r->trajectories.size(), 1u);
  EXPECT_EQ(r->trajectories[0].cells.size(), 10u);
  EXPECT_EQ(r->trajectories[0].cells[4], 5 * n + 5);
  // Anywhere with no entry cost: the miss splits it in two; with a cost, not.
  KspParams anywhere;
  anywhere.boundary = KspBoundary::anywhere;
  auto split = k_shortest_paths(m, square_neighbourhood(1), anywhere);
  ASSERT_TRUE(split.ok());
  EXPECT_EQ(split->trajectories.size(), 2u);
  anywhere.entry_cost = 10;
  auto joined = k_shortest_paths(m, square_neighbourhood(1), anywhere);
  ASSERT_TRUE(joined.ok());
  EXPECT_EQ(joined->trajectories.size(), 1u);
}

TEST(Ksp, EmptyRoomHasNoTrajectoryAndBadInputsAreErrors) {
  OccupancyMaps m = empty_maps(6, 5, 0.05);
  auto r = k_shortest_paths(m, square_neighbourhood(1));
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->trajectories.empty());
  EXPECT_EQ(r->nodes, 180u);
  // Pruned: nothing reaches min_probability.
  KspParams prune;
  prune.min_probability = 0.1;
  auto pruned = k_shortest_paths(m, square_neighbourhood(1), prune);
  ASSERT_TRUE(pruned.ok());
  EXPECT_EQ(pruned->nodes, 0u);
  EXPECT_TRUE(pruned->trajectories.empty());

  OccupancyMaps bad = m;
  bad.probability.pop_back();
  EXPECT_FALSE(k_shortest_paths(bad, square_neighbourhood(1)).ok());
  bad = m;
  bad.probability[3] = 1.5;
  EXPECT_FALSE(k_shortest_paths(bad, square_neighbourhood(1)).ok());
  EXPECT_FALSE(k_shortest_paths(m, {}).ok());
  // The memory bound.
  KspParams small;
  small.min_probability = 0;
  small.max_nodes = 100;
  auto big = k_shortest_paths(m, square_neighbourhood(1), small);
  ASSERT_FALSE(big.ok());
  EXPECT_NE(big.error().find("180 cell-frames"), std::string::npos) << big.error();
}

}  // namespace
}  // namespace pomnet::track
