// `pomnet doctor` against a real pomnet-fusion-server and a test publisher
// (camera "a" of the test room, UWB tag 7, a node heartbeat with a drop
// counter), all over the loopback profile: the report lists the room, its
// nodes, camera a's rate, tag 7, the detections rate, and camera b (in the
// room description, never published) as missing.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "Silhouette.h"
#include "UwbReading.h"
#include "deploy_test_util.hpp"
#include "pomnet/child_process.hpp"
#include "pomnet/clock.hpp"
#include "pomnet/config/room.hpp"
#include "pomnet/dds/endpoint.hpp"
#include "pomnet/dds/participant.hpp"
#include "pomnet/dds/partition.hpp"
#include "pomnet/dds/status_registry.hpp"
#include "pomnet/dds/status_reporter.hpp"
#include "pomnet/geometry.hpp"
#include "pomnet/rle.hpp"
#include "../support/ideal_mask.hpp"
#include "../support/test_domain.hpp"
#include "../support/wait.hpp"

namespace pomnet {
namespace {

using namespace std::chrono_literals;
using deploy_test::kLoopbackProfile;
using deploy_test::temp_path;
const std::string& kRoomFile = deploy_test::kTestRoomFile;

// A domain of this process alone, since the doctor watches every room on it.
int doctor_domain() { return pomnet::test::unique_domain(); }

TEST(Doctor, ReportsNodesRatesAndMissingCamerasOfARoom) {
  auto loaded = config::load_room(kRoomFile);
  ASSERT_TRUE(loaded.ok()) << loaded.error();
  const config::Room room = *loaded;
  const int domain = doctor_domain();
  const std::string server_log = temp_path("doctor-fusion.log"), doctor_log = temp_path("doctor.log");
  ChildProcess server(deploy_test::fusion_server_args({kRoomFile}, kLoopbackProfile, domain), server_log);
  ASSERT_TRUE(server.started());

  dds::Participant participant(deploy_test::test_participant(domain));
  const std::vector<std::string> partition{dds::partition_for_room(room.id())};
  dds::Writer<pomnet::Silhouette> silhouettes(participant, {.partitions = partition, .qos = {}});
  dds::Writer<pomnet::UwbReading> uwb(participant, {.partitions = partition, .qos = {}});
  dds::StatusRegistry registry("running");
  registry.counter("dropped_test_reason").inc(3);
  registry.counter("frames_out").inc(10);
  dds::StatusReporter reporter(participant, registry,
                               {.node = "edge-camera/" + room.id() + "/a",
                                .kind = "edge-camera",
                                .room = room.id(),
                                .period = 500ms,
                                .rate_counter = "frames_out",
                                .partitions = {}});
  reporter.start();
  ASSERT_TRUE(silhouettes.wait_for_matched(1, 20s)) << server.log();

  ChildProcess doctor(deploy_test::doctor_args(4, {kRoomFile}, kLoopbackProfile, domain, {"--participants"}),
                      doctor_log);
  ASSERT_TRUE(doctor.started());
  const Eigen::Vector2d alice(1.6, 2.4);
  std::optional<int> code;
  for (std::uint64_t f = 0; f < 400 && !(code = doctor.wait_for_exit(0ms)); ++f) {
    const TimeNs t = SystemClock::instance().now_ns();
    pomnet::Silhouette s;
    s.room(room.id());
    s.camera("a");
    s.schema_version(1);
    s.capture_time_ns(t);
    s.frame_number(f);
    s.width(static_cast<uint16_t>(room.cameras(0).view_width()));
    s.height(static_cast<uint16_t>(room.cameras(0).view_height()));
    s.mask(testing::ideal_mask_rle(room, 0, {alice}));
    silhouettes.write(s);
    if (f % 5 == 0) {
      pomnet::UwbReading r;
      r.room(room.id());
      r.tag("7");
      r.schema_version(1);
      r.capture_time_ns(t);
      r.x(alice.x());
      r.y(alice.y());
      r.z(1.0);
      r.sigma(0.2);
      uwb.write(r);
    }
    registry.counter("frames_out").inc();
    std::this_thread::sleep_for(40ms);
  }
  if (!code) code = doctor.wait_for_exit(10s);
  const std::string out = doctor.log();
  ASSERT_TRUE(code.has_value()) << "doctor did not finish\n" << out;
  EXPECT_EQ(*code, 1) << "camera b is missing\n" << out;

  EXPECT_NE(out.find("room " + room.id()), std::string::npos) << out;
  EXPECT_NE(out.find("MISSING cameras: b"), std::string::npos) << out;
  EXPECT_NE(out.find("dropped_test_reason=3"), std::string::npos) << out;
  EXPECT_NE(out.find("edge-camera/" + room.id() + "/a"), std::string::npos) << out;
  EXPECT_NE(out.find("fusion-server"), std::string::npos) << out;
  EXPECT_NE(out.find("      solver: "), std::string::npos) << out;  // the room's cost per set
  // The server's detections writer with its (default) ownership strength.
  EXPECT_NE(out.find("detections writers (ownership, strongest live one is used): fusion-server strength 100\n"),
            std::string::npos)
      << out;
  // --participants: what discovery found, with the topics and partitions written.
  EXPECT_NE(out.find("DDS participants discovered:"), std::string::npos) << out;
  EXPECT_NE(out.find("writes pomnet/silhouettes [pomnet.room." + room.id() + "]"), std::string::npos) << out;
  EXPECT_NE(out.find("writes pomnet/detections [pomnet.room." + room.id() + "]"), std::string::npos) << out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(out, m, std::regex(R"(silhouettes/s\): a ([0-9.]+))"))) << out;
  EXPECT_NEAR(std::stod(m[1]), 25.0, 8.0) << out;
  ASSERT_TRUE(std::regex_search(out, m, std::regex(R"(readings/s\): 7 ([0-9.]+))"))) << out;
  EXPECT_NEAR(std::stod(m[1]), 5.0, 2.5) << out;
  ASSERT_TRUE(std::regex_search(out, m, std::regex(R"(detections: ([0-9.]+) sets/s)"))) << out << server.log();
  EXPECT_GT(std::stod(m[1]), 5.0) << out;

