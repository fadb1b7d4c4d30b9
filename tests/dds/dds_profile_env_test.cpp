// FASTRTPS_DEFAULT_PROFILES_FILE takes effect because Participant calls
// load_profiles() before reading the default QoS (FASTDDS-NOTES.md). Its own
// executable: Fast DDS reads the environment's file once per process.
#include <gtest/gtest.h>

#include <cstdlib>

#include "dds_test_util.hpp"

namespace pomnet::dds {
namespace {

TEST(ProfileEnv, DefaultProfilesFileFromEnvironmentTakesEffect) {
  ASSERT_EQ(::setenv("FASTRTPS_DEFAULT_PROFILES_FILE", test::loopback_profile().c_str(), 1), 0);
  ParticipantOptions o;
  o.domain_id = test::test_domain();
  Participant p(o);
  // The name set in deploy/profiles/loopback.xml, not Fast DDS's default.
  EXPECT_EQ(p.name(), "pomnet-loopback");
  // And its transports: built-ins off, so the participant listens on loopback only.
  EXPECT_FALSE(p.get().get_qos().transport().use_builtin_transports);
}

}  // namespace
}  // namespace pomnet::dds
