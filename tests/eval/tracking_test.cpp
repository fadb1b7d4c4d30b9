// Tracking metrics on hand-made truths: CLEAR MOT, IDF1, tag-id accuracy,
// the tracks CSV and the table.
#include "pomnet/metrics/tracking.hpp"

#include <gtest/gtest.h>

#include <sstream>

#include "pomnet/metrics/csv.hpp"
#include "pomnet/metrics/report.hpp"

namespace pomnet::metrics {
namespace {

constexpr int kFrames = 20;

// Two people for 20 frames: a (tag A) walking along x from (0, 0), b (tag B)
// standing at (5, 5).
Point2 pos_a(int f) { return {0.1 * f, 0.0}; }
Point2 pos_b(int) { return {5.0, 5.0}; }

GroundTruth two_people() {
  GroundTruth gt;
  for (int f = 0; f < kFrames; ++f) {
    gt.frames.push_back(TruthFrame{f, f * 40, {{"a", "A", pos_a(f)}, {"b", "B", pos_b(f)}}});
  }
  return gt;
}

TrackPoint row(int f, std::string track, Point2 p, std::string tag = "",
               TrackPointState s = TrackPointState::Confirmed) {
  return TrackPoint{f, f * 40, std::move(track), p, std::move(tag), s};
}

MotScore score(const std::vector<TrackPoint>& tracks, double radius = 0.5,
               TrackEvalOptions options = {}) {
  options.radii_m = {radius};
  auto r = evaluate_tracks(two_people(), tracks, options);
  EXPECT_TRUE(r.ok()) << r.error();
  return r.ok() && !r->scores.empty() ? r->scores[0] : MotScore{};
}

TEST(TrackMetrics, PerfectTrackerScoresFull) {
  std::vector<TrackPoint> t;
  for (int f = 0; f < kFrames; ++f) {
    t.push_back(row(f, "1", pos_a(f), "A"));
    t.push_back(row(f, "2", pos_b(f), "B"));
  }
  const MotScore s = score(t);
  EXPECT_EQ(s.tp, 40);
  EXPECT_EQ(s.fp, 0);
  EXPECT_EQ(s.fn, 0);
  EXPECT_EQ(s.id_switches, 0);
  EXPECT_EQ(s.fragmentations, 0);
  EXPECT_DOUBLE_EQ(s.mota, 1.0);
  EXPECT_DOUBLE_EQ(s.motp_m, 0.0);
  EXPECT_DOUBLE_EQ(s.idf1, 1.0);
  EXPECT_DOUBLE_EQ(s.idp, 1.0);
  EXPECT_DOUBLE_EQ(s.idr, 1.0);
  EXPECT_EQ(s.mostly_tracked, 2);
  EXPECT_DOUBLE_EQ(s.tag_accuracy, 1.0);
  EXPECT_DOUBLE_EQ(s.tag_coverage, 1.0);
}

TEST(TrackMetrics, OneIdSwitchHalfway) {
  // a is followed by track 1 for frames 0-9, then by a new track 3.
  std::vector<TrackPoint> t;
  for (int f = 0; f < kFrames; ++f) {
    t.push_back(row(f, f < 10 ? "1" : "3", pos_a(f)));
    t.push_back(row(f, "2", pos_b(f)));
  }
  const MotScore s = score(t);
  EXPECT_EQ(s.id_switches, 1);
  EXPECT_EQ(s.fragmentations, 0);
  EXPECT_DOUBLE_EQ(s.mota, 1.0 - 1.0 / 40.0);
  // By hand: a's 20 frames go to track 1 (10) or 3 (10), b's 20 to track 2:
  // IDTP = 30 of 40 truth and 40 track points.
  EXPECT_EQ(s.idtp, 30);
  EXPECT_EQ(s.idfn, 10);
  EXPECT_EQ(s.idfp, 10);
  EXPECT_DOUBLE_EQ(s.idf1, 2.0 * 30 / 80);
  EXPECT_DOUBLE_EQ(s.idp, 0.75);
  EXPECT_DOUBLE_EQ(s.idr, 0.75);
}

TEST(TrackMetrics, TwoTracksExchangingTheirPeopleAreTwoSwitches) {
  std::vector<TrackPoint> t;
  for (int f = 0; f < kFrames; ++f) {
    t.push_back(row(f, f < 10 ? "1" : "2", pos_a(f)));
    t.push_back(row(f, f < 10 ? "2" : "1", pos_b(f)));
  }
  const MotScore s = score(t);
  EXPECT_EQ(s.id_switches, 2);
  EXPECT_DOUBLE_EQ(s.mota, 1.0 - 2.0 / 40.0);
  EXPECT_EQ(s.idtp, 20);
  EXPECT_DOUBLE_EQ(s.idf1, 0.5);
}

TEST(TrackMetrics, AGapInTheTrackIsAFragmentation) {
  // No track on a in frames 5-7; the same track resumes.
  std::vector<TrackPoint> t;
  for (int f = 0; f < kFrames; ++f) {
    if (f < 5 || f > 7) t.push_back(row(f, "1", pos_a(f)));
    t.push_back(row(f, "2", pos_b(f)));
  }
  MotScore s = score(t);
  EXPECT_EQ(s.fragmentations, 1);
  EXPECT_EQ(s.id_switches, 0);
  EXPECT_EQ(s.fn, 3);
  EXPECT_DOUBLE_EQ(s.mota, 1.0 - 3.0 / 40.0);
  EXPECT_EQ(s.idtp, 37);
  EXPECT_DOUBLE_EQ(s.idf1, 2.0 * 37 / (40 + 37));
  // Resumed by another track: a fragmentation and an ID switch.
  for (auto& r : t) {
    if (r.track == "1" && r.frame > 7) r.track = "3";
  }
  s = score(t);
  EXPECT_EQ(s.fragmentations, 1);
  EXPECT_EQ(s.id_switches, 1);
  // A track that ends for good is no fragmentation.
  std::vector<TrackPoint> ends;
  for (int f = 0; f < kFrames; ++f) {
    if (f < 12) ends.push_back(row(f, "1", pos_a(f)));
    ends.push_back(row(f, "2", pos_b(f)));
  }
  s = score(ends);
  EXPECT_EQ(s.fragmentations, 0);
  EXPECT_EQ(s.fn, 8);
  EXPECT_EQ(s.partially_tracked, 1);
  EXPECT_EQ(s.mostly_tracked, 1);
}

TEST(TrackMetrics, KeepsThePreviousCorrespondenceWhileWithinTheRadius) {
  // Track 1 follows a 0.4 m off; from frame 5 track 2 sits right on a. The
  // correspondence a-1 is kept (no switch); track 2 is a false positive.
  std::vector<TrackPoint> t;
  for (int f = 0; f < kFrames; ++f) {
    t.push_back(row(f, "1", {pos_a(f).x + 0.4, 0.0}));
    if (f >= 5) t.push_back(row(f, "2", {pos_a(f).x + 0.05, 0.0}));
    t.push_back(row(f, "9", pos_b(f)));
  }
  const MotScore s = score(t);
  EXPECT_EQ(s.id_switches, 0);
  EXPECT_EQ(s.tp, 40);
  EXPECT_EQ(s.fp, 15);
  EXPECT_NEAR(s.motp_m, 0.4 * 20 / 40, 1e-9);
}

TEST(TrackMetrics, RadiusDecidesWhatMatches) {
  std::vector<TrackPoint> t;
  for (int f = 0; f < kFrames; ++f) {
    t.push_back(row(f, "1", {pos_a(f).x, 0.7}));
    t.push_back(row(f, "2", pos_b(f)));
  }
  TrackEvalOptions o;
  auto r = evaluate_tracks(two_people(), t, o);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->scores.size(), 2u);
  EXPECT_EQ(r->scores[0].radius_m, 0.5);
  EXPECT_EQ(r->scores[0].fn, 20);
  EXPECT_EQ(r->scores[0].fp, 20);
  EXPECT_EQ(r->scores[0].mostly_lost, 1);
  EXPECT_EQ(r->scores[1].fn, 0);
  EXPECT_NEAR(r->scores[1].motp_m, 0.35, 1e-9);
  o.radii_m = {0.0};
  EXPECT_FALSE(evaluate_tracks(two_people(), t, o).ok());
}

TEST(TrackMetrics, TagAccuracyCountsBoundMatchedFrames) {
  // a's track: no tag in frames 0-4, the wrong tag in 5-9, its tag after.
  std::vector<TrackPoint> t;
  for (int f = 0; f < kFrames; ++f) {
    t.push_back(row(f, "1", pos_a(f), f < 5 ? "" : (f < 10 ? "B" : "A")));
    t.push_back(row(f, "2", pos_b(f), "B"));
  }
  const MotScore s = score(t);
  EXPECT_EQ(s.tag_bound, 35);
  EXPECT_EQ(s.tag_correct, 30);
  EXPECT_DOUBLE_EQ(s.tag_accuracy, 30.0 / 35.0);
  EXPECT_DOUBLE_EQ(s.tag_coverage, 35.0 / 40.0);
}

TEST(TrackMetrics, LostAndTentativeRowsOnlyOnRequestAndOtherFramesIgnored) {
  std::vector<TrackPoint> t;
  for (int f = 0; f < kFrames; ++f) {
    t.push_back(
        row(f, "1", pos_a(f), "", f < 2 ? TrackPointState::Tentative : TrackPointState::Confirmed));
    t.push_back(
        row(f, "2", pos_b(f), "", f >= 15 ? TrackPointState::Lost : TrackPointState::Confirmed));
  }
  t.push_back(row(99, "1", pos_a(0)));  // no such truth frame
  auto r = evaluate_tracks(two_people(), t, TrackEvalOptions{});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->ignored_points, 2 + 5 + 1);
  EXPECT_EQ(r->track_points, 40 - 7);
  EXPECT_EQ(r->scores[0].fn, 7);
  TrackEvalOptions all;
  all.include_lost = true;
  all.include_tentative = true;
  r = evaluate_tracks(two_people(), t, all);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->ignored_points, 1);
  EXPECT_DOUBLE_EQ(r->scores[0].mota, 1.0);
  EXPECT_EQ(r->people, 2);
  EXPECT_EQ(r->tracks, 2);
  EXPECT_EQ(r->frames, kFrames);
}

