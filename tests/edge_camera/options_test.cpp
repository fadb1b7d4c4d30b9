#include "pomnet/edge_camera/options.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace pomnet::edge_camera {
namespace {

Result<AppOptions> parse(const std::vector<const char*>& args) {
  std::vector<const char*> argv{"pomnet-edge-camera"};
  argv.reserve(args.size() + 1);
  for (const char* a : args) argv.push_back(a);
  return parse_args(static_cast<int>(argv.size()), argv.data());
}

TEST(Options, FullCommandLine) {
  auto o = parse({"--room", "r.textproto", "--camera", "cam1", "--source", "rtsp://cam/x", "--profile", "p.xml",
                  "--domain", "17", "--subtractor", "knn", "--history", "200", "--learning-rate", "0.01",
                  "--warmup", "10", "--process-size", "half", "--open", "0", "--close", "7", "--min-blob-area",
                  "30", "--once", "100", "--write-masks", "/tmp/m", "--start-time", "1700000000.5", "--rate",
                  "0", "--fps", "12.5"});
  ASSERT_TRUE(o.ok()) << o.error();
  EXPECT_EQ(o->room_file, "r.textproto");
  EXPECT_EQ(o->camera_id, "cam1");
  EXPECT_EQ(o->source_spec.kind, SourceKind::kNetworkStream);
  EXPECT_EQ(o->domain_id, 17);
  EXPECT_EQ(o->pipeline.subtractor, Subtractor::kKnn);
  EXPECT_EQ(o->pipeline.history, 200);
  EXPECT_DOUBLE_EQ(o->pipeline.learning_rate, 0.01);
  EXPECT_EQ(o->pipeline.warmup_frames, 10);
  EXPECT_EQ(o->pipeline.processing_size, ProcessingSize::kHalf);
  EXPECT_EQ(o->pipeline.open_size, 0);
  EXPECT_EQ(o->pipeline.close_size, 7);
  EXPECT_EQ(o->pipeline.min_blob_area, 30);
  EXPECT_EQ(o->once, 100u);
  EXPECT_EQ(o->write_masks, "/tmp/m");
  EXPECT_EQ(*o->start_time_ns, 1'700'000'000'500'000'000);
  EXPECT_EQ(o->rate, 0);
  EXPECT_EQ(o->fps, 12.5);
}

TEST(Options, HelpDocumentsEveryOption) {
  auto o = parse({"--help"});
  ASSERT_TRUE(o.ok());
  EXPECT_TRUE(o->help);
  for (const char* opt : {"--room", "--camera", "--source", "--profile", "--profile-name", "--domain", "--node",
                          "--no-publish", "--start-time", "--fps", "--rate", "--reconnect-max", "--subtractor",
                          "--history", "--threshold", "--learning-rate", "--warmup", "--process-size", "--open",
                          "--close", "--min-blob-area", "--no-undistort", "--once", "--write-masks",
                          "--write-overlay", "--log-level", "--help", "Exit codes"}) {
    EXPECT_NE(std::string_view(kHelpText).find(opt), std::string_view::npos) << opt;
  }
}

TEST(Options, BadCommandLinesGiveOneLine) {
  const std::vector<std::pair<std::vector<const char*>, std::string>> cases = {
      {{"--camera", "c", "--source", "x.avi"}, "--room"},
      {{"--room", "r", "--source", "x.avi"}, "--camera"},
      {{"--room", "r", "--camera", "c"}, "--source"},
      {{"--room", "r", "--camera", "c", "--source", "gopher://x"}, "unsupported URL scheme"},
      {{"--room", "r", "--camera", "c", "--source", "x.avi", "--domain", "300"}, "--domain"},
      {{"--room", "r", "--camera", "c", "--source", "x.avi", "--subtractor", "gmg"}, "--subtractor"},
      {{"--room", "r", "--camera", "c", "--source", "x.avi", "--once", "0"}, "--once"},
      {{"--room", "r", "--camera", "c", "--source", "x.avi", "--bogus"}, "unknown option \"--bogus\""},
      {{"--room", "r", "--camera", "c", "--source", "x.avi", "--history"}, "missing value"},
      {{"--room", "r", "--camera", "c", "--source", "x.avi", "--start-time", "yesterday"}, "--start-time"},
  };
  for (const auto& [args, want] : cases) {
    auto o = parse(args);
    ASSERT_FALSE(o.ok()) << want;
    EXPECT_NE(o.error().find(want), std::string::npos) << o.error();
    EXPECT_EQ(o.error().find('\n'), std::string::npos);
  }
}

TEST(Options, StartTimeForms) {
  EXPECT_EQ(*parse_start_time("12ns"), 12);
  EXPECT_EQ(*parse_start_time("2"), 2 * kNsPerSecond);
  EXPECT_FALSE(parse_start_time("-1").ok());
  EXPECT_FALSE(parse_start_time("1e30").ok());
}

}  // namespace
}  // namespace pomnet::edge_camera
