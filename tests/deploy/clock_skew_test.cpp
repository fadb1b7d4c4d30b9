// A camera box whose clock is off, run for real: the paper room's four cameras
// from two publishers, cam2's under Debian's faketime (+250 ms, -120 ms), a
// person walking a circle, a real fusion server and pomnet doctor.
//   - doctor reports cam2's box's offset within 20 ms and warns;
//   - the fusion server names cam2 in its state and counts its frames;
//   - with --clock-correction estimate, the detections match an unskewed run
//     (MODA within 1 point);
//   - with no skew, every node's offset is under 5 ms.
// One host on the loopback profile: faketime shifts one process's clock,
// which is what a box with a skewed clock is to the others.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "deploy_test_util.hpp"
#include "pomnet/child_process.hpp"
#include "pomnet/clock.hpp"
#include "../support/test_domain.hpp"
#include "../support/wait.hpp"

namespace pomnet {
namespace {

using namespace std::chrono_literals;
using deploy_test::kLoopbackProfile;
using deploy_test::temp_path;

const std::string kRoom = POMNET_SOURCE_DIR "/deploy/rooms/paper-room.textproto";
constexpr double kCentreX = 3.5, kCentreY = 3.4, kRadius = 1.5;  // the walk, as room_publisher draws it
constexpr double kRunSeconds = 10;

bool faketime_works() {
  ChildProcess p({"/usr/bin/faketime", "-f", "+0.25s", "/bin/true"}, temp_path("faketime-probe.log"));
  return p.started() && p.wait_for_exit(10s).value_or(-1) == 0;
}

// Where the walker is at UTC time t (room_publisher's --walk).
std::pair<double, double> walker_at(std::int64_t t_ns) {
  const double angle = 2 * 3.14159265358979 * std::fmod(static_cast<double>(t_ns) / 1e9, 8.0) / 8.0;
  return {kCentreX + kRadius * std::cos(angle), kCentreY + kRadius * std::sin(angle)};
}

struct RoomRun {
  double moda = 0;
  std::size_t sets = 0;
  std::string doctor;  // --json
  std::string server_log;
};

// The room for kRunSeconds with cam2's box `skew_s` off; MODA at 0.5 m over the
// sets of the last 6 s (after the clock windows filled).
RoomRun run_room(double skew_s, const std::vector<std::string>& server_extra) {
  const int domain = pomnet::test::unique_domain();
  RoomRun out;
  ChildProcess server(deploy_test::fusion_server_args({kRoom}, kLoopbackProfile, domain, server_extra),
                      temp_path("skew-server.log"));
  dds::Participant participant(deploy_test::test_participant(domain));
  deploy_test::DetectionsLog detections(participant, "paper-room");
  const std::vector<std::string> walk{"--x", std::to_string(kCentreX), "--y", std::to_string(kCentreY), "--walk",
                                      std::to_string(kRadius), "--uwb", "none"};
  ChildProcess box_a(deploy_test::room_publisher_args(
                         kRoom, kRunSeconds, kLoopbackProfile, domain,
                         deploy_test::concat(walk, {"--cameras", "cam0,cam1,cam3", "--node", "edge-camera/box-a"})),
                     temp_path("skew-box-a.log"));
  std::vector<std::string> box_b_args = deploy_test::room_publisher_args(
      kRoom, kRunSeconds, kLoopbackProfile, domain,
      deploy_test::concat(walk, {"--cameras", "cam2", "--node", "edge-camera/box-b", "--scene-offset",
                                 std::to_string(skew_s)}));
  if (skew_s != 0) {
    char shift[32];
    std::snprintf(shift, sizeof shift, "%+.3fs", skew_s);
    // Only the wall clock: Fast DDS's own timers run on the monotonic one.
    box_b_args = deploy_test::concat({"/usr/bin/env", "FAKETIME_DONT_FAKE_MONOTONIC=1", "/usr/bin/faketime", "-f", shift}, box_b_args);
  }
  ChildProcess box_b(box_b_args, temp_path("skew-box-b.log"));
  EXPECT_TRUE(server.started() && box_a.started() && box_b.started());
  const std::int64_t start = deploy_test::now_ns();

  // Doctor in the second half, when the server's windows are full.
  EXPECT_TRUE(detections.wait_for(1, 20s)) << server.log();
  std::this_thread::sleep_until(std::chrono::steady_clock::now() + 4s);  // the run's own pace, not a wait for a condition
  ChildProcess doctor(deploy_test::doctor_args(4, {kRoom}, kLoopbackProfile, domain, {"--json"}),
                      temp_path("skew-doctor.log"));
  doctor.wait_for_exit(30s);
  out.doctor = doctor.log();
  box_a.wait_for_exit(30s);
  box_b.wait_for_exit(30s);
  pomnet::test::wait_until_settled([&] { return detections.size(); });
  server.stop(5s);
  out.server_log = server.log();

  double misses = 0, false_positives = 0;
  for (const auto& [at, d] : detections.arrivals()) {
    if (d.set_time_ns() < start + 4 * kNsPerSecond) continue;
    const auto [tx, ty] = walker_at(d.set_time_ns());
    bool matched = false;
    for (const auto& det : d.detections()) {
      if (!matched && std::hypot(det.x() - tx, det.y() - ty) <= 0.5) {
        matched = true;
      } else {
        ++false_positives;
      }
    }
    misses += !matched;
    ++out.sets;
  }
  out.moda = out.sets ? 1 - (misses + false_positives) / static_cast<double>(out.sets) : 0;
  return out;
}

std::optional<double> doctor_offset(const std::string& json, const std::string& node) {
  const auto c = deploy_test::doctor_clock(json, node);
  if (!c) return std::nullopt;
  EXPECT_EQ(c->warning, std::abs(c->offset_ms) > 10) << node << ": the warning follows the offset\n" << json;
  return c->offset_ms;
}

// The fusion server's room node in doctor's JSON: its state and one counter.
std::string room_state(const std::string& json) {
  std::smatch m;
  if (!std::regex_search(json, m, std::regex("\"node\":\"fusion-server/paper-room\"[^}]*\"state\":\"([^\"]*)\"")))
    return "?";
  return m[1];
}

std::optional<double> room_counter(const std::string& json, const std::string& name) {
  const auto at = json.find("\"node\":\"fusion-server/paper-room\"");
  if (at == std::string::npos) return std::nullopt;
  std::smatch m;
  const std::string rest = json.substr(at);
  if (!std::regex_search(rest, m, std::regex("\"" + name + "\":([0-9.e+]+)"))) return std::nullopt;
  return std::stod(m[1]);
}

class ClockSkew : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!faketime_works()) GTEST_SKIP() << "faketime not installed (Debian package faketime)";
  }
};

