// A standby fusion server: two real pomnet-fusion-server processes serve the
// same room, the primary with --ownership-strength 200, the standby with 100,
// fed by one room publisher, over the loopback profile. Detections are
// OWNERSHIP EXCLUSIVE (common/dds/qos.hpp), so while both live a reader gets
// each frame set once, from the primary only. Then the primary is killed with
// SIGKILL (no goodbye on DDS): the reader gets the standby's sets within the
// liveliness lease (750 ms) of the kill; restarted, the primary takes the
// room back.
//
// Which server a sample came from: each server numbers its sets from 0
// (set_number), and the standby starts seconds after the primary, so its
// numbers are far lower (deploy_test::analyse_take_over).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "NodeStatus.h"
#include "deploy_test_util.hpp"
#include "pomnet/child_process.hpp"
#include "pomnet/dds/endpoint.hpp"
#include "pomnet/dds/participant.hpp"
#include "../support/test_domain.hpp"

namespace pomnet {
namespace {

using namespace std::chrono_literals;
using deploy_test::kLoopbackProfile;
using deploy_test::kTestRoomFile;
using deploy_test::temp_path;

// Published sets of a node, from its NodeStatus heartbeats.
class PublishedSets {
 public:
  explicit PublishedSets(dds::Participant& participant)
      : reader_(participant, {}, [this](const pomnet::NodeStatus& s) {
          for (const auto& c : s.counters())
            if (c.name() == "sets_published") {
              std::lock_guard lock(mutex_);
              sets_[s.node()] = c.value();
            }
        }) {}
  std::uint64_t of(const std::string& node) const {
    std::lock_guard lock(mutex_);
    const auto it = sets_.find(node);
    return it == sets_.end() ? 0 : it->second;
  }

