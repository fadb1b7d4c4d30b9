// pomnet view in live runs, every process real, on the loopback profile: a
// pomnet-fusion-server on the test room, deploy_room_publisher standing in
// for its edge boxes (one person at (1.6, 2.4) wearing tag 7), and
// `pomnet view`; this test's own participant reads the Detections and the
// NodeStatus heartbeats.
//  - a client that subscribes to everything and stops reading does not raise
//    the fusion server's latency; its drops show in the view's NodeStatus;
//  - a real Foxglove client (npm @foxglove/ws-protocol) decodes every channel
//    with the advertised schemas, and the detections it gets equal those on DDS;
//  - Debian's chromium (npm puppeteer-core) shows the people where the
//    detections are; the screenshot stays in the build dir (view_page.png).
// The npm/chromium tests skip, saying why, when node, npm, the registry or
// chromium are missing.
#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "../deploy/deploy_test_util.hpp"
#include "../support/test_domain.hpp"
#include "NodeStatus.h"
#include "pomnet/child_process.hpp"
#include "pomnet/dds/endpoint.hpp"
#include "pomnet/view/protocol.hpp"
#include "pomnet/view/topics.hpp"
#include "pomnet/view/ws_client.hpp"

namespace pomnet {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;
namespace pb = google::protobuf;
using deploy_test::concat;
using deploy_test::kLoopbackProfile;
using deploy_test::kTestRoomFile;

const std::string kRoom = "test-room";
const std::string kNodeDir = POMNET_BINARY_DIR "/tests/view/node";

// The heartbeats seen, latest per node.
class StatusLog {
 public:
  explicit StatusLog(dds::Participant& p)
      : reader_(p, {}, [this](const pomnet::NodeStatus& s) {
          std::lock_guard lock(mutex_);
          latest_[s.node()] = s;
        }) {}
  std::map<std::string, pomnet::NodeStatus> latest() const {
    std::lock_guard lock(mutex_);
    return latest_;
  }
  std::uint64_t counter(const std::string& kind, const std::string& name) const {
    std::uint64_t v = 0;
    for (const auto& [node, s] : latest())
      if (s.kind() == kind)
        for (const auto& c : s.counters())
          if (c.name() == name) v += c.value();
    return v;
  }

