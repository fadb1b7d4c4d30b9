#pragma once
// Minimum-cost assignment (the Hungarian algorithm, Kuhn-Munkres with
// potentials, O(n^2 m) for an n x m matrix, n <= m; O(n^3) when square).
// The one copy in the tree: the tracker's data association uses it, and
// pomnet::metrics re-exports it (pomnet/metrics/hungarian.hpp).

#include <vector>

#include "pomnet/status.hpp"

namespace pomnet::track {

// A rows x cols cost matrix, row-major.
struct CostMatrix {
  int rows = 0;
  int cols = 0;
  std::vector<double> cost;  // rows * cols finite values
  double at(int r, int c) const { return cost[static_cast<std::size_t>(r) * cols + c]; }
};

// The assignment of min(rows, cols) pairs with the least total cost:
// row_to_col[r] is the column of row r, or -1 when r is left unassigned
// (only when rows > cols). Fails on a size mismatch or a non-finite cost.
struct Assignment {
  std::vector<int> row_to_col;
  double total_cost = 0;
};
Result<Assignment> hungarian(const CostMatrix& m);

}  // namespace pomnet::track
