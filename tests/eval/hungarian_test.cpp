#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <set>

#include "pomnet/metrics/hungarian.hpp"

namespace pomnet::metrics {
namespace {

// Least total cost over every assignment of min(rows, cols) pairs.
double brute_force(const CostMatrix& m) {
  const bool transpose = m.rows > m.cols;
  const int n = transpose ? m.cols : m.rows;
  const int k = transpose ? m.rows : m.cols;
  std::vector<int> cols(k);
  std::iota(cols.begin(), cols.end(), 0);
  double best = std::numeric_limits<double>::infinity();
  // Every permutation of the k columns; the first n give an injective map.
  do {
    double total = 0;
    for (int i = 0; i < n; ++i) total += transpose ? m.at(cols[i], i) : m.at(i, cols[i]);
    best = std::min(best, total);
  } while (std::next_permutation(cols.begin(), cols.end()));
  return best;
}

TEST(Hungarian, MatchesBruteForceOnRandomMatrices) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> value(0.0, 10.0);
  std::uniform_int_distribution<int> size(1, 6);
  for (int trial = 0; trial < 400; ++trial) {
    CostMatrix m;
    m.rows = size(rng);
    m.cols = size(rng);
    for (int i = 0; i < m.rows * m.cols; ++i) {
      // Some integer ties, some reals.
      m.cost.push_back(trial % 3 == 0 ? std::floor(value(rng) / 3) : value(rng));
    }
    auto a = hungarian(m);
    ASSERT_TRUE(a.ok()) << a.error();
    // A valid assignment: min(rows, cols) distinct columns.
    std::set<int> used;
    int assigned = 0;
    double total = 0;
    for (int r = 0; r < m.rows; ++r) {
      const int c = a->row_to_col[r];
      if (c < 0) continue;
      ASSERT_LT(c, m.cols);
      EXPECT_TRUE(used.insert(c).second) << "column " << c << " assigned twice";
      ++assigned;
      total += m.at(r, c);
    }
    EXPECT_EQ(assigned, std::min(m.rows, m.cols));
    EXPECT_NEAR(total, a->total_cost, 1e-9);
    EXPECT_NEAR(total, brute_force(m), 1e-9) << "trial " << trial << ", " << m.rows << "x" << m.cols;
  }
}

TEST(Hungarian, KnownSquareCase) {
  // Rows (4,1,3) (2,0,5) (3,2,2): the optimum is 1 + 2 + 2 = 5.
  CostMatrix m{3, 3, {4, 1, 3, 2, 0, 5, 3, 2, 2}};
  auto a = hungarian(m);
  ASSERT_TRUE(a.ok());
  EXPECT_DOUBLE_EQ(a->total_cost, 5.0);
  EXPECT_EQ(a->row_to_col, (std::vector<int>{1, 0, 2}));
}

TEST(Hungarian, EmptyAndInvalid) {
  auto empty = hungarian(CostMatrix{0, 3, {}});
  ASSERT_TRUE(empty.ok());
  EXPECT_TRUE(empty->row_to_col.empty());
  auto no_cols = hungarian(CostMatrix{2, 0, {}});
  ASSERT_TRUE(no_cols.ok());
  EXPECT_EQ(no_cols->row_to_col, (std::vector<int>{-1, -1}));

  auto mismatch = hungarian(CostMatrix{2, 2, {1, 2, 3}});
  ASSERT_FALSE(mismatch.ok());
  EXPECT_NE(mismatch.error().find("2 x 2"), std::string::npos);
  auto nan = hungarian(CostMatrix{1, 2, {1, std::nan("")}});
  ASSERT_FALSE(nan.ok());
  EXPECT_NE(nan.error().find("row 0, column 1"), std::string::npos);
}

TEST(Hungarian, LargeRandomIsAValidMinimumAgainstSwaps) {
  // 60 x 60: no pairwise swap of two rows' columns lowers the cost (a
  // necessary condition of optimality a wrong solver usually breaks).
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> value(0.0, 1.0);
  CostMatrix m{60, 60, {}};
  for (int i = 0; i < 3600; ++i) m.cost.push_back(value(rng));
  auto a = hungarian(m);
  ASSERT_TRUE(a.ok());
  for (int i = 0; i < 60; ++i) {
    for (int j = i + 1; j < 60; ++j) {
      const int ci = a->row_to_col[i], cj = a->row_to_col[j];
      EXPECT_LE(m.at(i, ci) + m.at(j, cj), m.at(i, cj) + m.at(j, ci) + 1e-12);
    }
  }
}

}  // namespace
}  // namespace pomnet::metrics