TEST(TracksCsv, RoundTripAndErrors) {
  std::ostringstream out;
  out << kTracksHeader << '\n';
  write_track_row(out, row(3, "17", {1.25, 2.5}, "A", TrackPointState::Lost));
  write_track_row(out, row(3, "18", {4, 5}));
  std::istringstream in(out.str() + "4,160,17,1,2,,\n");
  auto t = parse_tracks(in, "t.csv");
  ASSERT_TRUE(t.ok()) << t.error();
  ASSERT_EQ(t->size(), 3u);
  EXPECT_EQ((*t)[0].frame, 3);
  EXPECT_EQ((*t)[0].time_ns, 120);
  EXPECT_EQ((*t)[0].track, "17");
  EXPECT_DOUBLE_EQ((*t)[0].pos.x, 1.25);
  EXPECT_EQ((*t)[0].tag, "A");
  EXPECT_EQ((*t)[0].state, TrackPointState::Lost);
  EXPECT_EQ((*t)[1].tag, "");
  EXPECT_EQ((*t)[2].state, TrackPointState::Confirmed);  // empty state
  auto parse = [](const std::string& text) {
    std::istringstream s(text);
    return parse_tracks(s, "t.csv");
  };
  auto bad_state = parse("frame,time_ns,track,x,y,tag,state\n1,40,3,1,1,,gone\n");
  ASSERT_FALSE(bad_state.ok());
  EXPECT_NE(bad_state.error().find("t.csv:2: field 'state'"), std::string::npos)
      << bad_state.error();
  auto twice = parse("frame,time_ns,track,x,y,tag,state\n1,40,3,1,1,,\n1,40,3,2,2,,\n");
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(twice.error().find("t.csv:3: track '3' appears twice in frame 1"), std::string::npos)
      << twice.error();
  EXPECT_FALSE(parse("frame,time_ns,track,x,y,tag,state\n1,40,,1,1,,\n").ok());
  EXPECT_FALSE(parse("frame,time_ns,track,x,y,tag\n").ok());
}

