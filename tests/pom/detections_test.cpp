#include "pomnet/pom/detections.hpp"

#include <gtest/gtest.h>

#include <cmath>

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

// A person whose probability spreads over a 3 x 3 block of 0.25 m cells
// (0.12 each, mass about 1.1): no cell passes 0.5, so the components rule
// misses them; the mass rule finds them at the block's centre.
TEST(MassPeaks, FindsAPersonWhoseProbabilitySpreads) {
  const int nx = 20, ny = 16;
  std::vector<Point2> c;
  for (int iy = 0; iy < ny; ++iy)
    for (int ix = 0; ix < nx; ++ix) c.push_back({(ix + 0.5) * 0.25, (iy + 0.5) * 0.25});
  std::vector<double> p(static_cast<std::size_t>(nx * ny), 0.001);
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) p[static_cast<std::size_t>((8 + dy) * nx + 5 + dx)] = 0.12;
  p[static_cast<std::size_t>(3 * nx + 15)] = 0.97;  // a sharp person
  auto components = extract_detections(p, nx, ny, c);
  ASSERT_TRUE(components.ok());
  EXPECT_EQ(components->size(), 1u) << "the spread person has no cell above 0.5";
  auto peaks = extract_mass_peaks(p, nx, ny, c, {0.5, 0.5});
  ASSERT_TRUE(peaks.ok()) << peaks.error();
  ASSERT_EQ(peaks->size(), 2u);
  // In the order of their seeds: the sharp one (0.97), then the spread
  // one, at its block's centre (the mean shift leaves the block's first
  // cell for its centre).
  EXPECT_EQ((*peaks)[0].peak_cell, 3 * nx + 15);
  EXPECT_NEAR((*peaks)[0].position.x, 15.5 * 0.25, 0.01);
  EXPECT_NEAR((*peaks)[1].position.x, 5.5 * 0.25, 0.01);
  EXPECT_NEAR((*peaks)[1].position.y, 8.5 * 0.25, 0.01);
  EXPECT_GT((*peaks)[1].total_probability, 1.0);
  EXPECT_EQ((*peaks)[1].peak_probability, 0.12);
}

// Two people 0.75 m apart: each peak uses up only its own cells, so the
// second is still found; the background alone (mass under the least) is not.
TEST(MassPeaks, NeighboursAreFoundAndBackgroundIsNot) {
  const int nx = 16, ny = 8;
  std::vector<Point2> c;
  for (int iy = 0; iy < ny; ++iy)
    for (int ix = 0; ix < nx; ++ix) c.push_back({(ix + 0.5) * 0.25, (iy + 0.5) * 0.25});
  std::vector<double> p(static_cast<std::size_t>(nx * ny), 0.01);
  auto extract = [&] {
    auto r = extract_mass_peaks(p, nx, ny, c, {0.5, 0.5});
    EXPECT_TRUE(r.ok());
    return r.ok() ? *r : std::vector<Detection>{};
  };
  EXPECT_TRUE(extract().empty()) << "a background of 0.01 over 13 cells is no one";
  p[static_cast<std::size_t>(4 * nx + 5)] = 0.9;
  p[static_cast<std::size_t>(4 * nx + 8)] = 0.8;
  const auto two = extract();
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[0].peak_cell, 4 * nx + 5);
  EXPECT_EQ(two[1].peak_cell, 4 * nx + 8);
}

TEST(MassPeaks, BadInput) {
  const auto c = centres(4, 3);
  std::vector<double> p(12, 0.0);
  EXPECT_FALSE(extract_mass_peaks(p, 4, 3, c, {0.0, 0.5}).ok());
  EXPECT_FALSE(extract_mass_peaks(p, 4, 3, c, {0.5, -1}).ok());
  p[3] = std::nan("");
  EXPECT_FALSE(extract_mass_peaks(p, 4, 3, c).ok());
  EXPECT_FALSE(extract_mass_peaks(std::vector<double>(5, 0.0), 4, 3, c).ok());
  auto none = extract_mass_peaks(std::vector<double>(12, 0.0), 4, 3, c);
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->empty());
}

}  // namespace
}  // namespace pomnet::pom
