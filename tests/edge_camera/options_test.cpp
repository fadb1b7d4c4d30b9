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

TEST(Options, FrontEndsAndBackgroundOptions) {
  auto o = parse({"--room", "r", "--camera", "c", "--source", "x.avi", "--front-end", "dnn+bgsub", "--dnn-model",
                  "m.onnx", "--dnn-size", "416x320", "--dnn-layout", "yolov8", "--dnn-threshold", "0.5",
                  "--dnn-nms", "0.6", "--dnn-class", "2", "--detect-scale", "2", "--detect-every", "3",
                  "--box-margin", "0.2", "--hog-threshold", "0.7", "--shadow-ratio", "0.45,0.9",
                  "--shadow-chroma", "0.05", "--no-gain-compensation", "--still-seconds", "30",
                  "--lighting-share", "0.5", "--lighting-gain", "0.3", "--relearn-seconds", "2"});
  ASSERT_TRUE(o.ok()) << o.error();
  const PipelineOptions& p = o->pipeline;
  EXPECT_EQ(p.front_end, FrontEnd::kDnnBgsub);
  EXPECT_EQ(p.dnn_model, "m.onnx");
  EXPECT_EQ(p.dnn_width, 416);
  EXPECT_EQ(p.dnn_height, 320);
  EXPECT_EQ(p.dnn_layout, DnnLayout::kYoloV8);
  EXPECT_DOUBLE_EQ(p.dnn_threshold, 0.5);
  EXPECT_DOUBLE_EQ(p.dnn_nms, 0.6);
  EXPECT_EQ(p.dnn_class, 2);
  EXPECT_DOUBLE_EQ(p.detect_scale, 2);
  EXPECT_EQ(p.detect_every, 3);
  EXPECT_DOUBLE_EQ(p.box_margin, 0.2);
  EXPECT_DOUBLE_EQ(p.hog_threshold, 0.7);
  EXPECT_DOUBLE_EQ(p.shadow_ratio_min, 0.45);
  EXPECT_DOUBLE_EQ(p.shadow_ratio_max, 0.9);
  EXPECT_DOUBLE_EQ(p.shadow_chroma, 0.05);
  EXPECT_FALSE(p.gain_compensation);
  EXPECT_DOUBLE_EQ(p.still_seconds, 30);
  EXPECT_DOUBLE_EQ(p.lighting_share, 0.5);
  EXPECT_DOUBLE_EQ(p.lighting_gain, 0.3);
  EXPECT_DOUBLE_EQ(p.relearn_seconds, 2);
  EXPECT_TRUE(validate(p).ok());
  // --dnn-size N is NxN; the default front end is bgsub.
  o = parse({"--room", "r", "--camera", "c", "--source", "x.avi", "--dnn-size", "320"});
  ASSERT_TRUE(o.ok()) << o.error();
  EXPECT_EQ(o->pipeline.dnn_width, 320);
  EXPECT_EQ(o->pipeline.dnn_height, 320);
  EXPECT_EQ(o->pipeline.front_end, FrontEnd::kBgsub);
}

TEST(Options, HelpDocumentsEveryOption) {
  auto o = parse({"--help"});
  ASSERT_TRUE(o.ok());
  EXPECT_TRUE(o->help);
  const std::string help = help_text();
  EXPECT_EQ(o->help_output, help);
  for (const char* opt : {"--room", "--camera", "--source", "--profile", "--profile-name", "--domain", "--node",
                          "--no-publish", "--start-time", "--fps", "--rate", "--reconnect-max", "--subtractor",
                          "--history", "--threshold", "--learning-rate", "--warmup", "--process-size", "--open",
                          "--close", "--min-blob-area", "--no-undistort", "--once", "--write-masks",
                          "--write-overlay", "--log-level", "--help", "Exit codes", "--front-end", "hog+bgsub",
                          "dnn+bgsub", "--shadow-ratio", "--shadow-chroma", "--no-gain-compensation",
                          "--still-seconds", "--lighting-share", "--lighting-gain", "--relearn-seconds",
                          "--detect-scale", "--detect-every", "--box-margin", "--hog-threshold", "--dnn-model",
                          "--dnn-size", "--dnn-layout", "[1, N, 4+1+C]", "[1, 4+C, N]", "--dnn-threshold",
                          "--dnn-nms", "--dnn-class", "lighting_changes", "dropped_lighting_change"}) {
    EXPECT_NE(help.find(opt), std::string::npos) << opt;
  }
  // Defaults come from the option table.
  for (const char* with_default : {"(default 100)", "(default 25)", "(default mog2)", "(default bgsub)",
                                   "(default 0.5,0.95)", "(default 640x640)", "(default auto)", "(default info)",
                                   "(default 8)", "(default 60)"}) {
    EXPECT_NE(help.find(with_default), std::string::npos) << with_default << "\n" << help;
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
      {{"--room", "r", "--camera", "c", "--source", "x.avi", "--bogus"}, "--bogus"},
      {{"--room", "r", "--camera", "c", "--source", "x.avi", "--history"}, "--history needs a value"},
      {{"--room", "r", "--camera", "c", "--source", "x.avi", "--start-time", "yesterday"}, "--start-time"},
      {{"--room", "r", "--camera", "c", "--source", "x.avi", "--front-end", "yolo"}, "--front-end"},
      {{"--room", "r", "--camera", "c", "--source", "x.avi", "--front-end", "dnn"}, "--dnn-model"},
      {{"--room", "r", "--camera", "c", "--source", "x.avi", "--shadow-ratio", "0.9,0.4"}, "--shadow-ratio"},
      {{"--room", "r", "--camera", "c", "--source", "x.avi", "--shadow-ratio", "0.5"}, "--shadow-ratio"},
      {{"--room", "r", "--camera", "c", "--source", "x.avi", "--lighting-share", "2"}, "--lighting-share"},
      {{"--room", "r", "--camera", "c", "--source", "x.avi", "--dnn-size", "10x10"}, "--dnn-size"},
      {{"--room", "r", "--camera", "c", "--source", "x.avi", "--dnn-layout", "v9"}, "--dnn-layout"},
      {{"--room", "r", "--camera", "c", "--source", "x.avi", "--detect-every", "0"}, "--detect-every"},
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
