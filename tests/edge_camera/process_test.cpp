// End-to-end: the real pomnet-edge-camera on the simulator's colour video,
// its silhouettes received by a real DDS subscriber in this process (loopback
// profile, a domain of its own), compared with the simulator's ideal masks.
// Also: exit codes and one-line errors on bad input, SIGTERM, source end.

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "pomnet/dds/endpoint.hpp"
#include "pomnet/dds/participant.hpp"
#include "pomnet/clock.hpp"
#include "pomnet/dds/partition.hpp"
#include "pomnet/edge_camera/options.hpp"
#include "pomnet/rle_cv.hpp"
#include "test_util.hpp"
#include "../support/test_domain.hpp"
#include "../support/wait.hpp"

namespace pomnet::edge_camera {
namespace {

const std::string kSource = POMNET_SOURCE_DIR;
const std::string kRoom = kSource + "/deploy/rooms/paper-room.textproto";
const std::string kProfile = kSource + "/tests/edge_camera/fast_discovery.xml";

// A child process with stdout+stderr in a file.
struct Child {
  pid_t pid = -1;
  std::string log;
};

Child spawn(const std::vector<std::string>& args, const std::string& log) {
  Child c;
  c.log = log;
  c.pid = ::fork();
  if (c.pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return c;
}

// The exit code, or -1 on timeout (the child is then killed), -2 on a signal.
int wait_exit(pid_t pid, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  int status = 0;
  while (std::chrono::steady_clock::now() < end) {
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : -2;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  return -1;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int run(const std::vector<std::string>& args, std::string* output) {
  const std::string log = testing::temp_dir("run") / "log.txt";
  Child c = spawn(args, log);
  const int rc = wait_exit(c.pid, std::chrono::seconds(60));
  if (output) *output = read_file(log);
  return rc;
}

// The simulator's output, made once for the suite.
class SimVideo : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = testing::temp_dir("sim").string();
    std::string out;
    sim_rc_ = run({POMNET_EXE, "sim", kSource + "/deploy/scenarios/paper.textproto", "--out", dir_, "--duration",
                   "4", "--quiet"},
                  &out);
    sim_log_ = out;
    std::ifstream frames(dir_ + "/frames.csv");
    std::string line;
    std::getline(frames, line);  // header
    while (std::getline(frames, line)) {
      const auto comma = line.find(',');
      if (comma != std::string::npos) times_.push_back(std::stoll(line.substr(comma + 1)));
    }
  }
  void SetUp() override {
    ASSERT_EQ(sim_rc_, 0) << sim_log_;
    ASSERT_GE(times_.size(), 100u) << dir_ + "/frames.csv";
  }
  static std::string dir_, sim_log_;
  static int sim_rc_;
  static std::vector<TimeNs> times_;
};
std::string SimVideo::dir_, SimVideo::sim_log_;
int SimVideo::sim_rc_ = -1;
std::vector<TimeNs> SimVideo::times_;

int test_domain(int index = 0) { return pomnet::test::unique_domain(index); }

TEST_F(SimVideo, PublishedSilhouettesMatchTheIdealMasks) {
  dds::ParticipantOptions po;
  po.domain_id = test_domain();
  po.profile_file = kProfile;
  po.name = "edge-camera-test";
  dds::Participant participant(po);
  std::mutex mutex;
  std::vector<pomnet::Silhouette> received;
  std::map<std::string, pomnet::NodeStatus> statuses;
  dds::ReaderOptions options;
  options.partitions = {dds::partition_for_room("paper-room")};
  dds::Reader<pomnet::Silhouette> reader(participant, options,
                                         [&](const pomnet::Silhouette& s) {
                                           std::lock_guard lock(mutex);
                                           received.push_back(s);
                                         });
  dds::ReaderOptions status_options;
  status_options.qos = dds::default_reader_qos<pomnet::NodeStatus>();
  dds::Reader<pomnet::NodeStatus> status_reader(participant, status_options, [&](const pomnet::NodeStatus& s) {
    std::lock_guard lock(mutex);
    statuses[s.state()] = s;
  });

  const int warmup = 25;
  std::string log;
  const std::vector<std::string> args{EDGE_CAMERA_EXE, "--room", kRoom, "--camera", "cam0", "--source",
                                      dir_ + "/video/cam0.avi", "--profile", kProfile, "--domain",
                                      std::to_string(po.domain_id), "--rate", "1", "--warmup", std::to_string(warmup),
                                      "--start-time", std::to_string(times_[0]) + "ns"};
  const int rc = run(args, &log);
  ASSERT_EQ(rc, 0) << log;  // the source ended: exit 0 after flushing
  ASSERT_TRUE(reader.wait_for_received(1, std::chrono::seconds(2)));
  pomnet::test::wait_until_settled([&] {
    std::lock_guard lock(mutex);
    return received.size() + statuses.size();
  });

  std::lock_guard lock(mutex);
  const std::size_t expected = times_.size() - warmup;
  EXPECT_GE(received.size(), expected * 7 / 10) << "received " << received.size() << " of " << expected;
  std::uint64_t last_frame = 0;
  TimeNs last_time = 0;
  double iou_sum = 0, iou_min = 1;
  int compared = 0, good = 0;
  for (std::size_t i = 0; i < received.size(); ++i) {
    const pomnet::Silhouette& s = received[i];
    EXPECT_EQ(s.room(), "paper-room");
    EXPECT_EQ(s.camera(), "cam0");
    EXPECT_EQ(s.width(), 320);
    EXPECT_EQ(s.height(), 240);
    ASSERT_GE(s.frame_number(), static_cast<std::uint64_t>(warmup));
    ASSERT_LT(s.frame_number(), times_.size());
    if (i > 0) {
      EXPECT_GT(s.frame_number(), last_frame);
      EXPECT_GT(s.capture_time_ns(), last_time);
    }
    last_frame = s.frame_number();
    last_time = s.capture_time_ns();
    // Capture times are the simulator's frame times (same start, file fps).
    EXPECT_EQ(s.capture_time_ns(), times_[s.frame_number()]) << "frame " << s.frame_number();
    auto mask = rle::decode_mat(s.mask(), s.width(), s.height(), 255);
    ASSERT_TRUE(mask.ok()) << mask.error();
    char name[32];
    std::snprintf(name, sizeof name, "/%06llu.png", static_cast<unsigned long long>(s.frame_number()));
    const cv::Mat ideal = cv::imread(dir_ + "/masks/cam0" + name, cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(ideal.empty()) << dir_ + "/masks/cam0" + name;
    if (cv::countNonZero(ideal) < 50) continue;  // nobody in view
    const double v = testing::iou(*mask, ideal);
    iou_sum += v;
    iou_min = std::min(iou_min, v);
    good += v >= 0.7;
    ++compared;
  }
  if (!received.empty()) std::printf("received frames %llu..%llu\n", static_cast<unsigned long long>(received.front().frame_number()), static_cast<unsigned long long>(received.back().frame_number()));
  ASSERT_GT(compared, 30);
  const double mean = iou_sum / compared;
  std::printf("IoU against the ideal masks over %d frames: mean %.3f, min %.3f, %d frames >= 0.7\n", compared, mean,
              iou_min, good);
  EXPECT_GE(mean, 0.7);
  EXPECT_GE(good, compared * 8 / 10);

  // The heartbeat: running with counters, then stopped.
  ASSERT_TRUE(statuses.count("stopped")) << "no final NodeStatus";
  const pomnet::NodeStatus& st = statuses.at("stopped");
  EXPECT_EQ(st.node(), "edge-camera/paper-room/cam0");
  EXPECT_EQ(st.kind(), "edge-camera");
  std::map<std::string, std::uint64_t> counters;
  for (const auto& c : st.counters()) counters[c.name()] = c.value();
  EXPECT_EQ(counters["frames_in"], times_.size());
  EXPECT_EQ(counters["warmup"], static_cast<std::uint64_t>(warmup));
  EXPECT_EQ(counters["published"], expected);
  EXPECT_EQ(counters["dropped_corrupt_frame"], 0u);
  // Reported from the start, none in the simulator's drifting light.
  EXPECT_EQ(counters.count("lighting_changes"), 1u);
  EXPECT_EQ(counters.count("dropped_lighting_change"), 1u);
  EXPECT_EQ(counters["lighting_changes"], 0u);
  std::map<std::string, double> gauges;
  for (const auto& g : st.gauges()) gauges[g.name()] = g.value();
  EXPECT_TRUE(gauges.count("processing_ms_p99"));
  EXPECT_TRUE(statuses.count("running"));
}

TEST_F(SimVideo, SigtermStopsWithinASecond) {
  const std::string log = testing::temp_dir("sigterm") / "log.txt";
  Child c = spawn({EDGE_CAMERA_EXE, "--room", kRoom, "--camera", "cam1", "--source", dir_ + "/video/cam1.avi",
                   "--profile", kProfile, "--domain", std::to_string(test_domain(1)), "--rate", "0.5"},
                  log);
  // Its start line comes after its signal handlers are in place.
  ASSERT_TRUE(pomnet::test::wait_until([&] { return read_file(log).find(" -> room ") != std::string::npos; },
                                       std::chrono::seconds(20)))
      << read_file(log);
  ASSERT_EQ(::kill(c.pid, SIGTERM), 0);
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = wait_exit(c.pid, std::chrono::seconds(5));
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(rc, 0) << read_file(log);
  EXPECT_LT(s, 1.0) << read_file(log);
}

TEST_F(SimVideo, OnceAndDebugMasks) {
  const auto out = testing::temp_dir("once");
  std::string log;
  const int rc = run({EDGE_CAMERA_EXE, "--room", kRoom, "--camera", "cam2", "--source", dir_ + "/video/cam2.avi",
                      "--no-publish", "--once", "40", "--warmup", "30", "--rate", "0", "--write-masks",
                      (out / "m").string(), "--write-overlay", (out / "o").string()},
                     &log);
  ASSERT_EQ(rc, 0) << log;
  int masks = 0, overlays = 0;
  for (const auto& e : std::filesystem::directory_iterator(out / "m")) masks += e.is_regular_file();
  for (const auto& e : std::filesystem::directory_iterator(out / "o")) overlays += e.is_regular_file();
  EXPECT_EQ(masks, 10);
  EXPECT_EQ(overlays, 10);
  const cv::Mat m = cv::imread((out / "m" / "mask_000030.png").string(), cv::IMREAD_GRAYSCALE);
  EXPECT_EQ(m.size(), cv::Size(320, 240));
}

struct BadCase {
  std::vector<std::string> args;
  int rc;
  std::string message;
};

TEST(EdgeCameraProcess, BadInputGivesOneLineAndNonZeroExit) {
  const auto dir = testing::temp_dir("bad");
  const std::string junk = (dir / "junk.avi").string();
  std::ofstream(junk) << "not a video";
  const std::vector<BadCase> cases = {
      {{"--room", kRoom, "--camera", "cam0", "--source", "/nonexistent/clip.avi"}, kExitSource,
       "/nonexistent/clip.avi"},
      {{"--room", kRoom, "--camera", "cam0", "--source", junk}, kExitSource, "junk.avi"},
      {{"--room", kRoom, "--camera", "cam0", "--source", "/dev/video93"}, kExitSource, "/dev/video93"},
      {{"--room", kRoom, "--camera", "cam0", "--source", "ftp://camera/stream"}, kExitUsage, "unsupported URL scheme"},
      {{"--room", kRoom, "--camera", "cam0", "--source", "rtsp://:554/x"}, kExitUsage, "no host"},
      {{"--room", kRoom, "--camera", "door", "--source", junk}, kExitConfig, "\"door\": no such camera"},
      {{"--room", "/nonexistent/room.textproto", "--camera", "cam0", "--source", junk}, kExitConfig,
       "/nonexistent/room.textproto"},
      {{"--room", kRoom, "--camera", "cam0"}, kExitUsage, "--source"},
      {{"--room", kRoom, "--camera", "cam0", "--source", junk, "--warmup", "x"}, kExitUsage, "--warmup"},
  };
  for (const BadCase& c : cases) {
    std::vector<std::string> args{EDGE_CAMERA_EXE};
    args.insert(args.end(), c.args.begin(), c.args.end());
    std::string out;
    const int rc = run(args, &out);
    EXPECT_EQ(rc, c.rc) << out;
    EXPECT_NE(out.find(c.message), std::string::npos) << out;
    EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << "not one line: " << out;
  }
  std::string help;
  EXPECT_EQ(run({EDGE_CAMERA_EXE, "--help"}, &help), 0);
  EXPECT_NE(help.find("Exit codes"), std::string::npos);
}

}  // namespace
}  // namespace pomnet::edge_camera
