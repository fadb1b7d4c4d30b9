#include <gtest/gtest.h>

#include <sstream>

#include "pomnet/metrics/csv.hpp"

namespace pomnet::metrics {
namespace {

Result<GroundTruth> truth(const std::string& text) {
  std::istringstream in(text);
  return parse_truth(in, "gt.csv");
}

TEST(TruthCsv, ParsesFramesSortedWithEmptyFramesAndComments) {
  auto gt = truth(
      "# simulated\n"
      "frame,time_ns,person,tag,x,y\n"
      "\n"
      "1,1040,alice,11,1.5,2.25\r\n"
      "0,1000,alice,11,1.0,2.0\n"
      "0,1000,bob,,3,4\n"
      "2,1080,,,,\n");
  ASSERT_TRUE(gt.ok()) << gt.error();
  ASSERT_EQ(gt->frames.size(), 3u);
  EXPECT_EQ(gt->frames[0].frame, 0);
  EXPECT_EQ(gt->frames[0].time_ns, 1000);
  ASSERT_EQ(gt->frames[0].points.size(), 2u);
  EXPECT_EQ(gt->frames[0].points[1].person, "bob");
  EXPECT_EQ(gt->frames[0].points[1].tag, "");
  EXPECT_DOUBLE_EQ(gt->frames[1].points[0].pos.y, 2.25);
  EXPECT_TRUE(gt->frames[2].points.empty());
  EXPECT_EQ(gt->point_count(), 3u);
}

TEST(TruthCsv, ErrorsNameFileLineAndField) {
  auto bad_header = truth("frame,time,person,tag,x,y\n");
  ASSERT_FALSE(bad_header.ok());
  EXPECT_NE(bad_header.error().find("gt.csv:1: expected the header line"), std::string::npos)
      << bad_header.error();

  auto bad_x = truth("frame,time_ns,person,tag,x,y\n0,0,a,1,0,0\n# c\n1,40,a,1,abc,0\n");
  ASSERT_FALSE(bad_x.ok());
  EXPECT_EQ(bad_x.error(), "gt.csv:4: field 'x' is not a finite number: 'abc'");

  auto fields = truth("frame,time_ns,person,tag,x,y\n0,0,a,1,0\n");
  ASSERT_FALSE(fields.ok());
  EXPECT_EQ(fields.error(), "gt.csv:2: expected 6 fields, found 5");

  auto twice = truth("frame,time_ns,person,tag,x,y\n0,0,a,1,0,0\n0,0,a,1,1,1\n");
  ASSERT_FALSE(twice.ok());
  EXPECT_EQ(twice.error(), "gt.csv:3: person 'a' appears twice in frame 0");

  auto time = truth("frame,time_ns,person,tag,x,y\n0,0,a,1,0,0\n0,5,b,2,1,1\n");
  ASSERT_FALSE(time.ok());
  EXPECT_EQ(time.error(), "gt.csv:3: frame 0 has time_ns 5 here but 0 on line 2");

  auto frame = truth("frame,time_ns,person,tag,x,y\n1.5,0,a,1,0,0\n");
  ASSERT_FALSE(frame.ok());
  EXPECT_EQ(frame.error(), "gt.csv:2: field 'frame' is not an integer: '1.5'");

  auto inf = truth("frame,time_ns,person,tag,x,y\n1,0,a,1,inf,0\n");
  EXPECT_FALSE(inf.ok());

  auto empty = truth("");
  ASSERT_FALSE(empty.ok());
  EXPECT_NE(empty.error().find("empty file"), std::string::npos);
}

TEST(DetectionsCsv, ParsesAndChecks) {
  std::istringstream good(
      "frame,time_ns,x,y,p,tag\n3,120,1.0,2.0,0.75,17\n,160,1,2,,\n");
  auto d = parse_detections(good, "det.csv");
  ASSERT_TRUE(d.ok()) << d.error();
  ASSERT_EQ(d->size(), 2u);
  EXPECT_EQ((*d)[0].frame, 3);
  EXPECT_DOUBLE_EQ((*d)[0].p, 0.75);
  EXPECT_EQ((*d)[0].tag, "17");
  EXPECT_EQ((*d)[1].frame, -1);
  EXPECT_DOUBLE_EQ((*d)[1].p, 1.0);

  std::istringstream bad_p("frame,time_ns,x,y,p,tag\n3,120,1.0,2.0,1.5,\n");
  auto e = parse_detections(bad_p, "det.csv");
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.error(), "det.csv:2: field 'p' is outside [0, 1]");
  std::istringstream no_y("frame,time_ns,x,y,p,tag\n3,120,1.0,,1,\n");
  auto f = parse_detections(no_y, "det.csv");
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.error(), "det.csv:2: field 'y' is empty");
}

TEST(UwbCsv, ParsesAndChecks) {
  std::istringstream good("tag,time_ns,x,y,z,sigma\n101,1700000000000000000,1.25,2.5,1.1,0.15\n");
  auto u = parse_uwb_log(good, "uwb.csv");
  ASSERT_TRUE(u.ok()) << u.error();
  ASSERT_EQ(u->size(), 1u);
  EXPECT_EQ((*u)[0].time_ns, 1700000000000000000);
  EXPECT_DOUBLE_EQ((*u)[0].sigma, 0.15);
  std::istringstream neg("tag,time_ns,x,y,z,sigma\n101,1,1,2,1,-0.1\n");
  auto n = parse_uwb_log(neg, "uwb.csv");
  ASSERT_FALSE(n.ok());
  EXPECT_EQ(n.error(), "uwb.csv:2: field 'sigma' is negative");
}

TEST(Csv, WritersRoundTrip) {
  std::ostringstream t;
  t << kTruthHeader << '\n';
  write_truth_row(t, 4, 160, TruthPoint{"p1", "9", {1.23456, -0.5}});
  std::istringstream tin(t.str());
  auto gt = parse_truth(tin, "x");
  ASSERT_TRUE(gt.ok()) << gt.error();
  EXPECT_NEAR(gt->frames[0].points[0].pos.x, 1.2346, 1e-12);

  std::ostringstream u;
  u << kUwbHeader << '\n';
  write_uwb_row(u, UwbSample{"9", 77, 1, 2, 3, 0.25});
  std::istringstream uin(u.str());
  auto log = parse_uwb_log(uin, "x");
  ASSERT_TRUE(log.ok()) << log.error();
  EXPECT_EQ((*log)[0].time_ns, 77);

  std::ostringstream d;
  d << kDetectionsHeader << '\n';
  write_detection_row(d, Detection{-1, 5, {1, 2}, 0.5, ""});
  std::istringstream din(d.str());
  auto dets = parse_detections(din, "x");
  ASSERT_TRUE(dets.ok()) << dets.error();
  EXPECT_EQ((*dets)[0].frame, -1);
}

TEST(Csv, MissingFileIsNamed) {
  auto r = read_truth_file("/nonexistent/gt.csv");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error(), "/nonexistent/gt.csv: cannot open for reading");
}

}  // namespace
}  // namespace pomnet::metrics
