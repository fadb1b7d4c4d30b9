// Room isolation on one network and one domain: room "test-room" and a room
// added later, "other-room" (a new room file, its own fusion server and its
// own edge publisher; nothing of the first room restarted or reconfigured).
// A person stands at a different place in each. Each room's Detections,
// read in that room's partition, come only from that room and show only
// that room's person; and `pomnet doctor` lists both rooms apart.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "Detections.h"
#include "deploy_test_util.hpp"
#include "pomnet/child_process.hpp"
#include "pomnet/dds/endpoint.hpp"
#include "pomnet/dds/participant.hpp"
#include "pomnet/dds/partition.hpp"

namespace pomnet {
namespace {

using namespace std::chrono_literals;
using deploy_test::temp_path;

const std::string kRoomFile = POMNET_SOURCE_DIR "/tests/data/test-room.textproto";
const std::string kProfile = POMNET_SOURCE_DIR "/deploy/profiles/loopback.xml";

struct Collected {
  std::mutex mutex;
  std::vector<pomnet::Detections> sets;
};

TEST(RoomIsolation, TwoRoomsOnOneDomainNeverMixAndAddingOneTouchesNothingElse) {
  const int domain = 40 + static_cast<int>(::getpid() % 30);
  const std::string other_text = std::regex_replace(deploy_test::read_text(kRoomFile),
                                                    std::regex(R"(id: "test-room")"), R"(id: "other-room")");
  ASSERT_NE(other_text.find(R"(id: "other-room")"), std::string::npos);
  const std::string other_room = deploy_test::write_temp("other-room.textproto", other_text);
  const std::string d = std::to_string(domain);

  // Room 1 up and running.
  ChildProcess server1({POMNET_FUSION_SERVER, "--room", kRoomFile, "--profile", kProfile, "--domain", d},
                       temp_path("iso-server1.log"));
  ChildProcess edge1({POMNET_ROOM_PUBLISHER, "--room", kRoomFile, "--seconds", "12", "--x", "1.0", "--y", "1.0",
                      "--profile", kProfile, "--domain", d},
                     temp_path("iso-edge1.log"));
  dds::Participant participant(
      dds::ParticipantOptions{.domain_id = domain, .profile_file = kProfile, .profile_name = {}, .name = "test"});
  Collected in1, in2;
  auto collect = [](Collected& c) {
    return [&c](const pomnet::Detections& s) {
      std::lock_guard lock(c.mutex);
      c.sets.push_back(s);
    };
  };
  dds::Reader<pomnet::Detections> r1(participant, {.partitions = {dds::partition_for_room("test-room")}, .qos = {}},
                                     collect(in1));
  dds::Reader<pomnet::Detections> r2(participant, {.partitions = {dds::partition_for_room("other-room")}, .qos = {}},
                                     collect(in2));
  std::this_thread::sleep_for(2s);

  // Room 2 added: its room file, its server, its edge. Nothing else changes.
  ChildProcess server2({POMNET_FUSION_SERVER, "--room", other_room, "--profile", kProfile, "--domain", d},
                       temp_path("iso-server2.log"));
  ChildProcess edge2({POMNET_ROOM_PUBLISHER, "--room", other_room, "--seconds", "8", "--x", "3.0", "--y", "3.0",
                      "--profile", kProfile, "--domain", d},
                     temp_path("iso-edge2.log"));
  std::this_thread::sleep_for(3s);
  const std::string doctor_log = temp_path("iso-doctor.log");
  ChildProcess doctor({POMNET_TOOL, "doctor", "--duration", "2", "--room", kRoomFile, "--room", other_room,
                       "--profile", kProfile, "--domain", d},
                      doctor_log);
  const auto doctor_code = doctor.wait_for_exit(20s);
  edge2.wait_for_exit(15s);
  edge1.wait_for_exit(15s);

  auto check = [](Collected& c, const std::string& room, double x, double y, const std::string& log) {
    std::lock_guard lock(c.mutex);
    ASSERT_GT(c.sets.size(), 50u) << room << "\n" << log;
    int with_person = 0;
    for (const auto& s : c.sets) {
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

  EXPECT_EQ(server2.stop(3s).value_or(-1), 0) << server2.log();
  EXPECT_EQ(server1.stop(3s).value_or(-1), 0) << server1.log();
  std::filesystem::remove(other_room);
  std::filesystem::remove(doctor_log);
}

}  // namespace
}  // namespace pomnet
