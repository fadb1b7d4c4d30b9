// The room live, every process real: pomnet sim renders a few seconds of the
// paper room, four pomnet-edge-camera processes replay the videos in step into
// a pomnet-fusion-server, and the test receives the Detections over DDS. One
// edge camera is killed (SIGKILL) mid-run: Detections keep flowing from the
// three cameras left.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "Detections.h"
#include "pomnet/child_process.hpp"
#include "pomnet/clock.hpp"
#include "pomnet/dds/endpoint.hpp"
#include "pomnet/dds/participant.hpp"
#include "pomnet/dds/partition.hpp"
#include "../support/test_domain.hpp"
#include "../support/wait.hpp"

namespace pomnet {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

const std::string kRoom = POMNET_SOURCE_DIR "/deploy/rooms/paper-room.textproto";
const std::string kScenario = POMNET_SOURCE_DIR "/deploy/scenarios/paper.textproto";
const std::string kProfile = POMNET_SOURCE_DIR "/deploy/profiles/loopback.xml";
const int kDomain = pomnet::test::unique_domain();

TEST(FusionLive, KillingAnEdgeCameraLeavesDetectionsFlowing) {
  const fs::path dir = fs::temp_directory_path() / ("pomnet-live-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  {
    ChildProcess sim({POMNET_EXE, "sim", kScenario, "--out", (dir / "sim").string(), "--duration", "6",
                      "--no-masks", "--quiet"},
                     (dir / "sim.log").string());
    const auto code = sim.wait_for_exit(300s);
    ASSERT_TRUE(code && *code == 0) << sim.log();
  }

  dds::Participant participant({.domain_id = kDomain, .profile_file = kProfile, .profile_name = {}, .name = "test"});
  std::mutex mutex;
  std::vector<std::pair<TimeNs, std::size_t>> sets;  // receive time, cameras used
  dds::Reader<pomnet::Detections> reader(participant, {.partitions = {dds::partition_for_room("paper-room")}, .qos = {}},
                                         [&](const pomnet::Detections& d) {
                                           std::lock_guard lock(mutex);
                                           sets.emplace_back(SystemClock::instance().now_ns(), d.cameras_used().size());
                                         });
  const std::vector<std::string> dds{"--profile", kProfile, "--domain", std::to_string(kDomain)};
  auto with_dds = [&](std::vector<std::string> v) {
    v.insert(v.end(), dds.begin(), dds.end());
    return v;
  };
  ChildProcess server(with_dds({POMNET_FUSION_SERVER, "--room", kRoom}), (dir / "server.log").string());
  const TimeNs t0 = SystemClock::instance().now_ns() + 4 * kNsPerSecond;
  std::vector<std::unique_ptr<ChildProcess>> cameras;
  for (const char* cam : {"cam0", "cam1", "cam2", "cam3"}) {
    cameras.push_back(std::make_unique<ChildProcess>(
        with_dds({POMNET_EDGE_CAMERA, "--room", kRoom, "--camera", cam, "--source",
                  (dir / "sim" / "video" / (std::string(cam) + ".avi")).string(), "--start-time",
                  std::to_string(t0) + "ns"}),
        (dir / (std::string(cam) + ".log")).string()));
  }
  ASSERT_TRUE(reader.wait_for_matched(1, 20s)) << server.log();

  // Three seconds into the room (the first second trains the edges'
  // background models), cam1 dies.
  SystemClock::instance().sleep_until(t0 + 3 * kNsPerSecond);
  const TimeNs kill_time = SystemClock::instance().now_ns();
  cameras[1]->signal(SIGKILL);
  for (auto& c : cameras) c->wait_for_exit(20s);
  pomnet::test::wait_until_settled([&] {
    std::lock_guard lock(mutex);
    return sets.size();
  });

  std::size_t before = 0, after_with_three = 0;
  {
    std::lock_guard lock(mutex);
    for (const auto& [t, n] : sets) {
      if (t < kill_time && n == 4) ++before;
      if (t > kill_time + kNsPerSecond / 2 && n == 3) ++after_with_three;
    }
  }
  // A loaded machine skips sets (the server solves the newest when behind),
  // so the bounds are loose; the point is that sets come on both sides.
  EXPECT_GE(before, 5u) << "sets with all four cameras before the kill\n" << server.log();
  EXPECT_GE(after_with_three, 10u) << "sets from the three cameras left after the kill\n" << server.log();
  EXPECT_TRUE(server.running()) << server.log();
  const auto code = server.stop(5s);
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 0) << server.log();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace pomnet
