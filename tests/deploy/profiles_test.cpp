// The deploy/profiles files: each one loads and carries every topic between
// two participants (`pomnet dds-check`) on this host: (a) multicast
// discovery as is, (b) initial peers and (c) discovery-server clients with
// the example site's addresses rewritten to 127.0.0.1, (c) against real
// fast-discovery-server processes, also with the primary server dead. And
// pomnet-qos.xml equals the QoS pomnet sets in code.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastrtps/attributes/PublisherAttributes.h>
#include <fastrtps/attributes/SubscriberAttributes.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>

#include "deploy_test_util.hpp"
#include "pomnet/child_process.hpp"
#include "pomnet/dds/qos.hpp"
#include "pomnet/dds/topics.hpp"
#include "../support/test_domain.hpp"

namespace pomnet {
namespace {

using namespace std::chrono_literals;
using deploy_test::profile_for_this_host;
using deploy_test::temp_path;
using deploy_test::write_temp;

const std::string kProfiles = POMNET_SOURCE_DIR "/deploy/profiles/";
constexpr const char* kDiscoveryServer = "/usr/bin/fast-discovery-server";

// Runs `pomnet dds-check` with the profile; returns its exit code (-1 when it
// hung) and leaves its output in log.
int dds_check(const std::string& profile, int domain, std::string& log, int timeout_s = 20) {
  const std::string log_path = temp_path("dds-check-" + std::to_string(domain) + ".log");
  ChildProcess p({POMNET_TOOL, "dds-check", "--profile", profile, "--domain", std::to_string(domain), "--timeout",
                  std::to_string(timeout_s)},
                 log_path);
  if (!p.started()) return -2;
  const auto code = p.wait_for_exit(std::chrono::seconds(timeout_s + 30));
  log = p.log();
  std::filesystem::remove(log_path);
  return code.value_or(-1);
}

TEST(DeployProfiles, LanMulticastCarriesEveryTopic) {
  std::string log;
  EXPECT_EQ(dds_check(kProfiles + "lan-multicast.xml", pomnet::test::unique_domain(), log), 0) << log;
  EXPECT_NE(log.find("OK, every sample arrived"), std::string::npos) << log;
}

TEST(DeployProfiles, LanUnicastInitialPeersCarriesEveryTopic) {
  const std::string profile =
      write_temp("lan-unicast.xml", profile_for_this_host(kProfiles + "lan-unicast.xml"));
  std::string log;
  EXPECT_EQ(dds_check(profile, pomnet::test::unique_domain(1), log), 0) << log;
  std::filesystem::remove(profile);
}

TEST(DeployProfiles, DiscoveryServerClientsWithPrimaryAndBackup) {
  if (!std::filesystem::exists(kDiscoveryServer))
    GTEST_SKIP() << kDiscoveryServer << " not installed (Debian package fastdds-tools)";
  const int port = pomnet::test::unique_port_pair();
  const std::string profile =
      write_temp("lan-ds.xml", profile_for_this_host(kProfiles + "lan-discovery-server-client.xml", port));
  const std::string log0 = temp_path("ds0.log"), log1 = temp_path("ds1.log");
  auto primary = std::make_unique<ChildProcess>(
      std::vector<std::string>{kDiscoveryServer, "-i", "0", "-l", "127.0.0.1", "-p", std::to_string(port)}, log0);
  ChildProcess backup({kDiscoveryServer, "-i", "1", "-l", "127.0.0.1", "-p", std::to_string(port + 1)}, log1);
  ASSERT_TRUE(primary->started() && backup.started());

  std::string log;
  EXPECT_EQ(dds_check(profile, pomnet::test::unique_domain(2), log), 0) << log << "\nprimary:\n" << primary->log();

  // The primary dies: discovery goes on through the backup.
  primary->stop(2s);
  primary.reset();
  EXPECT_EQ(dds_check(profile, pomnet::test::unique_domain(2), log), 0) << log << "\nbackup:\n" << backup.log();

  // No server at all: nothing is discovered, so the check can fail.
  backup.stop(2s);
  EXPECT_NE(dds_check(profile, pomnet::test::unique_domain(2), log, 3), 0) << log;
  std::filesystem::remove(profile);
  std::filesystem::remove(log0);
  std::filesystem::remove(log1);
}

template <typename T>
void expect_profile_matches_code(const std::string& name) {
  namespace fdds = eprosima::fastdds::dds;
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  ASSERT_EQ(factory->load_XML_profiles_file(kProfiles + "pomnet-qos.xml"), ReturnCode_t::RETCODE_OK);
  // Fast DDS 2.9 has no public getter of a data_writer profile's QoS but the
  // XMLProfileManager; compare the fields pomnet sets.
  eprosima::fastrtps::PublisherAttributes pa;
  eprosima::fastrtps::SubscriberAttributes sa;
  ASSERT_EQ(eprosima::fastrtps::xmlparser::XMLProfileManager::fillPublisherAttributes(name, pa),
            eprosima::fastrtps::xmlparser::XMLP_ret::XML_OK)
      << name;
  ASSERT_EQ(eprosima::fastrtps::xmlparser::XMLProfileManager::fillSubscriberAttributes(name, sa),
            eprosima::fastrtps::xmlparser::XMLP_ret::XML_OK)
      << name;
  const auto wq = dds::default_writer_qos<T>();
  const auto rq = dds::default_reader_qos<T>();
  EXPECT_EQ(pa.qos.m_reliability.kind, wq.reliability().kind) << name;
  EXPECT_EQ(pa.qos.m_durability.kind, wq.durability().kind) << name;
  EXPECT_EQ(pa.topic.historyQos.kind, wq.history().kind) << name;
  EXPECT_EQ(pa.topic.historyQos.depth, wq.history().depth) << name;
  EXPECT_EQ(pa.topic.resourceLimitsQos.max_instances, wq.resource_limits().max_instances) << name;
  EXPECT_EQ(pa.topic.resourceLimitsQos.max_samples, wq.resource_limits().max_samples) << name;
  EXPECT_EQ(pa.topic.resourceLimitsQos.max_samples_per_instance, wq.resource_limits().max_samples_per_instance)
      << name;
  EXPECT_EQ(pa.historyMemoryPolicy, wq.endpoint().history_memory_policy) << name;
  if (wq.reliability().kind == eprosima::fastdds::dds::RELIABLE_RELIABILITY_QOS) {
    EXPECT_EQ(pa.qos.m_reliability.max_blocking_time, wq.reliability().max_blocking_time) << name;
  }
  EXPECT_EQ(pa.qos.m_ownership.kind, wq.ownership().kind) << name;
  EXPECT_EQ(pa.qos.m_ownershipStrength.value, 0u) << name;  // pomnet's servers set their own
  EXPECT_EQ(pa.qos.m_liveliness.kind, wq.liveliness().kind) << name;
  EXPECT_EQ(pa.qos.m_liveliness.lease_duration, wq.liveliness().lease_duration) << name;
  EXPECT_EQ(pa.qos.m_liveliness.announcement_period, wq.liveliness().announcement_period) << name;
  EXPECT_EQ(sa.qos.m_reliability.kind, rq.reliability().kind) << name;
  EXPECT_EQ(sa.qos.m_ownership.kind, rq.ownership().kind) << name;
  EXPECT_EQ(sa.qos.m_liveliness.kind, rq.liveliness().kind) << name;
  EXPECT_EQ(sa.qos.m_liveliness.lease_duration, rq.liveliness().lease_duration) << name;
  EXPECT_EQ(sa.qos.m_durability.kind, rq.durability().kind) << name;
  EXPECT_EQ(sa.topic.historyQos.depth, rq.history().depth) << name;
  EXPECT_EQ(sa.topic.resourceLimitsQos.max_instances, rq.resource_limits().max_instances) << name;
  EXPECT_EQ(sa.topic.resourceLimitsQos.max_samples_per_instance, rq.resource_limits().max_samples_per_instance)
      << name;
  EXPECT_EQ(sa.historyMemoryPolicy, rq.endpoint().history_memory_policy) << name;
}

TEST(DeployProfiles, QosProfilesEqualWhatPomnetSetsInCode) {
  expect_profile_matches_code<pomnet::Silhouette>(std::string(dds::kSilhouettesTopic));
  expect_profile_matches_code<pomnet::UwbReading>(std::string(dds::kUwbTopic));
  expect_profile_matches_code<pomnet::OccupancyMap>(std::string(dds::kOccupancyTopic));
  expect_profile_matches_code<pomnet::Detections>(std::string(dds::kDetectionsTopic));
  expect_profile_matches_code<pomnet::Tracks>(std::string(dds::kTracksTopic));
  expect_profile_matches_code<pomnet::NodeStatus>(std::string(dds::kStatusTopic));
}

}  // namespace
}  // namespace pomnet
