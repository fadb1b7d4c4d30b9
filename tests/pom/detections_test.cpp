#include "pomnet/pom/detections.hpp"

#include <gtest/gtest.h>

namespace pomnet::pom {
namespace {

// A 4 x 3 grid of 1 m cells, centres (ix + 0.5, iy + 0.5).
std::vector<Point2> centres(int nx, int ny) {
  std::vector<Point2> c;
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) c.push_back({ix + 0.5, iy + 0.5});
  }
  return c;
}

TEST(Detections, MergesAdjacentCellsAtTheWeightedCentre) {
  // cells (0,0)=0.9 and (1,0)=0.6 adjacent; (3,2)=0.8 alone; (2,1)=0.5 not above.
  std::vector<double> p(12, 0.01);
  p[0] = 0.9;
  p[1] = 0.6;
  p[2 * 4 + 3] = 0.8;
  p[1 * 4 + 2] = 0.5;
  const auto c = centres(4, 3);
  auto d = extract_detections(p, 4, 3, c);
  ASSERT_TRUE(d.ok()) << d.error();
  ASSERT_EQ(d->size(), 2u);
  EXPECT_NEAR((*d)[0].position.x, (0.9 * 0.5 + 0.6 * 1.5) / 1.5, 1e-12);
  EXPECT_NEAR((*d)[0].position.y, 0.5, 1e-12);
  EXPECT_EQ((*d)[0].peak_cell, 0);
  EXPECT_DOUBLE_EQ((*d)[0].peak_probability, 0.9);
  EXPECT_DOUBLE_EQ((*d)[0].total_probability, 1.5);
  EXPECT_EQ((*d)[0].nb_cells, 2);
  EXPECT_EQ((*d)[1].peak_cell, 11);
  EXPECT_NEAR((*d)[1].position.x, 3.5, 1e-12);
  EXPECT_NEAR((*d)[1].position.y, 2.5, 1e-12);
}

TEST(Detections, DiagonalCellsAreOnePersonWithEightAdjacencyOnly) {
  std::vector<double> p(12, 0.0);
  p[0] = 0.9;          // (0,0)
  p[1 * 4 + 1] = 0.7;  // (1,1), touching by a corner
  const auto c = centres(4, 3);
  auto eight = extract_detections(p, 4, 3, c);
  ASSERT_TRUE(eight.ok());
  EXPECT_EQ(eight->size(), 1u);
  auto four = extract_detections(p, 4, 3, c, DetectionParams{0.5, false});
  ASSERT_TRUE(four.ok());
  EXPECT_EQ(four->size(), 2u);
  auto high = extract_detections(p, 4, 3, c, DetectionParams{0.8, true});
  ASSERT_TRUE(high.ok());
  ASSERT_EQ(high->size(), 1u);
  EXPECT_EQ((*high)[0].peak_cell, 0);
}

TEST(Detections, EmptyMapAndBadInput) {
  const auto c = centres(4, 3);
  std::vector<double> p(12, 0.1);
  auto none = extract_detections(p, 4, 3, c);
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->empty());
  EXPECT_FALSE(extract_detections(std::vector<double>(11, 0.1), 4, 3, c).ok());
  p[3] = 1.5;
  auto bad = extract_detections(p, 4, 3, c);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error(), "detections: probability of cell 3 is not in [0, 1]");
}

}  // namespace
}  // namespace pomnet::pom
