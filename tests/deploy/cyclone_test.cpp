// Another DDS vendor in a pomnet room: a small Eclipse Cyclone DDS C program
// (tests/deploy/cyclone/pomnet_cyclone_peer.c), built at test time from our
// own IDL with Cyclone's idlc, talks to a real pomnet-fusion-server over UDP
// on loopback. The test feeds the server Silhouettes of a person from a
// pomnet dds::Writer; the Cyclone peer publishes UwbReadings of tag 7 at the
// person's position. Checked: Cyclone receives Silhouettes and Detections,
// and the server's Detections carry tag 7, which only Cyclone published.
//
// Needs cyclonedds-dev + cyclonedds-tools (Debian): installed with apt-get
// when absent and the test runs as root; skipped with a message otherwise.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "Detections.h"
#include "Silhouette.h"
#include "deploy_test_util.hpp"
#include "pomnet/child_process.hpp"
#include "pomnet/clock.hpp"
#include "pomnet/config/room.hpp"
#include "pomnet/dds/endpoint.hpp"
#include "pomnet/dds/participant.hpp"
#include "pomnet/dds/partition.hpp"
#include "pomnet/geometry.hpp"
#include "pomnet/rle.hpp"
#include "../support/ideal_mask.hpp"
#include "../support/test_domain.hpp"

namespace pomnet {
namespace {

using namespace std::chrono_literals;
using deploy_test::kLoopbackProfile;
using deploy_test::temp_path;
const std::string& kRoomFile = deploy_test::kTestRoomFile;
const std::string kCycloneDir = POMNET_SOURCE_DIR "/tests/deploy/cyclone";

bool have(const std::string& program) {
  return std::system(("command -v " + program + " >/dev/null 2>&1").c_str()) == 0;
}

bool cyclone_installed() {
  return have("idlc") && std::filesystem::exists("/usr/include/dds/dds.h") && have("cc");
}

// Installs the Debian packages when they are missing and we may; returns why not otherwise.
std::optional<std::string> ensure_cyclone() {
  if (cyclone_installed()) return std::nullopt;
  if (::geteuid() != 0) return "cyclonedds-dev/cyclonedds-tools not installed and not root (apt-get install them)";
  if (!have("apt-get")) return "cyclonedds-dev/cyclonedds-tools not installed and no apt-get";
  const int rc = std::system(
      "DEBIAN_FRONTEND=noninteractive timeout 300 apt-get install -y -q cyclonedds-dev cyclonedds-tools gcc "
      ">/dev/null 2>&1");
  if (rc != 0 || !cyclone_installed())
    return "apt-get install cyclonedds-dev cyclonedds-tools failed (offline?)";
  return std::nullopt;
}

long count_of(const std::string& out, const std::string& what) {
  std::smatch m;
  if (!std::regex_search(out, m, std::regex("(^|\n)" + what + " ([0-9]+)"))) return -1;
  return std::stol(m[2]);
}

TEST(CycloneInterop, CyclonePeerReceivesDetectionsAndFeedsUwbToTheFusionServer) {
  if (const auto why = ensure_cyclone()) GTEST_SKIP() << *why;

  // Build the Cyclone peer from our IDL.
  const std::filesystem::path dir = temp_path("cyclone");
  std::filesystem::create_directories(dir);
  const std::string build_log = (dir / "build.log").string();
  std::string cmd;
  for (const char* idl : {"Detections", "Silhouette", "UwbReading"})
    cmd += "idlc -f case-sensitive -x final -t -Wno-implicit-extensibility -o " + dir.string() + " " +
           POMNET_SOURCE_DIR "/idl/" + idl + ".idl && ";
  cmd += "cc -O1 -Wall -Wextra -Werror -I" + dir.string() + " -o " + (dir / "peer").string() + " " + kCycloneDir +
         "/pomnet_cyclone_peer.c " + (dir / "Detections.c").string() + " " + (dir / "Silhouette.c").string() + " " +
         (dir / "UwbReading.c").string() + " -lddsc";
  ASSERT_EQ(std::system(("(" + cmd + ") >" + build_log + " 2>&1").c_str()), 0)
      << cmd << "\n" << deploy_test::read_text(build_log);

  auto loaded = config::load_room(kRoomFile);
  ASSERT_TRUE(loaded.ok()) << loaded.error();
  const config::Room room = *loaded;
  const int domain = pomnet::test::unique_domain();
  const std::string server_log = (dir / "server.log").string(), peer_log = (dir / "peer.log").string();
  ChildProcess server(deploy_test::fusion_server_args({kRoomFile}, kLoopbackProfile, domain), server_log);
  ASSERT_TRUE(server.started());

  dds::Participant participant(deploy_test::test_participant(domain));
  const std::vector<std::string> partition{dds::partition_for_room(room.id())};
  dds::Writer<pomnet::Silhouette> silhouettes(participant, {.partitions = partition, .qos = {}});
  std::atomic<int> tagged_at_test{0};
  dds::Reader<pomnet::Detections> detections(participant, {.partitions = partition, .qos = {}},
                                             [&](const pomnet::Detections& d) {
                                               for (const auto& det : d.detections())
                                                 if (det.tag() == "7") {
                                                   tagged_at_test.fetch_add(1);
                                                   break;
                                                 }
                                             });
  ASSERT_TRUE(silhouettes.wait_for_matched(1, 20s)) << server.log();

  const Eigen::Vector2d alice(1.6, 2.4);
  ::setenv("CYCLONEDDS_URI", ("file://" + kCycloneDir + "/cyclonedds-loopback.xml").c_str(), 1);
  ChildProcess peer({(dir / "peer").string(), "--room", room.id(), "--domain", std::to_string(domain), "--seconds",
                     "8", "--tag", "7", "--x", std::to_string(alice.x()), "--y", std::to_string(alice.y())},
                    peer_log);
  ::unsetenv("CYCLONEDDS_URI");
  ASSERT_TRUE(peer.started());
  std::optional<int> code;
  for (std::uint64_t f = 0; f < 400 && !(code = peer.wait_for_exit(0ms)); ++f) {
    const TimeNs t = SystemClock::instance().now_ns();
    for (int c = 0; c < 2; ++c) {
      pomnet::Silhouette s;
      s.room(room.id());
      s.camera(room.cameras(c).id());
      s.schema_version(1);
      s.capture_time_ns(t);
      s.frame_number(f);
      s.width(static_cast<uint16_t>(room.cameras(c).view_width()));
      s.height(static_cast<uint16_t>(room.cameras(c).view_height()));
      s.mask(testing::ideal_mask_rle(room, c, {alice}));
      silhouettes.write(s);
    }
    std::this_thread::sleep_for(40ms);
  }
  if (!code) code = peer.wait_for_exit(10s);
  const std::string out = peer.log();
  ASSERT_TRUE(code.has_value()) << out;
  EXPECT_EQ(*code, 0) << out;
  EXPECT_GT(count_of(out, "silhouettes"), 50) << out;
  EXPECT_GT(count_of(out, "detections"), 25) << out << server.log();
  EXPECT_GT(count_of(out, "tagged"), 10) << "Cyclone's UwbReading must reach the fusion server\n"
                                         << out << server.log();
  EXPECT_GT(tagged_at_test.load(), 10) << out;

  EXPECT_EQ(server.stop(3s).value_or(-1), 0) << server.log();
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace pomnet