 private:
  mutable std::mutex mutex_;
  std::map<std::string, pomnet::NodeStatus> latest_;
  dds::Reader<pomnet::NodeStatus> reader_;
};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

std::string which(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::string p = path ? path : "/usr/bin:/bin";
  std::size_t start = 0;
  while (start <= p.size()) {
    const auto end = p.find(':', start);
    const fs::path f = fs::path(p.substr(start, end - start)) / name;
    if (::access(f.c_str(), X_OK) == 0) return f.string();
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return {};
}

pb::Struct read_json(const fs::path& file) {
  pb::Struct s;
  const auto st = pb::util::JsonStringToMessage(deploy_test::read_text(file.string()), &s);
  EXPECT_TRUE(st.ok()) << file << ": " << st.message();
  return s;
}
const pb::Value& at(const pb::Struct& s, const char* k) { return s.fields().at(k); }

class ViewLive : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = test::unique_domain();
    port_ = test::unique_port_pair();  // the first of the pair
    dir_ = fs::path(POMNET_BINARY_DIR) / "tests" / "view" / "tmp" /
           (std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
            std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    participant_ = std::make_unique<dds::Participant>(deploy_test::test_participant(domain_));
    detections_ = std::make_unique<deploy_test::DetectionsLog>(*participant_, kRoom);
    statuses_ = std::make_unique<StatusLog>(*participant_);
  }
  void TearDown() override {
    if (view_) {
      EXPECT_EQ(view_->stop(10s), 0) << view_->log();
      std::printf("--- view log ---\n%s", view_->log().c_str());
    }
    if (publisher_) publisher_->stop(5s);
    if (server_) server_->stop(10s);
  }

  std::vector<std::string> dds() const { return deploy_test::dds_args(kLoopbackProfile, domain_); }
  std::string url(const char* scheme) const {
    return std::string(scheme) + "://127.0.0.1:" + std::to_string(port_) + "/";
  }

  // The fusion server, pomnet view and the publisher (for `seconds`).
  void start_live(double seconds, const std::vector<std::string>& view_extra = {}) {
    server_ = std::make_unique<ChildProcess>(
        deploy_test::fusion_server_args({kTestRoomFile}, kLoopbackProfile, domain_),
        (dir_ / "server.log").string());
    view_ = std::make_unique<ChildProcess>(
        concat(concat({POMNET_TOOL, "view", "--room", kTestRoomFile, "--listen",
                       "127.0.0.1:" + std::to_string(port_), "--quiet"},
                      dds()),
               view_extra),
        (dir_ / "view.log").string());
    bool up = false;
    for (int i = 0; i < 150 && !up; ++i) {
      view::WsClient probe({});
      up = probe.connect(url("ws"), 1s);
      if (!up) std::this_thread::sleep_for(100ms);
    }
    ASSERT_TRUE(up) << view_->log();
    publisher_ = std::make_unique<ChildProcess>(
        deploy_test::room_publisher_args(kTestRoomFile, seconds, kLoopbackProfile, domain_),
        (dir_ / "publisher.log").string());
    ASSERT_TRUE(detections_->wait_for(25, 30s)) << server_->log() << publisher_->log();
  }

  // Set up the npm packages; an empty string when ready, else why not.
  std::string npm_ready() {
    ChildProcess setup({"/bin/sh", POMNET_SOURCE_DIR "/tests/view/npm_setup.sh", kNodeDir},
                       (dir_ / "npm.log").string());
    const auto code = setup.wait_for_exit(360s);
    if (code && *code == 0) {
      for (const char* s : {"foxglove_client.mjs", "browser_check.mjs"})
        fs::copy_file(fs::path(POMNET_SOURCE_DIR) / "tests" / "view" / s, fs::path(kNodeDir) / s,
                      fs::copy_options::overwrite_existing);
      return {};
    }
    const std::string log = setup.log();
    return log.empty() ? "npm setup failed" : log;
  }

  int domain_ = 0, port_ = 0;
  fs::path dir_;
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<deploy_test::DetectionsLog> detections_;
  std::unique_ptr<StatusLog> statuses_;
  std::unique_ptr<ChildProcess> server_, view_, publisher_;
};

// Fusion latency (its own latency_ns, ms) of the sets that arrived in [from, to).
std::vector<double> latencies(const std::vector<deploy_test::DetectionsLog::Arrival>& all,
                              std::int64_t from, std::int64_t to) {
  std::vector<double> out;
  for (const auto& a : all)
    if (a.at_ns >= from && a.at_ns < to)
      out.push_back(static_cast<double>(a.sample.latency_ns()) / 1e6);
  return out;
}

TEST_F(ViewLive, AClientThatStopsReadingDoesNotRaiseTheFusionServersLatency) {
  ASSERT_NO_FATAL_FAILURE(start_live(30, {"--image-rate", "0", "--client-queue", "32"}));
  // A client that reads, on the detections.
  std::mutex m;
  std::size_t healthy = 0;
  std::vector<view::Channel> channels;
  view::WsClient reader({[&](const std::string& t) {
                           if (view::op_of(t) != "advertise") return;
                           std::lock_guard lock(m);
                           channels = *view::parse_advertise(t);
                         },
                         [&](const std::string&) {
                           std::lock_guard lock(m);
                           ++healthy;
                         }});
  ASSERT_TRUE(reader.connect(url("ws"), 5s));
  for (int i = 0; i < 100; ++i) {
    {
      std::lock_guard lock(m);
      if (!channels.empty()) break;
    }
    std::this_thread::sleep_for(20ms);
  }
  std::uint32_t scene = 0;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> all;
  {
    std::lock_guard lock(m);
    ASSERT_FALSE(channels.empty());
    for (const auto& c : channels) {
      all.emplace_back(c.id, c.id);
      if (c.topic == view::detections_scene_topic(kRoom)) scene = c.id;
    }
  }
  reader.send_text(view::subscribe_json({{1, scene}}));

  const std::int64_t a0 = deploy_test::now_ns();
  std::this_thread::sleep_for(6s);
  const std::int64_t a1 = deploy_test::now_ns();
  // The stalled client: every channel, silhouettes at full rate; then it stops reading.
  view::WsClient stalled({});
  ASSERT_TRUE(stalled.connect(url("ws"), 5s));
  stalled.send_text(view::subscribe_json(all));
  std::this_thread::sleep_for(300ms);
  stalled.stall();
  std::size_t healthy_b0 = 0;
  std::this_thread::sleep_for(1500ms);
  const std::int64_t b0 = deploy_test::now_ns();
  {
    std::lock_guard lock(m);
    healthy_b0 = healthy;
  }
  std::this_thread::sleep_for(6s);
  const std::int64_t b1 = deploy_test::now_ns();
  std::size_t healthy_b = 0;
  {
    std::lock_guard lock(m);
    healthy_b = healthy - healthy_b0;
  }
  // The view says it dropped for the stalled client (its heartbeat, 1 s).
  std::uint64_t dropped = 0;
  for (int i = 0; i < 100 && dropped == 0; ++i) {
    dropped = statuses_->counter("view", "dropped_client_queue_full");
    if (dropped == 0) std::this_thread::sleep_for(100ms);
  }
  const auto arrivals = detections_->arrivals();
  const auto la = latencies(arrivals, a0, a1);
  const auto lb = latencies(arrivals, b0, b1);
  std::printf("fusion latency, no stalled client: %zu sets, p50 %.2f ms, p99 %.2f ms\n", la.size(),
              percentile(la, 0.5), percentile(la, 0.99));
  std::printf("fusion latency, stalled client:    %zu sets, p50 %.2f ms, p99 %.2f ms\n", lb.size(),
              percentile(lb, 0.5), percentile(lb, 0.99));
  std::printf(
      "the reading client got %zu detections messages in that window; the view dropped %llu\n",
      healthy_b, static_cast<unsigned long long>(dropped));
  ASSERT_GE(la.size(), 100u);
  EXPECT_GE(static_cast<double>(lb.size()), 0.9 * static_cast<double>(la.size()));
  EXPECT_LE(percentile(lb, 0.5), percentile(la, 0.5) + 3.0);
  EXPECT_LE(percentile(lb, 0.99), std::max(2 * percentile(la, 0.99), percentile(la, 0.99) + 15.0));
  EXPECT_GT(dropped, 0u) << "the stalled client never filled its queue";
  EXPECT_GE(static_cast<double>(healthy_b), 0.8 * static_cast<double>(lb.size()));
}

TEST_F(ViewLive, AFoxgloveClientDecodesEveryChannelAndGetsTheDetectionsOnDds) {
  if (const auto why = npm_ready(); !why.empty()) GTEST_SKIP() << why;
  const std::string node = which("node");
  ASSERT_FALSE(node.empty());
  ASSERT_NO_FATAL_FAILURE(start_live(20));
  const fs::path out = dir_ / "foxglove_client.json";
  ChildProcess client({node, kNodeDir + "/foxglove_client.mjs", url("ws"), out.string(), "8"},
                      (dir_ / "foxglove_client.log").string());
  const auto code = client.wait_for_exit(60s);
  ASSERT_TRUE(code && *code == 0) << client.log();
  std::printf("%s", client.log().c_str());
  const pb::Struct s = read_json(out);
  EXPECT_EQ(at(s, "serverName").string_value(), "pomnet view");
  const auto& chans = at(s, "channels").list_value().values();
  EXPECT_EQ(chans.size(), 11);  // 2 cameras
  for (const auto& v : chans) {
    const auto& c = v.struct_value();
    const std::string topic = at(c, "topic").string_value();
    EXPECT_GT(at(c, "count").number_value(), 0) << topic << " got nothing";
    EXPECT_EQ(at(c, "errors").number_value(), 0)
        << topic << ": " << at(c, "firstError").DebugString();
  }
  // Every detections message equals the DDS sample of its set.
  std::map<std::int64_t, pomnet::Detections> dds;
  for (const auto& a : detections_->arrivals()) dds[a.sample.set_time_ns()] = a.sample;
  std::map<std::string, std::size_t> compared, equal;
  for (const auto& v : at(s, "detections").list_value().values()) {
    const auto& d = v.struct_value();
    const std::string channel = at(d, "channel").string_value();
    const auto it = dds.find(std::stoll(at(d, "setTimeNs").string_value()));
    ++compared[channel];
    if (it == dds.end()) continue;
    const auto& people = at(d, "people").list_value().values();
    bool same = static_cast<std::size_t>(people.size()) == it->second.detections().size();
    for (int k = 0; same && k < people.size(); ++k) {
      const auto& p = people[k].struct_value();
      const auto& e = it->second.detections()[static_cast<std::size_t>(k)];
      same = at(p, "x").number_value() == e.x() && at(p, "y").number_value() == e.y() &&
             at(p, "tag").string_value() == e.tag();
    }
    equal[channel] += same;
  }
  for (const std::string& ch :
       {view::cdr_topic(kRoom, "detections"), view::detections_scene_topic(kRoom)}) {
    std::printf("%s: %zu messages, %zu equal to the DDS sample of their set\n", ch.c_str(),
                compared[ch], equal[ch]);
    EXPECT_GE(compared[ch], 50u) << ch;
    EXPECT_EQ(equal[ch], compared[ch]) << ch;
  }
}

TEST_F(ViewLive, ABrowserShowsThePeopleWhereTheDetectionsAre) {
  const std::string chromium =
      std::getenv("CHROMIUM") ? std::getenv("CHROMIUM") : which("chromium");
  if (chromium.empty())
    GTEST_SKIP() << "SKIP: chromium not found (apt-get install chromium, or set CHROMIUM)";
  if (const auto why = npm_ready(); !why.empty()) GTEST_SKIP() << why;
  const std::string node = which("node");
  ASSERT_NO_FATAL_FAILURE(start_live(40));
  const fs::path out = dir_ / "browser.json";
  const fs::path shot = fs::path(POMNET_BINARY_DIR) / "tests" / "view" / "view_page.png";
  fs::remove(shot);
  ::setenv("CHROMIUM", chromium.c_str(), 1);
  ChildProcess browser(
      {node, kNodeDir + "/browser_check.mjs", url("http"), kRoom, shot.string(), out.string()},
      (dir_ / "browser.log").string());
  const auto code = browser.wait_for_exit(120s);
  ASSERT_TRUE(code && *code == 0) << browser.log();
  std::printf("%s", browser.log().c_str());
  EXPECT_TRUE(fs::exists(shot));
  const pb::Struct r = read_json(out);
  EXPECT_TRUE(at(r, "connected").bool_value());
  EXPECT_EQ(at(r, "errors").list_value().values_size(), 0) << at(r, "errors").DebugString();
  // The people in the DOM are the detections of the set the page shows.
  const std::int64_t set = std::stoll(at(r, "setTimeNs").string_value());
  pomnet::Detections shown;
  bool found = false;
  for (const auto& a : detections_->arrivals())
    if (a.sample.set_time_ns() == set) shown = a.sample, found = true;
  ASSERT_TRUE(found) << "the page's set " << set << " is not among the DDS samples";
  const auto& dom = at(r, "dom").list_value().values();
  ASSERT_EQ(static_cast<std::size_t>(dom.size()), shown.detections().size());
  ASSERT_GE(dom.size(), 1);
  for (int k = 0; k < dom.size(); ++k) {
    const auto& p = dom[k].struct_value();
    const auto& d = shown.detections()[static_cast<std::size_t>(k)];
    EXPECT_NEAR(at(p, "x").number_value(), d.x(), 6e-4);
    EXPECT_NEAR(at(p, "y").number_value(), d.y(), 6e-4);
    EXPECT_EQ(at(p, "tag").string_value(), d.tag());
    EXPECT_EQ(at(p, "room").string_value(), kRoom);
    // ...and the publisher's person stands at (1.6, 2.4), tag 7.
    EXPECT_LT(std::hypot(at(p, "x").number_value() - 1.6, at(p, "y").number_value() - 2.4), 0.35);
    EXPECT_EQ(at(p, "tag").string_value(), "7");
  }
  bool tagged_track = false;
  for (const auto& t : at(r, "tracks").list_value().values())
    tagged_track |= at(t.struct_value(), "tag").string_value() == "7";
  EXPECT_TRUE(tagged_track) << at(r, "tracks").DebugString();
  const auto& cams = at(r, "cameras").list_value().values();
  ASSERT_EQ(cams.size(), 2);
  for (const auto& c : cams) EXPECT_EQ(at(c.struct_value(), "state").string_value(), "ok");
  EXPECT_GE(at(r, "nodes").list_value().values_size(), 3);  // fusion server, publisher, view
  std::printf("screenshot: %s\n", shot.c_str());
}

}  // namespace
}  // namespace pomnet
