#include <gtest/gtest.h>

#include <string>

#include "pomnet/status.hpp"

namespace pomnet {
namespace {

Result<int> parse_digit(char c) {
  if (c < '0' || c > '9') return Status::error(std::string("not a digit: ") + c);
  return c - '0';
}

TEST(Result, CarriesValueOrError) {
  auto good = parse_digit('7');
  ASSERT_TRUE(good.ok());
  EXPECT_EQ(*good, 7);
  EXPECT_TRUE(good.status().ok());

  auto bad = parse_digit('x');
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error(), "not a digit: x");
  EXPECT_FALSE(bad.status().ok());
}

}  // namespace
}  // namespace pomnet
