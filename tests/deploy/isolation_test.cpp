// Room isolation on one network and one domain: room "test-room" and a room
// added later, "other-room" (a new room file, its own fusion server and its
// own edge publisher; nothing of the first room restarted or reconfigured).
// A person stands at a different place in each. Each room's Detections,
// read in that room's partition, come only from that room and show only
// that room's person; and `pomnet doctor` lists both rooms apart, each with
// its server's detections (exclusive ownership is per room key: servers of
// different rooms never shadow each other).
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <tuple>
#include <utility>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "deploy_test_util.hpp"
#include "pomnet/child_process.hpp"
#include "../support/test_domain.hpp"

namespace pomnet {
namespace {

using namespace std::chrono_literals;
using deploy_test::kLoopbackProfile;
using deploy_test::kTestRoomFile;
using deploy_test::temp_path;

TEST(RoomIsolation, TwoRoomsOnOneDomainNeverMixAndAddingOneTouchesNothingElse) {
  const int domain = pomnet::test::unique_domain();
  const std::string other_text = std::regex_replace(deploy_test::read_text(kTestRoomFile),
                                                    std::regex(R"(id: "test-room")"), R"(id: "other-room")");
  ASSERT_NE(other_text.find(R"(id: "other-room")"), std::string::npos);
  const std::string other_room = deploy_test::write_temp("other-room.textproto", other_text);

  // Room 1 up and running.
  ChildProcess server1(deploy_test::fusion_server_args({kTestRoomFile}, kLoopbackProfile, domain),
                       temp_path("iso-server1.log"));
  ChildProcess edge1(
      deploy_test::room_publisher_args(kTestRoomFile, 12, kLoopbackProfile, domain, {"--x", "1.0", "--y", "1.0"}),
      temp_path("iso-edge1.log"));
  dds::Participant participant(deploy_test::test_participant(domain));
  deploy_test::DetectionsLog in1(participant, "test-room"), in2(participant, "other-room");
  ASSERT_TRUE(in1.wait_for(1, 30s)) << "room 1 never published\n" << server1.log();

  // Room 2 added: its room file, its server, its edge. Nothing else changes.
  ChildProcess server2(deploy_test::fusion_server_args({other_room}, kLoopbackProfile, domain),
                       temp_path("iso-server2.log"));
  ChildProcess edge2(
      deploy_test::room_publisher_args(other_room, 8, kLoopbackProfile, domain, {"--x", "3.0", "--y", "3.0"}),
      temp_path("iso-edge2.log"));
  ASSERT_TRUE(in2.wait_for(1, 30s)) << "room 2 never published\n" << server2.log();
  // A new participant discovers the others in a few announcements; on a
  // loaded machine the first look may miss a node, so allow a second one.
  const std::string doctor_log = temp_path("iso-doctor.log");
  auto look = [&] {
    auto d = std::make_unique<ChildProcess>(
        deploy_test::doctor_args(2, {kTestRoomFile, other_room}, kLoopbackProfile, domain), doctor_log);
    return std::make_pair(d->wait_for_exit(20s), std::move(d));
  };
  auto [doctor_code, doctor_process] = look();
  if (doctor_code != 0) std::tie(doctor_code, doctor_process) = look();
  ChildProcess& doctor = *doctor_process;
  edge2.wait_for_exit(15s);
  edge1.wait_for_exit(15s);

  auto check = [](const deploy_test::DetectionsLog& c, const std::string& room, double x, double y,
                  const std::string& log) {
    const auto arrivals = c.arrivals();
    ASSERT_GT(arrivals.size(), 50u) << room << "\n" << log;
    int with_person = 0;
    for (const auto& [at, s] : arrivals) {
      EXPECT_EQ(s.room(), room);
      for (const auto& det : s.detections()) {
        EXPECT_LT(std::hypot(det.x() - x, det.y() - y), 0.5)
            << room << ": a detection at (" << det.x() << ", " << det.y() << ") is not this room's person";
        ++with_person;
      }
    }
    EXPECT_GT(with_person, 25) << room;
  };
  check(in1, "test-room", 1.0, 1.0, server1.log());
  check(in2, "other-room", 3.0, 3.0, server2.log());

  ASSERT_TRUE(doctor_code.has_value());
  const std::string out = doctor.log();
  EXPECT_EQ(*doctor_code, 0) << out;
  EXPECT_NE(out.find("room test-room\n"), std::string::npos) << out;
  EXPECT_NE(out.find("room other-room\n"), std::string::npos) << out;
  // One reader of both rooms (the doctor, partition pomnet.room.*) gets both
  // servers' detections: ownership is per room (the key), so two servers of
  // equal strength on different rooms never shadow each other.
  for (const std::string room : {"test-room", "other-room"}) {
    const auto at = out.find("room " + room + "\n");
    ASSERT_NE(at, std::string::npos) << out;
    const std::string section = out.substr(at, out.find("\nroom ", at + 1) - at);
    std::smatch m;
    ASSERT_TRUE(std::regex_search(section, m, std::regex(R"(detections: ([0-9.]+) sets/s)"))) << section;
    EXPECT_GT(std::stod(m[1]), 10.0) << section;
  }

  EXPECT_EQ(server2.stop(3s).value_or(-1), 0) << server2.log();
  EXPECT_EQ(server1.stop(3s).value_or(-1), 0) << server1.log();
  std::filesystem::remove(other_room);
  std::filesystem::remove(doctor_log);
}

}  // namespace
}  // namespace pomnet
