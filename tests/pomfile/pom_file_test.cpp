#include "pomnet/pom_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace pomnet {
namespace {

const std::string kSharedDir = POMNET_SHARED_DIR;

TEST(PomFile, ParsesTheReferenceTestConfig) {
  const std::string path = kSharedDir + "/pom-reference/test.pom";
  if (!std::filesystem::exists(path)) {
    GTEST_SKIP() << "shared reference data absent: " << path
                 << " not found (set POMNET_SHARED_DIR at configure time)";
  }
  auto pom = read_pom_file(path);
  ASSERT_TRUE(pom.ok()) << pom.error();
  EXPECT_EQ(pom->view_width, 160);
  EXPECT_EQ(pom->view_height, 120);
  EXPECT_EQ(pom->nb_cameras, 2);
  EXPECT_EQ(pom->nb_locations, 1332);
  ASSERT_EQ(pom->rectangles.size(), 2u);
  ASSERT_EQ(pom->rectangles[0].size(), 1332u);
  EXPECT_FALSE(pom->rectangles[0][0].visible());
  int visible = 0;
  for (const auto& cam : pom->rectangles) {
    for (const PomRect& r : cam) {
      if (!r.visible()) continue;
      ++visible;
      EXPECT_GE(r.xmin, 0);
      EXPECT_LT(r.xmax, 160);
      EXPECT_LT(r.ymax, 120);
    }
  }
  EXPECT_GT(visible, 1000);
  EXPECT_EQ(pom->input_view_format, "images/view-f%f-c%c.png");
  EXPECT_EQ(pom->result_view_format, "/tmp/result-f%f-c%c.png");
  EXPECT_EQ(pom->result_format, "/tmp/proba-f%f.dat");
  EXPECT_TRUE(pom->convergence_view_format.empty());  // commented out in the file
  ASSERT_TRUE(pom->proba_ignored.has_value());
  EXPECT_DOUBLE_EQ(*pom->proba_ignored, 0.99);
  EXPECT_FALSE(pom->prior.has_value());
  ASSERT_EQ(pom->processes.size(), 1u);
  EXPECT_EQ(pom->processes[0], (PomProcess{160, 30}));

  // Written back, it reads back identically.
  auto again = parse_pom(write_pom(*pom), "written");
  ASSERT_TRUE(again.ok()) << again.error();
  EXPECT_EQ(*again, *pom);
}

TEST(PomFile, RoundTripsEveryField) {
  PomFile p;
  p.view_width = 64;
  p.view_height = 48;
  p.nb_cameras = 2;
  p.nb_locations = 3;
  p.rectangles = {{PomRect{1, 2, 3, 4}, PomRect::not_visible(), PomRect{0, 0, 63, 47}},
                  {PomRect::not_visible(), PomRect{5, 5, 5, 5}, PomRect::not_visible()}};
  p.prior = 0.1;
  p.sigma_image_density = 0.0123456789012345;
  p.smoothing_coefficient = 0.75;
  p.max_nb_solver_iterations = 200;
  p.error_max = 1e-5;
  p.nb_stable_error_for_convergence = 3;
  p.proba_ignored = 1.0 / 3.0;
  p.input_view_format = "my dir/view %c,%f.png";  // needs quoting
  p.result_view_format = "r-%f-%c.png";
  p.result_format = "proba-%f.dat";
  p.convergence_view_format = "conv-%f-%c-%i.png";
  p.processes = {{0, 10}, {20, 5}};
  auto back = parse_pom(write_pom(p));
  ASSERT_TRUE(back.ok()) << back.error();
  EXPECT_EQ(*back, p);
}

TEST(PomFile, CommentsSeparatorsAndQuotes) {
  auto p = parse_pom(
      "# a comment\n"
      "   # indented comment\n"
      "\n"
      "ROOM 10, 8, 1, 2   # trailing comment\r\n"
      "RECTANGLE\t0 1 2 3 4 5\n"
      "INPUT_VIEW_FORMAT \"a b/%c-%f.png\"\n");
  ASSERT_TRUE(p.ok()) << p.error();
  EXPECT_EQ(p->nb_locations, 2);
  EXPECT_EQ(p->rectangles[0][1], (PomRect{2, 3, 4, 5}));
  EXPECT_FALSE(p->rectangles[0][0].visible());
  EXPECT_EQ(p->input_view_format, "a b/%c-%f.png");
}

TEST(PomFile, FormatsSubstituteCameraFrameIteration) {
  auto s = format_pom_name("v-f%f-c%c-i%i.png", 3, 160, 7);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(*s, "v-f160-c3-i7.png");
  EXPECT_FALSE(format_pom_name("v-%d.png", 0, 0).ok());
  EXPECT_FALSE(format_pom_name("v-%", 0, 0).ok());
}

void expect_error(const std::string& text, const std::string& message) {
  auto p = parse_pom(text, "bad.pom");
  ASSERT_FALSE(p.ok()) << "accepted: " << text;
  EXPECT_EQ(p.error(), message);
}

TEST(PomFile, MalformedLinesNameFileAndLine) {
  expect_error("ROOM 10 8 1\n", "bad.pom:1: ROOM: missing parameter (usage: ROOM <view width> "
                                "<view height> <cameras> <locations>)");
  expect_error("\nROOM 10 8 x 2\n", "bad.pom:2: ROOM number of cameras: expected an integer, got 'x'");
  expect_error("ROOM 10 8 0 2\n", "bad.pom:1: ROOM: number of cameras must be positive, got 0");
  expect_error("ROOM 10 8 1 2\nROOM 10 8 1 2\n", "bad.pom:2: ROOM: room already defined at line 1");
  expect_error("RECTANGLE 0 0 notvisible\n", "bad.pom:1: RECTANGLE before ROOM: define the room first");
  expect_error("ROOM 10 8 1 2\nRECTANGLE 1 0 notvisible\n",
               "bad.pom:2: RECTANGLE: camera 1 out of range [0, 1)");
  expect_error("ROOM 10 8 1 2\nRECTANGLE 0 2 notvisible\n",
               "bad.pom:2: RECTANGLE: location 2 out of range [0, 2)");
  expect_error("ROOM 10 8 1 2\n# ok\nRECTANGLE 0 0 0 0 10 7\n",
               "bad.pom:3: RECTANGLE: rectangle out of the 10x8 view");
  expect_error("ROOM 10 8 1 2\nRECTANGLE 0 0 5 0 4 7\n",
               "bad.pom:2: RECTANGLE: empty rectangle (xmax < xmin or ymax < ymin); use notvisible");
  expect_error("ROOM 10 8 1 2\nRECTANGLE 0 0 1 2 3\n",
               "bad.pom:2: RECTANGLE: missing parameter (usage: RECTANGLE <camera> <location> <xmin> "
               "<ymin> <xmax> <ymax> | notvisible)");
  expect_error("PRIOR 1.5\n", "bad.pom:1: PRIOR must be in (0, 1), got 1.5");
  expect_error("PRIOR abc\n", "bad.pom:1: PRIOR value: expected a finite number, got 'abc'");
  expect_error("PROBA_IGNORED 0.9 0.8\n",
               "bad.pom:1: PROBA_IGNORED: unexpected '0.8' (usage: PROBA_IGNORED <number>)");
  expect_error("MAX_NB_SOLVER_ITERATIONS 0\n", "bad.pom:1: MAX_NB_SOLVER_ITERATIONS must be at least 1, got 0");
  expect_error("RESULT_FORMAT out-%d.dat\n",
               "bad.pom:1: RESULT_FORMAT: unknown format type '%d' in 'out-%d.dat' (only %c camera, %f "
               "frame, %i iteration)");
  expect_error("INPUT_VIEW_FORMAT \"unterminated\n", "bad.pom:1: unterminated quoted string");
  expect_error("PROCESS 0 10\n", "bad.pom:1: PROCESS before ROOM: define the room first");
  expect_error("ROOM 10 8 1 2\nPROCESS 0\n",
               "bad.pom:2: PROCESS: missing parameter (usage: PROCESS <first frame> <number of frames>)");
  expect_error("ROOM 10 8 1 2\nFOO 1\n", "bad.pom:2: unknown keyword 'FOO'");
}

// Found by the fuzzer (tests/pomfile/fuzz_pom.cpp): ROOM alone allocates
// every rectangle, and accepted up to 1e8 of them (1.6 GB from a 20-byte
// line; 1.3 million took the fuzzer's round trip past 10 s). Now 1e7.
TEST(PomFile, RoomWithTooManyRectanglesIsRefusedBeforeAllocating) {
  expect_error("ROOM 160 120 3 4000000\n",
               "bad.pom:1: ROOM: 3 cameras x 4000000 locations is more than 10000000 rectangles");
  expect_error("ROOM 160 120 100 1000000\n",
               "bad.pom:1: ROOM: 100 cameras x 1000000 locations is more than 10000000 rectangles");
  auto ok = parse_pom("ROOM 160 120 2 1332\n", "ok.pom");
  ASSERT_TRUE(ok.ok()) << ok.error();
  EXPECT_EQ(ok->rectangles.at(1).size(), 1332u);
}

TEST(PomFile, UnreadableFileIsNamed) {
  auto p = read_pom_file("/nonexistent/dir/x.pom");
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.error(), "/nonexistent/dir/x.pom: cannot open for reading");
}

}  // namespace
}  // namespace pomnet