TEST_F(ClockSkew, ABoxAheadIsReportedCountedAndCorrected) {
  const RoomRun plain = run_room(0, {});
  const RoomRun ahead = run_room(0.25, {});
  const RoomRun corrected = run_room(0.25, {"--clock-correction", "estimate"});
  std::printf("MODA(0.5 m) over the last 6 s: no skew %.3f (%zu sets), cam2 +250 ms %.3f (%zu), corrected %.3f (%zu)\n",
              plain.moda, plain.sets, ahead.moda, ahead.sets, corrected.moda, corrected.sets);

  // No skew: every node's offset under 5 ms.
  for (const char* node : {"edge-camera/box-a", "edge-camera/box-b", "fusion-server/paper-room"}) {
    const auto offset = doctor_offset(plain.doctor, node);
    ASSERT_TRUE(offset) << node << "\n" << plain.doctor;
    EXPECT_LT(std::abs(*offset), 5) << node << "\n" << plain.doctor;
  }
  EXPECT_EQ(room_state(plain.doctor), "running") << plain.doctor;
  EXPECT_EQ(room_counter(plain.doctor, "frames_clock_out_of_tolerance").value_or(-1), 0) << plain.doctor;

  // +250 ms: doctor sees the box, the server names its camera and counts.
  const auto b = doctor_offset(ahead.doctor, "edge-camera/box-b");
  ASSERT_TRUE(b) << ahead.doctor;
  EXPECT_NEAR(*b, 250, 20) << ahead.doctor;
  EXPECT_NE(room_state(ahead.doctor).find("cam2 runs 0.2"), std::string::npos) << ahead.doctor;
  EXPECT_NE(room_state(ahead.doctor).find("s ahead of the room"), std::string::npos) << ahead.doctor;
  EXPECT_GT(room_counter(ahead.doctor, "frames_clock_out_of_tolerance").value_or(0), 25) << ahead.doctor;

  // Corrected: as good as no skew, and no longer out of tolerance.
  EXPECT_GT(plain.sets, 100u);
  EXPECT_GT(corrected.sets, 100u);
  EXPECT_NEAR(corrected.moda, plain.moda, 0.01) << corrected.server_log;
  EXPECT_EQ(room_state(corrected.doctor), "running") << corrected.doctor;
}

TEST_F(ClockSkew, ABoxBehindIsReportedAndCounted) {
  const RoomRun behind = run_room(-0.12, {});
  const auto b = doctor_offset(behind.doctor, "edge-camera/box-b");
  ASSERT_TRUE(b) << behind.doctor;
  EXPECT_NEAR(*b, -120, 20) << behind.doctor;
  EXPECT_NE(room_state(behind.doctor).find("cam2 runs 0.1"), std::string::npos) << behind.doctor;
  EXPECT_NE(room_state(behind.doctor).find("s behind the room"), std::string::npos) << behind.doctor;
  EXPECT_GT(room_counter(behind.doctor, "frames_clock_out_of_tolerance").value_or(0), 25) << behind.doctor;
}

}  // namespace
}  // namespace pomnet
