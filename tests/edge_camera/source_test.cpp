#include "pomnet/edge_camera/source.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "test_util.hpp"

namespace pomnet::edge_camera {
namespace {

TEST(ParseSource, Kinds) {
  auto s = parse_source("/dev/video2");
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->kind, SourceKind::kDevice);
  EXPECT_EQ(s->device_index, 2);
  EXPECT_TRUE(s->live());
  s = parse_source("0");
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->kind, SourceKind::kDevice);
  EXPECT_EQ(s->location, "/dev/video0");
  s = parse_source("rtsp://user:pw@10.0.0.7:554/axis-media/media.amp");
  ASSERT_TRUE(s.ok()) << s.error();
  EXPECT_EQ(s->kind, SourceKind::kNetworkStream);
  s = parse_source("http://192.168.0.90/axis-cgi/mjpg/video.cgi");
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->kind, SourceKind::kNetworkStream);
  s = parse_source("http://[::1]:8080/x.mjpg");
  ASSERT_TRUE(s.ok()) << s.error();
  s = parse_source("frames/img_%04d.png");
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->kind, SourceKind::kImageSequence);
  EXPECT_FALSE(s->live());
  s = parse_source("clip.avi");
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->kind, SourceKind::kVideoFile);
}

TEST(ParseSource, BadArgumentsNameTheProblem) {
  auto expect_error = [](std::string_view arg, std::string_view part) {
    auto s = parse_source(arg);
    ASSERT_FALSE(s.ok()) << arg;
    EXPECT_NE(s.error().find(part), std::string::npos) << s.error();
    EXPECT_EQ(s.error().find('\n'), std::string::npos);
  };
  expect_error("ftp://host/x", "unsupported URL scheme \"ftp\"");
  expect_error("rtsp:///path", "no host");
  expect_error("rtsp://cam:99999/x", "bad port");
  expect_error("http://cam:/x", "empty port");
  expect_error("/dev/videoX", "not a video device");
  expect_error("img_%s.png", "%d");
  expect_error("img_%d_%d.png", "%d");
  expect_error("", "empty");
}

TEST(ImageSequence, CapturesTimesSkipsCorruptFilesAndEnds) {
  const auto dir = testing::temp_dir("seq");
  for (int i = 1; i <= 5; ++i) {
    const std::string file = (dir / ("f_" + std::to_string(i) + ".png")).string();
    if (i == 3) {
      std::ofstream(file) << "not a png";
    } else {
      cv::imwrite(file, cv::Mat(24, 32, CV_8UC3, cv::Scalar(i, i, i)));
    }
  }
  SourceOptions o;
  o.start_time_ns = 1'000'000'000'000;
  o.fps = 10;
  ManualClock clock;
  auto source = make_source(*parse_source((dir / "f_%d.png").string()), o, clock);
  ASSERT_TRUE(source->open().ok());
  Frame f;
  std::vector<ReadStatus> statuses;
  std::vector<TimeNs> times;
  for (;;) {
    ReadStatus s = source->read(f);
    statuses.push_back(s);
    if (s == ReadStatus::kEnd) break;
    times.push_back(f.capture_time_ns);
    if (s == ReadStatus::kFrame) {
      EXPECT_EQ(f.image.size(), cv::Size(32, 24));
    }
  }
  ASSERT_EQ(statuses.size(), 6u);
  EXPECT_EQ(statuses[2], ReadStatus::kCorrupt);
  EXPECT_EQ(statuses[4], ReadStatus::kFrame);
  for (std::size_t i = 0; i < times.size(); ++i) {
    EXPECT_EQ(times[i], o.start_time_ns + static_cast<TimeNs>(i) * 100'000'000);
  }
  std::filesystem::remove_all(dir);
}

TEST(ImageSequence, MissingSequenceFailsToOpen) {
  ManualClock clock;
  auto source = make_source(*parse_source("/nonexistent/x_%03d.png"), {}, clock);
  Status s = source->open();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message.find("/nonexistent/x_000.png"), std::string::npos) << s.message;
}

TEST(VideoFile, ReadsFramesWithFileTimes) {
  const auto dir = testing::temp_dir("video");
  const std::string file = (dir / "clip.avi").string();
  {
    cv::VideoWriter w(file, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 20, cv::Size(64, 48));
    ASSERT_TRUE(w.isOpened());
    for (int i = 0; i < 7; ++i) w.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(10 * i, 0, 0)));
  }
  SourceOptions o;
  o.start_time_ns = 5 * kNsPerSecond;
  ManualClock clock(123);
  auto source = make_source(*parse_source(file), o, clock);
  ASSERT_TRUE(source->open().ok());
  EXPECT_DOUBLE_EQ(source->fps(), 20);
  Frame f;
  int n = 0;
  while (source->read(f) == ReadStatus::kFrame) {
    EXPECT_EQ(f.index, static_cast<std::uint64_t>(n));
    EXPECT_EQ(f.capture_time_ns, 5 * kNsPerSecond + n * 50'000'000);
    ++n;
  }
  EXPECT_EQ(n, 7);
  std::filesystem::remove_all(dir);
}

TEST(VideoFile, UnopenableFilesFailWithTheirName) {
  ManualClock clock;
  auto missing = make_source(*parse_source("/nonexistent/clip.avi"), {}, clock);
  Status s = missing->open();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message.find("/nonexistent/clip.avi"), std::string::npos);
  const auto dir = testing::temp_dir("junk");
  const std::string junk = (dir / "junk.avi").string();
  std::ofstream(junk) << "this is not a video";
  auto bad = make_source(*parse_source(junk), {}, clock);
  s = bad->open();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message.find("junk.avi"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(Device, MissingDeviceFailsToOpen) {
  ManualClock clock;
  auto source = make_source(*parse_source("/dev/video97"), {}, clock);
  Status s = source->open();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message.find("/dev/video97"), std::string::npos);
}

}  // namespace
}  // namespace pomnet::edge_camera
