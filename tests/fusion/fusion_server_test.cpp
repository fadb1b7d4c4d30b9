// The real pomnet-fusion-server over loopback DDS: the test publishes
// silhouettes and UWB readings like the edge processes and receives the
// server's Detections and OccupancyMaps.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "Detections.h"
#include "OccupancyMap.h"
#include "Silhouette.h"
#include "UwbReading.h"
#include "pomnet/child_process.hpp"
#include "pomnet/clock.hpp"
#include "pomnet/config/room.hpp"
#include "pomnet/dds/endpoint.hpp"
#include "pomnet/dds/participant.hpp"
#include "pomnet/dds/partition.hpp"
#include "pomnet/exit_codes.hpp"
#include "pomnet/geometry.hpp"
#include "pomnet/rle.hpp"
#include "../support/ideal_mask.hpp"
#include "../support/test_domain.hpp"
#include "../support/wait.hpp"

namespace pomnet::fusion {
namespace {

using namespace std::chrono_literals;

const std::string kRoomFile = POMNET_SOURCE_DIR "/tests/data/test-room.textproto";
const std::string kProfile = POMNET_SOURCE_DIR "/deploy/profiles/loopback.xml";

class FusionServerProcess : public ::testing::Test {
 protected:
  const int kDomain = pomnet::test::unique_domain();

  void SetUp() override {
    auto room = config::load_room(kRoomFile);
    ASSERT_TRUE(room.ok()) << room.error();
    room_ = *room;
    log_ = (std::filesystem::temp_directory_path() / ("fusion-server-test-" + std::to_string(::getpid()) + ".log")).string();
    server_ = std::make_unique<ChildProcess>(
        std::vector<std::string>{POMNET_FUSION_SERVER, "--room", kRoomFile, "--profile", kProfile,
                                 "--domain", std::to_string(kDomain)},
        log_);
    ASSERT_TRUE(server_->started());
    participant_ = std::make_unique<dds::Participant>(
        dds::ParticipantOptions{.domain_id = kDomain, .profile_file = kProfile, .profile_name = {}, .name = "test"});
    const std::vector<std::string> partition{dds::partition_for_room(room_.id())};
    silhouettes_ = std::make_unique<dds::Writer<pomnet::Silhouette>>(*participant_, dds::WriterOptions{.partitions = partition, .qos = {}});
    uwb_ = std::make_unique<dds::Writer<pomnet::UwbReading>>(*participant_, dds::WriterOptions{.partitions = partition, .qos = {}});
    detections_ = std::make_unique<dds::Reader<pomnet::Detections>>(
        *participant_, dds::ReaderOptions{.partitions = partition, .qos = {}}, [this](const pomnet::Detections& d) {
          std::lock_guard lock(mutex_);
          received_.push_back(d);
        });
    maps_ = std::make_unique<dds::Reader<pomnet::OccupancyMap>>(
        *participant_, dds::ReaderOptions{.partitions = partition, .qos = {}},
        [this](const pomnet::OccupancyMap&) { maps_received_.fetch_add(1); });
    ASSERT_TRUE(silhouettes_->wait_for_matched(1, 20s)) << server_->log();
    ASSERT_TRUE(detections_->wait_for_matched(1, 20s)) << server_->log();
  }

  void TearDown() override {
    detections_.reset();
    maps_.reset();
    uwb_.reset();
    silhouettes_.reset();
    participant_.reset();
    if (server_) server_->stop();
  }

  void publish_frame(const std::string& camera, int camera_index, std::uint64_t frame, TimeNs t,
                     Eigen::Vector2d at) {
    pomnet::Silhouette s;
    s.room(room_.id());
    s.camera(camera);
    s.schema_version(1);
    s.capture_time_ns(t);
    s.frame_number(frame);
    s.width(static_cast<uint16_t>(room_.cameras(camera_index).view_width()));
    s.height(static_cast<uint16_t>(room_.cameras(camera_index).view_height()));
    s.mask(testing::ideal_mask_rle(room_, camera_index, {at}));
    silhouettes_->write(s);
  }

  void publish_tag(const std::string& tag, TimeNs t, double x, double y) {
    pomnet::UwbReading r;
    r.room(room_.id());
    r.tag(tag);
    r.schema_version(1);
    r.capture_time_ns(t);
    r.x(x);
    r.y(y);
    r.z(1.0);
    r.sigma(0.2);
    uwb_->write(r);
  }

  std::vector<pomnet::Detections> received() {
    std::lock_guard lock(mutex_);
    return received_;
  }