TEST(TracksReport, TableAndCsvHaveTheMotIdAndTagRows) {
  std::vector<TrackPoint> t;
  for (int f = 0; f < kFrames; ++f) {
    t.push_back(row(f, f < 10 ? "1" : "3", pos_a(f), "A"));
    t.push_back(row(f, "2", pos_b(f)));
  }
  auto r = evaluate_tracks(two_people(), t, TrackEvalOptions{});
  ASSERT_TRUE(r.ok());
  r->label = "tracker";
  const std::string table = format_tracks_table({*r});
  for (const char* s : {"tracker", "CLEAR MOT, matching within 0.5 m", "within 1 m", "MOTA [%]",
                        "MOTP [m]", "ID switches", "fragmentations", "IDF1 [%]", "IDP [%]",
                        "IDR [%]", "tag accuracy [%]", "tag coverage [%]"}) {
    EXPECT_NE(table.find(s), std::string::npos) << s << "\n" << table;
  }
  const auto line = table.substr(table.find("MOTA [%]"),
                                 table.find('\n', table.find("MOTA [%]")) - table.find("MOTA [%]"));
  EXPECT_NE(line.find("97.5"), std::string::npos) << line;
  const std::string csv = format_tracks_csv({*r});
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "metric,tracker");
  EXPECT_NE(csv.find("\nid_switches@0.5,1\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\nidf1@0.5,0.7500\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\nmota@1,0.9750\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\ntag_accuracy@0.5,1.0000\n"), std::string::npos) << csv;
}

}  // namespace
}  // namespace pomnet::metrics