 private:
  mutable std::mutex mutex_;
  std::map<std::string, std::uint64_t> sets_;
  dds::Reader<pomnet::NodeStatus> reader_;
};

TEST(StandbyFusionServer, OnlyThePrimaryIsSeenAndTheStandbyTakesOverWithinALease) {
  const int domain = pomnet::test::unique_domain();
  ChildProcess primary(deploy_test::fusion_server_args({kTestRoomFile}, kLoopbackProfile, domain,
                                                       {"--ownership-strength", "200", "--node-name", "primary"}),
                       temp_path("standby-primary.log"));
  ChildProcess edge(deploy_test::room_publisher_args(kTestRoomFile, 30, kLoopbackProfile, domain),
                    temp_path("standby-edge.log"));
  ASSERT_TRUE(primary.started() && edge.started());
  dds::Participant participant(deploy_test::test_participant(domain));
  deploy_test::DetectionsLog detections(participant, "test-room");
  PublishedSets published(participant);
  ASSERT_TRUE(detections.wait_for(75, 20s)) << primary.log() << edge.log();

  ChildProcess standby(deploy_test::fusion_server_args({kTestRoomFile}, kLoopbackProfile, domain,
                                                       {"--ownership-strength", "100", "--node-name", "standby"}),
                       temp_path("standby-standby.log"));
  ASSERT_TRUE(standby.started());
  // Both live and publishing: the standby's heartbeat counts its sets.
  const auto until = std::chrono::steady_clock::now() + 20s;
  while (published.of("standby/test-room") < 50 && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(50ms);
  ASSERT_GE(published.of("standby/test-room"), 50u) << standby.log();
  // pomnet doctor lists both, strongest first. A new participant may take a
  // few seconds to discover everyone on a loaded machine: up to three looks.
  const std::string both = "detections writers (ownership, strongest live one is used): primary strength 200, "
                           "standby strength 100\n";
  std::string doctor_out;
  for (int look = 0; look < 3 && doctor_out.find(both) == std::string::npos; ++look) {
    ChildProcess doctor(deploy_test::doctor_args(2.5, {kTestRoomFile}, kLoopbackProfile, domain),
                        temp_path("standby-doctor.log"));
    EXPECT_TRUE(doctor.wait_for_exit(20s).has_value());
    doctor_out = doctor.log();
  }
  EXPECT_NE(doctor_out.find(both), std::string::npos) << doctor_out;

  const std::int64_t killed_at = deploy_test::now_ns();
  primary.signal(SIGKILL);
  ASSERT_TRUE(detections.wait_for(detections.size() + 50, 10s)) << standby.log();

  // While both lived: one sample per set, all from the primary; after the
  // kill: the standby's, still one per set, in order.
  const auto t = deploy_test::analyse_take_over(detections.sets(), killed_at);
  if (std::getenv("POMNET_DEBUG_STANDBY"))
    for (const auto& a : detections.sets())
      std::printf("%.3f %llu %lld %s\n", (a.at_ns - killed_at) / 1e9, (unsigned long long)a.set_number,
                  (long long)a.set_time_ns, a.cameras.c_str());
  for (const auto& p : t.problems) ADD_FAILURE() << p;
  EXPECT_GT(t.from_primary, 50u);
  ASSERT_GT(t.from_standby, 25u) << "no sets of the standby arrived\n" << standby.log();
  std::printf("standby took over %.3f s after the primary was killed (%zu sets before, %zu after)\n", t.gap_s,
              t.from_primary, t.from_standby);
  // The reader declares the primary not alive one liveliness lease (750 ms,
  // MANUAL_BY_TOPIC: common/dds/qos.cpp) after its last set, which came at
  // most one frame (40 ms) before the kill; the standby's next set follows
  // within a frame. Measured here 0.72-0.76 s; 1.2 s leaves 0.4 s for
  // timer and scheduling delays on a loaded 2-core machine.
  EXPECT_LT(t.gap_s, 1.2);
  EXPECT_GT(t.gap_s, 0.0);

  // The primary comes back: readers switch back to it (its numbering starts
  // again at 0, below the standby's), and the standby is shadowed again.
  const std::size_t before_restart = detections.size();
  ChildProcess again(deploy_test::fusion_server_args({kTestRoomFile}, kLoopbackProfile, domain,
                                                     {"--ownership-strength", "200", "--node-name", "primary"}),
                     temp_path("standby-primary-again.log"));
  const auto back_until = std::chrono::steady_clock::now() + 15s;
  std::size_t switched = 0;
  while (switched == 0 && std::chrono::steady_clock::now() < back_until) {
    std::this_thread::sleep_for(100ms);
    const auto sets = detections.sets();
    for (std::size_t k = std::max<std::size_t>(before_restart, 1); k < sets.size(); ++k)
      if (sets[k].set_number < sets[k - 1].set_number) switched = k;
  }
  ASSERT_GT(switched, 0u) << "the restarted primary never took the room back\n" << again.log();
  ASSERT_TRUE(detections.wait_for(switched + 26, 5s));
  const auto after = detections.sets();
  for (std::size_t k = switched + 1; k < switched + 26; ++k)
    EXPECT_GT(after[k].set_number, after[k - 1].set_number) << "standby sets still read after the primary's return";

  edge.stop(3s);
  EXPECT_EQ(again.stop(3s).value_or(-1), 0) << again.log();
  EXPECT_EQ(standby.stop(3s).value_or(-1), 0) << standby.log();
  std::system("fastdds shm clean >/dev/null 2>&1");  // the killed primary's segments
}

TEST(StandbyFusionServer, BadOwnershipStrengthIsOneClearLine) {
  ChildProcess p({POMNET_FUSION_SERVER, "--room", kTestRoomFile, "--ownership-strength", "high"},
                 temp_path("standby-bad.log"));
  EXPECT_EQ(p.wait_for_exit(10s).value_or(-1), 2);
  EXPECT_NE(p.log().find("--ownership-strength"), std::string::npos) << p.log();
}

}  // namespace
}  // namespace pomnet
