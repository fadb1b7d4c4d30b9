#include "pomnet/pom/uwb_term.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace pomnet::pom {
namespace {

TEST(UwbTerm, HandComputedValues) {
  // One tag at (0, 0), sigma 0.5: G(0, 0) = 1 / (2 pi 0.25) = 0.636620,
  // G(1, 0) = 0.636620 * exp(-1 / 0.5) = 0.0861571.
  const Point2 cells[] = {{0, 0}, {1, 0}, {10, 10}};
  const TagReading tags[] = {{0, 0, 0.5}};
  std::vector<double> term;
  ASSERT_TRUE(uwb_term(cells, tags, {}, term).ok());
  ASSERT_EQ(term.size(), 3u);
  EXPECT_NEAR(term[0], std::log(12 * 0.636620 + 0.5), 1e-5);  // 2.09673
  EXPECT_NEAR(term[0], 2.09673, 1e-5);
  EXPECT_NEAR(term[1], std::log(12 * 0.0861571 + 0.5), 1e-5);  // 0.42780
  EXPECT_NEAR(term[2], std::log(0.5), 1e-12);                  // far from every tag
}

TEST(UwbTerm, MaxOverTagsAndCustomFactors) {
  const Point2 cells[] = {{0, 0}, {2, 0}};
  const TagReading tags[] = {{0, 0, 1.0}, {2, 0, 0.25}};
  std::vector<double> term;
  ASSERT_TRUE(uwb_term(cells, tags, UwbTermParams{2.0, 1.0}, term).ok());
  const double pi = 3.14159265358979;
  // Cell 0: tag 0 gives 1/(2 pi) = 0.159155, tag 1 gives ~0 there.
  EXPECT_NEAR(term[0], std::log(2 * (1 / (2 * pi)) + 1), 1e-9);
  // Cell 1: tag 1 gives 1/(2 pi 0.0625) = 2.546479 > tag 0's exp(-2)/(2 pi).
  EXPECT_NEAR(term[1], std::log(2 * (1 / (2 * pi * 0.0625)) + 1), 1e-9);
}

TEST(UwbTerm, ReadingOutsideTheGridAndNoReadings) {
  const Point2 cells[] = {{0.1, 0.1}, {0.3, 0.1}};  // a tiny grid near the origin
  std::vector<double> term;
  const TagReading outside[] = {{-0.2, 0.1, 0.3}};  // just off the grid's edge
  ASSERT_TRUE(uwb_term(cells, outside, {}, term).ok());
  EXPECT_GT(term[0], term[1]);
  EXPECT_GT(term[1], std::log(0.5));
  const TagReading far[] = {{1e6, -1e6, 0.2}};
  ASSERT_TRUE(uwb_term(cells, far, {}, term).ok());
  EXPECT_DOUBLE_EQ(term[0], std::log(0.5));
  ASSERT_TRUE(uwb_term(cells, {}, {}, term).ok());
  EXPECT_EQ(term, (std::vector<double>{0, 0}));
  // A tiny sigma does not overflow.
  const TagReading sharp[] = {{0.1, 0.1, 1e-200}};
  ASSERT_TRUE(uwb_term(cells, sharp, {}, term).ok());
  EXPECT_TRUE(std::isfinite(term[0]));
  EXPECT_GT(term[0], 900);
  EXPECT_DOUBLE_EQ(term[1], std::log(0.5));
}

TEST(UwbTerm, RejectsBadReadings) {
  const Point2 cells[] = {{0, 0}};
  std::vector<double> term;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const TagReading bad_x[] = {{0, 0, 0.3}, {nan, 0, 0.3}};
  Status s = uwb_term(cells, bad_x, {}, term);
  EXPECT_EQ(s.message, "uwb term: reading 1 has a non-finite position");
  const TagReading inf_y[] = {{0, inf, 0.3}};
  EXPECT_FALSE(uwb_term(cells, inf_y, {}, term).ok());
  const TagReading zero_sigma[] = {{0, 0, 0}};
  s = uwb_term(cells, zero_sigma, {}, term);
  EXPECT_EQ(s.message, "uwb term: reading 0 has sigma 0.000000 (must be finite and > 0)");
  const TagReading neg_sigma[] = {{0, 0, -1}};
  EXPECT_FALSE(uwb_term(cells, neg_sigma, {}, term).ok());
  const TagReading nan_sigma[] = {{0, 0, nan}};
  EXPECT_FALSE(uwb_term(cells, nan_sigma, {}, term).ok());
  const TagReading ok[] = {{0, 0, 1}};
  EXPECT_FALSE(uwb_term(cells, ok, UwbTermParams{12, 0}, term).ok());
  const Point2 bad_cell[] = {{nan, 0}};
  EXPECT_FALSE(uwb_term(bad_cell, ok, {}, term).ok());
}

}  // namespace
}  // namespace pomnet::pom
