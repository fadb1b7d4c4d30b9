#pragma once
// Shared by the DDS tests: participants on the loopback profile, a domain and
// partition unique to this test process (ctest runs each test in its own
// process, two at a time), and "publish until received" with bounded waits,
// because a match does not mean the reader is ready (FASTDDS-NOTES.md).

#include <unistd.h>

#include <chrono>
#include <string>

#include "pomnet/dds/endpoint.hpp"
#include "pomnet/dds/participant.hpp"
#include "../support/test_domain.hpp"

namespace pomnet::dds::test {

inline std::string loopback_profile() { return POMNET_SOURCE_DIR "/deploy/profiles/loopback.xml"; }

// Leased for this process (tests/support/test_domain.hpp).
inline int test_domain() { return pomnet::test::unique_domain(); }

inline ParticipantOptions loopback_options(const std::string& name) {
  ParticipantOptions o;
  o.domain_id = test_domain();
  o.profile_file = loopback_profile();
  o.name = name;
  return o;
}

// A room id no other test process uses.
inline std::string unique_room(const std::string& base) {
  return base + "-" + std::to_string(::getpid());
}

// Waits for the match, then writes `sample` every 50 ms until the reader has
// received `count` samples in all; false after `timeout`.
template <typename T>
bool write_until_received(Writer<T>& writer, ReaderBase& reader, const T& sample, std::uint64_t count = 1,
                          std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  if (!writer.wait_for_matched(1, timeout)) return false;
  while (std::chrono::steady_clock::now() < deadline) {
    writer.write(sample);
    if (reader.wait_for_received(count, std::chrono::milliseconds(50))) return true;
  }
  return false;
}

}  // namespace pomnet::dds::test
