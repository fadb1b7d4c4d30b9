#include "pomnet/track/hungarian.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace pomnet::track {
namespace {

// Kuhn-Munkres with row/column potentials (shortest augmenting paths) for
// n <= m; returns row -> column. cost(i, j) with 0-based i < n, j < m.
template <typename Cost>
std::vector<int> solve(int n, int m, Cost cost) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0.0), v(m + 1, 0.0);
  std::vector<int> p(m + 1, 0), way(m + 1, 0);  // p[j]: row (1-based) matched to column j
  std::vector<double> minv(m + 1);
  std::vector<char> used(m + 1);
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::fill(minv.begin(), minv.end(), inf);
    std::fill(used.begin(), used.end(), 0);
    do {
      used[j0] = 1;
      const int i0 = p[j0];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        if (used[j]) continue;
        const double cur = cost(i0 - 1, j - 1) - u[i0] - v[j];
        if (cur < minv[j]) {
          minv[j] = cur;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= m; ++j) {
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const int j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> row_to_col(n, -1);
  for (int j = 1; j <= m; ++j) {
    if (p[j] != 0) row_to_col[p[j] - 1] = j - 1;
  }
  return row_to_col;
}

}  // namespace

Result<Assignment> hungarian(const CostMatrix& m) {
  if (m.rows < 0 || m.cols < 0 ||
      m.cost.size() != static_cast<std::size_t>(m.rows) * static_cast<std::size_t>(m.cols)) {
    return Status::error("hungarian: cost matrix of " + std::to_string(m.rows) + " x " +
                         std::to_string(m.cols) + " has " + std::to_string(m.cost.size()) +
                         " values");
  }
  for (std::size_t k = 0; k < m.cost.size(); ++k) {
    if (!std::isfinite(m.cost[k])) {
      return Status::error("hungarian: cost at row " + std::to_string(k / m.cols) + ", column " +
                           std::to_string(k % m.cols) + " is not finite");
    }
  }
  Assignment a;
  a.row_to_col.assign(m.rows, -1);
  if (m.rows == 0 || m.cols == 0) return a;
  if (m.rows <= m.cols) {
    a.row_to_col = solve(m.rows, m.cols, [&](int i, int j) { return m.at(i, j); });
  } else {
    const auto col_to_row = solve(m.cols, m.rows, [&](int i, int j) { return m.at(j, i); });
    for (int c = 0; c < m.cols; ++c) a.row_to_col[col_to_row[c]] = c;
  }
  for (int r = 0; r < m.rows; ++r) {
    if (a.row_to_col[r] >= 0) a.total_cost += m.at(r, a.row_to_col[r]);
  }
  return a;
}

}  // namespace pomnet::track