  config::Room room_;
  std::string log_;
  std::unique_ptr<ChildProcess> server_;
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<dds::Writer<pomnet::Silhouette>> silhouettes_;
  std::unique_ptr<dds::Writer<pomnet::UwbReading>> uwb_;
  std::unique_ptr<dds::Reader<pomnet::Detections>> detections_;
  std::unique_ptr<dds::Reader<pomnet::OccupancyMap>> maps_;
  std::mutex mutex_;
  std::vector<pomnet::Detections> received_;
  std::atomic<int> maps_received_{0};
};

TEST_F(FusionServerProcess, PublishesTaggedDetectionsAndKeepsGoingWhenACameraVanishesAndReturns) {
  const Eigen::Vector2d alice(1.6, 2.4);
  auto& clock = SystemClock::instance();
  constexpr int kFrames = 60;
  for (int f = 0; f < kFrames; ++f) {
    const TimeNs t = clock.now_ns();
    if (f % 5 == 0) publish_tag("7", t, alice.x() + 0.1, alice.y() - 0.1);
    publish_frame("a", 0, f, t, alice);
    // Camera b vanishes for the middle third, then comes back.
    const bool b_up = f < kFrames / 3 || f >= 2 * kFrames / 3;
    if (b_up) publish_frame("b", 1, f, t - 3 * kNsPerMs, alice);
    std::this_thread::sleep_for(40ms);
  }
  pomnet::test::wait_until_settled([&] { return received().size(); });
  const auto got = received();
  ASSERT_GE(got.size(), static_cast<std::size_t>(kFrames * 3 / 4)) << server_->log();
  EXPECT_GE(maps_received_.load(), kFrames * 3 / 4);

  int tagged = 0, with_both = 0, with_a_only = 0;
  for (const auto& d : got) {
    if (d.cameras_used().size() == 2) ++with_both;
    if (d.cameras_used() == std::vector<std::string>{"a"}) ++with_a_only;
    for (const auto& det : d.detections()) {
      if (det.tag() == "7") {
        ++tagged;
        EXPECT_EQ(det.person(), "alice");
        EXPECT_NEAR(det.x(), alice.x(), 0.3);
        EXPECT_NEAR(det.y(), alice.y(), 0.3);
      }
    }
    EXPECT_GT(d.latency_ns(), 0);
    EXPECT_LT(d.latency_ns(), 2 * kNsPerSecond);
  }
  EXPECT_GE(with_both, kFrames / 2);
  EXPECT_GE(with_a_only, kFrames / 5) << "the room must go on with camera a alone";
  // Camera b is back in the last sets.
  ASSERT_FALSE(got.empty());
  EXPECT_EQ(got.back().cameras_used().size(), 2u);
  EXPECT_GE(tagged, kFrames / 2);

  // SIGTERM: a clean exit, soon.
  const auto code = server_->stop(3s);
  ASSERT_TRUE(code.has_value()) << "did not stop within 3 s\n" << server_->log();
  EXPECT_EQ(*code, 0) << server_->log();
}

TEST(FusionServerArguments, BadRoomFileIsOneClearLine) {
  const auto log = (std::filesystem::temp_directory_path() / "fusion-server-bad-room.log").string();
  ChildProcess p({POMNET_FUSION_SERVER, "--room", "/nonexistent/room.textproto"}, log);
  const auto code = p.wait_for_exit(10s);
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, kExitConfig);
  EXPECT_NE(p.log().find("/nonexistent/room.textproto"), std::string::npos) << p.log();
}

TEST(FusionServerArguments, UnknownOptionIsAUsageError) {
  const auto log = (std::filesystem::temp_directory_path() / "fusion-server-bad-option.log").string();
  ChildProcess p({POMNET_FUSION_SERVER, "--frobnicate"}, log);
  const auto code = p.wait_for_exit(10s);
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 2);
  EXPECT_NE(p.log().find("--frobnicate"), std::string::npos) << p.log();
}

TEST(FusionServerArguments, WholeNumbersOutsideTheirRangeAreUsageErrorsNamingTheOption) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"--max-wait-ms", {"-1", "many", "60001"}},
      {"--threads", {"0", "2x", "257"}},
      {"--ownership-strength", {"-1", "strong"}}};
  for (const auto& [option, values] : cases) {
    for (const auto& value : values) {
      const auto log = (std::filesystem::temp_directory_path() / "fusion-server-bad-number.log").string();
      ChildProcess p({POMNET_FUSION_SERVER, "--room", kRoomFile, option, value}, log);
      const auto code = p.wait_for_exit(10s);
      ASSERT_TRUE(code.has_value());
      EXPECT_EQ(*code, 2) << option << " " << value;
      EXPECT_NE(p.log().find(option + ": needs a whole number"), std::string::npos) << p.log();
    }
  }
}

}  // namespace
}  // namespace pomnet::fusion