  reporter.stop();
  EXPECT_EQ(server.stop(3s).value_or(-1), 0) << server.log();
  std::filesystem::remove(server_log);
  std::filesystem::remove(doctor_log);
}

// A box whose clock is off: its heartbeats carry send times in its own
// clock. Two reporters with clocks 250 ms ahead and 120 ms behind this host
// (what a camera box without NTP looks like) and the fusion server (this
// host's clock): doctor --json gives each node's offset within 20 ms and
// warns about the skewed ones only; the unskewed server is within 5 ms.
class ShiftedClock final : public Clock {
 public:
  explicit ShiftedClock(TimeNs shift) : shift_(shift) {}
  TimeNs now_ns() const override { return SystemClock::instance().now_ns() + shift_; }
  void sleep_until(TimeNs t) override { SystemClock::instance().sleep_until(t - shift_); }

 private:
  TimeNs shift_;
};

TEST(Doctor, ReportsEachNodesClockOffsetAndWarnsAboutSkewedOnes) {
  const int domain = doctor_domain();
  const std::string server_log = temp_path("doctor-clock-fusion.log"), doctor_log = temp_path("doctor-clock.log");
  ChildProcess server(deploy_test::fusion_server_args({kRoomFile}, kLoopbackProfile, domain), server_log);
  ASSERT_TRUE(server.started());
  dds::Participant participant(deploy_test::test_participant(domain));
  dds::StatusRegistry registry("running");
  ShiftedClock ahead(250 * kNsPerMs), behind(-120 * kNsPerMs);
  dds::StatusReporter fast(participant, registry,
                           {.node = "edge-camera/ahead", .kind = "edge-camera", .room = "", .period = 500ms,
                            .rate_counter = {}, .partitions = {}},
                           ahead);
  dds::StatusReporter slow(participant, registry,
                           {.node = "edge-camera/behind", .kind = "edge-camera", .room = "", .period = 500ms,
                            .rate_counter = {}, .partitions = {}},
                           behind);
  fast.start();
  slow.start();
  ChildProcess doctor(deploy_test::doctor_args(4, {}, kLoopbackProfile, domain, {"--json"}), doctor_log);
  const auto code = doctor.wait_for_exit(30s);
  const std::string out = doctor.log();
  ASSERT_TRUE(code.has_value()) << out;
  auto offset_of = [&](const std::string& node) -> std::optional<double> {
    const auto c = deploy_test::doctor_clock(out, node);
    if (!c) return std::nullopt;
    EXPECT_EQ(c->warning, std::abs(c->offset_ms) > 10) << node << "\n" << out;
    return c->offset_ms;
  };
  const auto a = offset_of("edge-camera/ahead"), b = offset_of("edge-camera/behind"), f = offset_of("fusion-server");
  ASSERT_TRUE(a && b && f) << out;
  EXPECT_NEAR(*a, 250, 20) << out;
  EXPECT_NEAR(*b, -120, 20) << out;
  EXPECT_LT(std::abs(*f), 5) << out;
  std::printf("doctor clock offsets: ahead %+.1f ms, behind %+.1f ms, fusion server %+.1f ms\n", *a, *b, *f);
  fast.stop();
  slow.stop();
  EXPECT_EQ(server.stop(3s).value_or(-1), 0) << server.log();
  std::filesystem::remove(server_log);
  std::filesystem::remove(doctor_log);
}

// Under the discovery-server profile a plain client hears only of the topics
// it matches; doctor joins as a super client, so it lists every topic a node
// writes (the fusion server's pomnet/occupancy and pomnet/tracks too, which
// doctor does not read).
TEST(Doctor, ListsEveryTopicOfANodeUnderADiscoveryServer) {
  const std::string server_exe = "/usr/bin/fast-discovery-server";
  if (!std::filesystem::exists(server_exe)) GTEST_SKIP() << server_exe << " not installed (Debian package fastdds-tools)";
  const int port = pomnet::test::unique_port_pair();
  const int domain = doctor_domain();
  const std::string profile = deploy_test::write_temp(
      "doctor-ds.xml",
      deploy_test::profile_for_this_host(POMNET_SOURCE_DIR "/deploy/profiles/lan-discovery-server-client.xml", port));
  ChildProcess primary({server_exe, "-i", "0", "-l", "127.0.0.1", "-p", std::to_string(port)},
                       temp_path("doctor-ds0.log"));
  ChildProcess backup({server_exe, "-i", "1", "-l", "127.0.0.1", "-p", std::to_string(port + 1)},
                      temp_path("doctor-ds1.log"));
  ChildProcess server(deploy_test::fusion_server_args({kRoomFile}, profile, domain), temp_path("doctor-ds-fusion.log"));
  ASSERT_TRUE(primary.started() && backup.started() && server.started());
  std::string out;
  // Discovery through the servers takes a few announcements: look again
  // until the node is seen (at most 5 tries of 3 s).
  const bool listed = pomnet::test::wait_until(
      [&] {
        ChildProcess doctor(deploy_test::doctor_args(3, {}, profile, domain, {"--participants"}),
                            temp_path("doctor-ds.log"));
        doctor.wait_for_exit(30s);
        out = doctor.log();
        return out.find("writes pomnet/occupancy") != std::string::npos;
      },
      20s, 0ms);
  EXPECT_TRUE(listed) << out << "\nfusion server:\n" << server.log();
  EXPECT_NE(out.find("writes pomnet/tracks"), std::string::npos) << out;
  EXPECT_NE(out.find("writes pomnet/detections"), std::string::npos) << out;
  EXPECT_EQ(server.stop(3s).value_or(-1), 0) << server.log();
}

TEST(Doctor, BadArgumentsAreOneClearLine) {
  const std::string log = temp_path("doctor-bad.log");
  ChildProcess p({POMNET_TOOL, "doctor", "--duration", "soon"}, log);
  EXPECT_EQ(p.wait_for_exit(10s).value_or(-1), 2);
  EXPECT_NE(p.log().find("--duration"), std::string::npos) << p.log();
  ChildProcess q({POMNET_TOOL, "doctor", "--room", "/nonexistent/room.textproto", "--duration", "1"}, log);
  EXPECT_EQ(q.wait_for_exit(10s).value_or(-1), 3);
  EXPECT_NE(q.log().find("/nonexistent/room.textproto"), std::string::npos) << q.log();
  std::filesystem::remove(log);
}

}  // namespace
}  // namespace pomnet
