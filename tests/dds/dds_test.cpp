#include <gtest/gtest.h>

#include <csignal>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <set>
#include <vector>

#include "dds_test_util.hpp"
#include "pomnet/dds/partition.hpp"
#include "pomnet/dds/shutdown.hpp"
#include "pomnet/dds/status_reporter.hpp"
#include "pomnet/dds/topics.hpp"

namespace pomnet::dds {
namespace {

using namespace std::chrono_literals;
using test::loopback_options;
using test::unique_room;
using test::write_until_received;

// One sample of each topic type with every field set.
pomnet::Silhouette make_sample(const pomnet::Silhouette*, const std::string& room) {
  pomnet::Silhouette s;
  s.room(room);
  s.camera("cam0");
  s.schema_version(1);
  s.capture_time_ns(1'700'000'000'123'456'789);
  s.frame_number(42);
  s.width(160);
  s.height(120);
  s.mask({0x80, 0x01, 0x05, 0x07, 0x00, 0xff});
  return s;
}
pomnet::UwbReading make_sample(const pomnet::UwbReading*, const std::string& room) {
  pomnet::UwbReading s;
  s.room(room);
  s.tag("12345678901234");
  s.schema_version(1);
  s.capture_time_ns(1'700'000'000'000'000'001);
  s.x(1.5);
  s.y(-2.25);
  s.z(1.1);
  s.sigma(0.15);
  s.quality(0.5f);
  s.person("alice");
  return s;
}
pomnet::OccupancyMap make_sample(const pomnet::OccupancyMap*, const std::string& room) {
  pomnet::OccupancyMap s;
  s.room(room);
  s.schema_version(1);
  s.set_time_ns(1'700'000'000'000'000'002);
  s.set_number(7);
  s.cells_x(3);
  s.cells_y(2);
  s.origin_x(0.1);
  s.origin_y(0.1);
  s.cell_size(0.2);
  s.probability({0.f, 0.1f, 0.9f, 1.f, 0.5f, 0.25f});
  s.iterations(17);
  s.converged(true);
  s.cameras_used({"cam0", "cam1"});
  s.cameras_missing({"cam2"});
  s.tags_used({"1"});
  return s;
}
pomnet::Detections make_sample(const pomnet::Detections*, const std::string& room) {
  pomnet::Detections s;
  s.room(room);
  s.schema_version(1);
  s.set_time_ns(1'700'000'000'000'000'003);
  s.set_number(7);
  pomnet::Detection d;
  d.x(2.0);
  d.y(3.0);
  d.probability(0.9f);
  d.mass(2.5f);
  d.cell(11);
  d.tag("1");
  d.person("bob");
  s.detections({d, d});
  s.latency_ns(12'000'000);
  s.cameras_used({"cam0"});
  return s;
}
pomnet::NodeStatus make_sample(const pomnet::NodeStatus*, const std::string& room) {
  StatusSnapshot snap;
  snap.counters = {{"frames_in", 10}, {"dropped_x", 2}};
  snap.gauges = {{"fps", 25.0}};
  snap.errors = {"oops"};
  snap.state = "running";
  snap.queue_depth = 3;
  return build_node_status({.node = "test/" + room, .kind = "test", .room = room, .period = std::chrono::milliseconds(1000), .rate_counter = "", .partitions = {}}, snap, 5, 1.5, 25.0);
}

template <typename T>
class RoundTrip : public ::testing::Test {};
using TopicTypes = ::testing::Types<pomnet::Silhouette, pomnet::UwbReading, pomnet::OccupancyMap,
                                    pomnet::Detections, pomnet::NodeStatus>;
TYPED_TEST_SUITE(RoundTrip, TopicTypes);

// Every topic type goes from one participant to another over loopback,
// field for field.
TYPED_TEST(RoundTrip, PublishedSampleArrivesIntact) {
  const std::string room = unique_room("rt");
  const TypeParam sent = make_sample(static_cast<const TypeParam*>(nullptr), room);
  Participant pub(loopback_options("pub"));
  Participant sub(loopback_options("sub"));
  std::mutex m;
  std::vector<TypeParam> got;
  Reader<TypeParam> reader(sub, {.partitions = {partition_for_room(room)}, .qos = std::nullopt},
                           [&](const TypeParam& s) {
                             std::lock_guard lock(m);
                             got.push_back(s);
                           });
  Writer<TypeParam> writer(pub, {.partitions = {partition_for_room(room)}, .qos = std::nullopt});
  ASSERT_TRUE(write_until_received(writer, reader, sent));
  std::lock_guard lock(m);
  ASSERT_FALSE(got.empty());
  EXPECT_TRUE(got.front() == sent);
  EXPECT_EQ(reader.callback_errors(), 0u);
  EXPECT_GT(writer.bytes(), 0u);
  EXPECT_EQ(writer.failed(), 0u);
  EXPECT_EQ(pub.get().get_qos().name().to_string(), "pub");
}

// Keyed topics take many instances (tags, cameras, nodes): Fast DDS's
// default limit of 10 would make the 11th key's write fail.
TEST(Qos, ManyInstancesPerWriter) {
  const std::string room = unique_room("keys");
  Participant pub(loopback_options("pub"));
  Participant sub(loopback_options("sub"));
  std::mutex m;
  std::set<std::string> tags;
  Reader<pomnet::UwbReading> reader(sub, {.partitions = {partition_for_room(room)}, .qos = std::nullopt},
                                    [&](const pomnet::UwbReading& s) {
                                      std::lock_guard lock(m);
                                      tags.insert(s.tag());
                                    });
  Writer<pomnet::UwbReading> writer(pub, {.partitions = {partition_for_room(room)}, .qos = std::nullopt});
  auto s = make_sample(static_cast<const pomnet::UwbReading*>(nullptr), room);
  ASSERT_TRUE(write_until_received(writer, reader, s));
  for (int round = 0; round < 100; ++round) {
    for (int k = 0; k < 50; ++k) {
      s.tag(std::to_string(k));
      EXPECT_TRUE(writer.write(s)) << "key " << k;
    }
    reader.wait_for_received(reader.received() + 50, 50ms);
    std::lock_guard lock(m);
    if (tags.size() >= 51) break;
  }
  EXPECT_EQ(writer.failed(), 0u);
  std::lock_guard lock(m);
  EXPECT_EQ(tags.size(), 51u);
}

TEST(Partition, Names) {
  EXPECT_EQ(partition_for_room("lab"), "pomnet.room.lab");
  EXPECT_EQ(partition_for_room("*"), "pomnet.room.*");
  EXPECT_EQ(partitions_for_rooms({"a", "b"}), (std::vector<std::string>{"pomnet.room.a", "pomnet.room.b"}));
}

// Room A's reader never sees room B's samples (it does not even match B's
// writer), while an all-rooms reader sees both.
TEST(Partition, RoomsAreIsolated) {
  const std::string a = unique_room("roomA");
  const std::string b = unique_room("roomB");
  Participant pub(loopback_options("pub"));
  Participant sub(loopback_options("sub"));
  std::mutex m;
  std::vector<std::string> seen_a, seen_all;
  Reader<pomnet::UwbReading> reader_a(sub, {.partitions = partitions_for_rooms({a}), .qos = std::nullopt},
                                      [&](const pomnet::UwbReading& s) {
                                        std::lock_guard lock(m);
                                        seen_a.push_back(s.room());
                                      });
  Reader<pomnet::UwbReading> reader_all(sub, {.partitions = partitions_for_rooms({"*"}), .qos = std::nullopt},
                                        [&](const pomnet::UwbReading& s) {
                                          std::lock_guard lock(m);
                                          seen_all.push_back(s.room());
                                        });
  Writer<pomnet::UwbReading> writer_a(pub, {.partitions = {partition_for_room(a)}, .qos = std::nullopt});
  Writer<pomnet::UwbReading> writer_b(pub, {.partitions = {partition_for_room(b)}, .qos = std::nullopt});
  ASSERT_TRUE(writer_a.wait_for_matched(2, 10s));
  ASSERT_TRUE(writer_b.wait_for_matched(1, 10s));
  const auto sa = make_sample(static_cast<const pomnet::UwbReading*>(nullptr), a);
  const auto sb = make_sample(static_cast<const pomnet::UwbReading*>(nullptr), b);
  // Until the all-rooms reader has both rooms' samples.
  bool both = false;
  for (int i = 0; i < 200 && !both; ++i) {
    writer_a.write(sa);
    writer_b.write(sb);
    reader_all.wait_for_received(reader_all.received() + 1, 50ms);
    std::lock_guard lock(m);
    both = std::count(seen_all.begin(), seen_all.end(), a) > 0 && std::count(seen_all.begin(), seen_all.end(), b) > 0;
  }
  ASSERT_TRUE(both);
  // B's writer matched only the all-rooms reader.
  EXPECT_EQ(writer_b.matched(), 1);
  EXPECT_EQ(writer_a.matched(), 2);
  std::lock_guard lock(m);
  ASSERT_FALSE(seen_a.empty());
  for (const auto& r : seen_a) EXPECT_EQ(r, a);
}

// A reader created where the writer is known already matches it inside its
// creation, before its listener is set; it still counts that writer.
TEST(Matching, ReaderCountsWritersKnownBeforeItExisted) {
  const std::string room = unique_room("late-reader");
  Participant pub(loopback_options("pub"));
  Participant sub(loopback_options("sub"));
  Writer<pomnet::UwbReading> writer(pub, {.partitions = {partition_for_room(room)}, .qos = std::nullopt});
  Reader<pomnet::UwbReading> first(sub, {.partitions = partitions_for_rooms({room}), .qos = std::nullopt},
                                   [](const pomnet::UwbReading&) {});
  ASSERT_TRUE(writer.wait_for_matched(1, 10s));  // sub knows the writer now
  Reader<pomnet::UwbReading> late(sub, {.partitions = partitions_for_rooms({room}), .qos = std::nullopt},
                                  [](const pomnet::UwbReading&) {});
  EXPECT_TRUE(late.wait_for_matched(1, 5s));
  EXPECT_EQ(late.matched(), 1);
  EXPECT_TRUE(writer.wait_for_matched(2, 5s));
}

// The profile file takes effect: the participant gets the profile's name and
// a named non-default profile is found.
TEST(Profile, FileAndNamedProfileTakeEffect) {
  const std::string path = std::string(POMNET_BINARY_DIR) + "/dds_test_profile_" +
                           std::to_string(::getpid()) + ".xml";
  {
    std::ofstream f(path);
    f << R"(<?xml version="1.0" encoding="UTF-8" ?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"><profiles>
  <participant profile_name="probe_named"><rtps><name>probe-named</name></rtps></participant>
  <participant profile_name="probe_default" is_default_profile="true"><rtps><name>probe-default</name></rtps></participant>
</profiles></dds>)";
  }
  ParticipantOptions o;
  o.domain_id = test::test_domain();
  o.profile_file = path;
  o.profile_name = "probe_named";
  {
    Participant p(o);
    EXPECT_EQ(p.name(), "probe-named");
  }
  o.profile_name.clear();
  {
    Participant p(o);
    EXPECT_EQ(p.name(), "probe-default");
  }
  o.profile_name = "no_such_profile";
  EXPECT_THROW(Participant{o}, std::runtime_error);
  std::remove(path.c_str());
}

TEST(Profile, MissingFileIsAClearError) {
  ParticipantOptions o;
  o.profile_file = "/nonexistent/profile.xml";
  try {
    Participant p(o);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/profile.xml"), std::string::npos) << e.what();
  }
}

TEST(Options, ParsesDdsOptions) {
  ParticipantOptions o;
  CLI::App app{"", "x"};
  options::setup(app);
  add_participant_options(app, o);
  const char* args[] = {"x", "--domain", "7", "--profile", "f.xml", "--profile-name", "p"};
  ASSERT_EQ(options::try_parse(app, 7, args).kind, options::Outcome::Kind::kGoOn);
  EXPECT_EQ(o.domain_id, 7);
  EXPECT_EQ(o.profile_file, "f.xml");
  EXPECT_EQ(o.profile_name, "p");
  const std::string help = options::help(app);
  for (const char* opt : {"--domain N", "--profile FILE", "--profile-name NAME", "(default 0)"})
    EXPECT_NE(help.find(opt), std::string::npos) << opt << "\n" << help;

  ParticipantOptions bad;
  CLI::App app2{"", "x"};
  options::setup(app2);
  add_participant_options(app2, bad);
  const char* too_big[] = {"x", "--domain", "300"};
  const auto outcome = options::try_parse(app2, 3, too_big);
  EXPECT_EQ(outcome.kind, options::Outcome::Kind::kError);
  EXPECT_EQ(outcome.exit_code(), 2);
  EXPECT_NE(outcome.text.find("--domain"), std::string::npos) << outcome.text;
}

// A throwing callback is caught on the listener thread and counted; the
// reader goes on delivering.
TEST(Reader, CallbackExceptionIsSwallowedAndCounted) {
  const std::string room = unique_room("throw");
  Participant pub(loopback_options("pub"));
  Participant sub(loopback_options("sub"));
  std::atomic<int> calls{0};
  Reader<pomnet::Detections> reader(sub, {.partitions = {partition_for_room(room)}, .qos = std::nullopt},
                                    [&](const pomnet::Detections&) {
                                      if (calls.fetch_add(1) == 0) throw std::runtime_error("boom");
                                    });
  Writer<pomnet::Detections> writer(pub, {.partitions = {partition_for_room(room)}, .qos = std::nullopt});
  const auto s = make_sample(static_cast<const pomnet::Detections*>(nullptr), room);
  ASSERT_TRUE(write_until_received(writer, reader, s, 3));
  EXPECT_EQ(reader.callback_errors(), 1u);
  EXPECT_GE(calls.load(), 3);
}

// The reporter publishes the registry's counters, gauges, errors and state;
// content times come from the injected clock.
TEST(StatusReporter, PublishesCountersAndLateJoinerSeesLastHeartbeat) {
  const std::string node = "test/" + unique_room("node");
  Participant pub(loopback_options("pub"));
  Participant sub(loopback_options("sub"));
  StatusRegistry registry;
  registry.counter("readings_in").inc(10);
  registry.counter("dropped_nan").inc(3);
  registry.gauge("rate/tag/1").set(9.5);
  registry.add_error("bad packet");
  registry.set_state("running");
  ManualClock clock(1'000 * kNsPerSecond);
  StatusReporter reporter(pub, registry,
                          {.node = node, .kind = "test", .room = "lab", .period = 1000ms,
                           .rate_counter = "readings_in", .partitions = {}},
                          clock);
  clock.advance(2 * kNsPerSecond);
  ASSERT_TRUE(reporter.publish_now());  // before any reader exists

  std::mutex m;
  std::vector<pomnet::NodeStatus> got;
  auto keep = [&](const pomnet::NodeStatus& s) {
    if (s.node() != node) return;  // another test's node in the default partition
    std::lock_guard lock(m);
    got.push_back(s);
  };
  // A late joiner gets the last heartbeat (reliable, transient local).
  Reader<pomnet::NodeStatus> late(sub, {}, keep);
  ASSERT_TRUE(late.wait_for_received(1, 10s));
  {
    std::lock_guard lock(m);
    ASSERT_EQ(got.size(), 1u);
    const auto& s = got.front();
    EXPECT_EQ(s.kind(), "test");
    EXPECT_EQ(s.room(), "lab");
    EXPECT_EQ(s.state(), "running");
    EXPECT_EQ(s.time_ns(), 1'002 * kNsPerSecond);
    EXPECT_DOUBLE_EQ(s.uptime_s(), 2.0);
    EXPECT_DOUBLE_EQ(s.rate_hz(), 5.0);  // 10 readings over 2 s
    EXPECT_EQ(s.pid(), ::getpid());
    ASSERT_EQ(s.counters().size(), 2u);
    EXPECT_EQ(s.counters()[0].name(), "dropped_nan");
    EXPECT_EQ(s.counters()[0].value(), 3u);
    EXPECT_EQ(s.counters()[1].name(), "readings_in");
    ASSERT_EQ(s.gauges().size(), 1u);
    EXPECT_DOUBLE_EQ(s.gauges()[0].value(), 9.5);
    ASSERT_EQ(s.errors().size(), 1u);
  }
  // stop() sends a last heartbeat saying "stopped".
  registry.counter("dropped_nan").inc();
  reporter.stop();
  ASSERT_TRUE(late.wait_for_received(2, 10s));
  std::lock_guard lock(m);
  EXPECT_EQ(got.back().state(), "stopped");
  EXPECT_EQ(got.back().counters()[0].value(), 4u);
}

TEST(StatusReporter, ThreadPublishesEveryPeriod) {
  const std::string node = "test/" + unique_room("tick");
  Participant pub(loopback_options("pub"));
  Participant sub(loopback_options("sub"));
  StatusRegistry registry("running");
  std::atomic<int> mine{0};
  Reader<pomnet::NodeStatus> reader(sub, {}, [&](const pomnet::NodeStatus& s) {
    if (s.node() == node) mine.fetch_add(1);
  });
  StatusReporter reporter(pub, registry, {.node = node, .kind = "test", .room = "", .period = 100ms,
                                          .rate_counter = "", .partitions = {}});
  reporter.start();
  ASSERT_TRUE(reader.wait_for_received(3, 10s));
  reporter.stop();
  EXPECT_GE(reporter.published(), 3u);
}

TEST(StatusRegistry, CountsFromManyThreads) {
  StatusRegistry registry;
  StatusCounter& c = registry.counter("x");
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&] {
      for (int i = 0; i < 10000; ++i) c.inc();
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(registry.counter_value("x"), 40000u);
  EXPECT_EQ(&registry.counter("x"), &c);
  EXPECT_EQ(registry.counter_value("never"), 0u);
  registry.gauge("g").set(2.5);
  EXPECT_EQ(registry.gauge_value("g"), 2.5);
  EXPECT_EQ(registry.gauge_value("never"), 0.0);
  for (int i = 0; i < 40; ++i) registry.add_error("e" + std::to_string(i));
  const auto snap = registry.snapshot();
  ASSERT_EQ(snap.errors.size(), StatusRegistry::kMaxErrors);
  EXPECT_EQ(snap.errors.back(), "e39");
}

TEST(ShutdownSignal, SigtermRequestsStop) {
  auto& stop = ShutdownSignal::install();
  EXPECT_FALSE(stop.wait_for(10ms));
  std::raise(SIGTERM);
  EXPECT_TRUE(stop.wait_for(1s));
  EXPECT_TRUE(stop.stop_requested());
  EXPECT_EQ(stop.signal_number(), SIGTERM);
}

}  // namespace
}  // namespace pomnet::dds
