// deploy/rooms/paper-room.textproto: loads, and its cameras cover the room
// as in the seed paper (every cell seen, most by two cameras).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "pomnet/config/room.hpp"
#include "pomnet/geometry/rectangles.hpp"

namespace pomnet::config {
namespace {

const std::filesystem::path kPaperRoom = std::filesystem::path(POMNET_SOURCE_DIR) / "deploy/rooms/paper-room.textproto";

TEST(PaperRoom, LoadsWithTheExperimentsLayout) {
  auto r = load_room(kPaperRoom);
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(r->id(), "paper-room");
  EXPECT_DOUBLE_EQ(r->grid().size_x(), 7.1);
  EXPECT_DOUBLE_EQ(r->grid().size_y(), 6.9);
  EXPECT_DOUBLE_EQ(r->grid().cell_size(), 0.2);
  ASSERT_EQ(r->cameras_size(), 4);
  for (const auto& c : r->cameras()) {
    EXPECT_EQ(c.image_width(), 640u);
    EXPECT_EQ(c.image_height(), 480u);
    EXPECT_NEAR(c.pose().position().z(), 2.0, 0.2);
  }
  ASSERT_EQ(r->uwb().tags_size(), 3);
  EXPECT_EQ(r->uwb().tags(0).id(), "1001");
  EXPECT_EQ(r->uwb().tags(2).person(), "carol");
  // Text round trip keeps everything.
  auto again = parse_room(room_to_text(*r), "printed");
  ASSERT_TRUE(again.ok()) << again.error();
  EXPECT_EQ(again->SerializeAsString(), r->SerializeAsString());
}

TEST(PaperRoom, EveryCellSeenMostByTwoCameras) {
  auto r = load_room(kPaperRoom);
  ASSERT_TRUE(r.ok()) << r.error();
  const auto rects = geometry::pom_rectangles(*r);
  const auto grid = geometry::grid_from_config(r->grid());
  ASSERT_EQ(rects.size(), 4u);
  std::vector<int> histogram(5, 0);
  int unseen_inside = 0;
  for (int k = 0; k < grid.count(); ++k) {
    int n = 0;
    for (const auto& cam : rects) n += cam[static_cast<std::size_t>(k)].visible() ? 1 : 0;
    ++histogram[static_cast<std::size_t>(n)];
    if (n == 0) ++unseen_inside;
  }
  std::printf("paper-room coverage over %d cells: ", grid.count());
  for (int n = 0; n <= 4; ++n) std::printf("%d cameras: %d  ", n, histogram[static_cast<std::size_t>(n)]);
  std::printf("\n");
  for (std::size_t c = 0; c < rects.size(); ++c) {
    int seen = 0;
    for (const auto& rect : rects[c]) seen += rect.visible() ? 1 : 0;
    std::printf("  %s sees %d cells\n", r->cameras(static_cast<int>(c)).id().c_str(), seen);
  }
  EXPECT_EQ(unseen_inside, 0);
  EXPECT_GT(histogram[2] + histogram[3] + histogram[4], grid.count() / 2);
}

TEST(PaperRoom, FarPersonStillSpansSeveralViewPixels) {
  auto r = load_room(kPaperRoom);
  ASSERT_TRUE(r.ok()) << r.error();
  auto cams = geometry::cameras_from_config(*r);
  ASSERT_TRUE(cams.ok()) << cams.error();
  // Opposite corner from cam0.
  const PomRect far = geometry::person_rectangle((*cams)[0], {6.9, 6.7});
  ASSERT_TRUE(far.visible());
  std::printf("cam0, person at (6.9, 6.7): %d x %d view pixels\n", far.width(), far.height());
  EXPECT_GE(far.width(), 8);
  EXPECT_GE(far.height(), 30);
}

}  // namespace
}  // namespace pomnet::config

namespace pomnet::config {
namespace {

// Random byte edits of a real room: every one either loads or gives a
// message naming the file; none crashes (the sanitizer build checks the rest).
TEST(PaperRoom, MutatedFilesFailCleanly) {
  std::ifstream in(kPaperRoom);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string original = ss.str();
  ASSERT_FALSE(original.empty());
  std::mt19937 rng(12345);
  const std::string alphabet = "0123456789-.eE{}[]:,\" \nabcxyz_";
  int rejected = 0;
  for (int round = 0; round < 300; ++round) {
    std::string text = original;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      const std::size_t at = rng() % text.size();
      text[at] = alphabet[rng() % alphabet.size()];
    }
    auto r = parse_room(text, "mutated.textproto");
    if (!r.ok()) {
      ++rejected;
      EXPECT_EQ(r.error().rfind("mutated.textproto:", 0), 0u) << r.error();
    }
  }
  EXPECT_GT(rejected, 100);
}

}  // namespace
}  // namespace pomnet::config
