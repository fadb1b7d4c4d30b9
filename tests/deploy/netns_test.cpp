// Several "hosts" on one machine: network namespaces on a bridge (a switch
// in its own namespace), each with one veth link and an address only on it
// (10.77.0.0/24). One namespace per camera box (a room publisher restricted
// to its camera: real silhouettes over DDS, without the video pipeline, so
// three profiles fit in about a minute on two cores), one for the UWB
// gateway (a real pomnet-edge-uwb fed 40-byte location packets over UDP
// inside that namespace), one per fusion server (a primary with ownership
// strength 200 and a standby with 100), one for the sink (the Detections
// sink and `pomnet doctor`). Each discovery setup in turn: (a)
// lan-multicast.xml over the bridge, (b) lan-unicast.xml with the peers
// rewritten to the test addresses, (c) discovery-server clients with the
// primary server on the primary fusion host and the backup on the sink host;
// shared memory is removed from each (namespaces share /dev/shm, so Fast DDS
// would otherwise bypass the network).
// Checked: the doctor sees both cameras, tag 7 and the detections; camera
// box a's link goes down: a is reported missing and detections keep coming
// from camera b alone; back up, the room recovers. Then the primary fusion
// server is killed (SIGKILL): the sink gets the standby's sets within the
// liveliness lease, and never a set twice.
//
// Needs root (ip netns add); skipped with a message otherwise. Every
// namespace made is deleted at the end, also when the test fails.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <optional>
#include <memory>
#include <tuple>
#include <utility>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "deploy_test_util.hpp"
#include "pomnet/child_process.hpp"
#include "../support/wait.hpp"

namespace pomnet {
namespace {

using namespace std::chrono_literals;
using deploy_test::temp_path;

using deploy_test::kTestRoomFile;
constexpr const char* kIp = "/usr/sbin/ip";
constexpr const char* kDiscoveryServer = "/usr/bin/fast-discovery-server";

int sh(const std::string& cmd) { return std::system((cmd + " >/dev/null 2>&1").c_str()); }

// The namespaces and links of one test; the destructor removes them all.
class Lan {
 public:
  explicit Lan(std::vector<std::string> hosts) : tag_(std::to_string(::getpid() % 100000)) {
    ok_ = sh(std::string(kIp) + " netns add " + ns("sw")) == 0;
    if (!ok_) return;
    made_.push_back(ns("sw"));
    ok_ = sh(ip_in("sw") + " link add br0 type bridge") == 0 && sh(ip_in("sw") + " link set br0 up") == 0;
    int k = 1;
    for (const auto& h : hosts) {
      if (!ok_) break;
      ok_ = sh(std::string(kIp) + " netns add " + ns(h)) == 0;
      if (!ok_) break;
      made_.push_back(ns(h));
      index_[h] = k;
      const std::string v = veth(h), b = bridge_port(h);
      addresses_[h] = "10.77.0." + std::to_string(k++);
      ok_ = sh(std::string(kIp) + " link add " + v + " type veth peer name " + b) == 0 &&
            sh(std::string(kIp) + " link set " + v + " netns " + ns(h)) == 0 &&
            sh(std::string(kIp) + " link set " + b + " netns " + ns("sw")) == 0 &&
            sh(ip_in("sw") + " link set " + b + " master br0 up") == 0 &&
            sh(ip_in(h) + " addr add " + addresses_[h] + "/24 dev " + v) == 0 &&
            sh(ip_in(h) + " link set " + v + " up") == 0 && sh(ip_in(h) + " link set lo up") == 0 &&
            sh(ip_in(h) + " route add 224.0.0.0/4 dev " + v) == 0;
    }
  }
  ~Lan() {
    for (auto it = made_.rbegin(); it != made_.rend(); ++it) sh(std::string(kIp) + " netns del " + *it);
  }
  bool ok() const { return ok_; }
  std::string ns(const std::string& host) const { return "pomnet-t" + tag_ + "-" + host; }
  std::string address(const std::string& host) const { return addresses_.at(host); }
  // argv running argv in the host's namespace.
  std::vector<std::string> in(const std::string& host, std::vector<std::string> argv) const {
    std::vector<std::string> out{kIp, "netns", "exec", ns(host)};
    out.insert(out.end(), argv.begin(), argv.end());
    return out;
  }
  bool link(const std::string& host, bool up) const {
    return sh(ip_in(host) + " link set " + veth(host) + (up ? " up" : " down")) == 0;
  }

 private:
  std::string ip_in(const std::string& host) const { return std::string(kIp) + " -n " + ns(host); }
  // Interface names are at most 15 characters.
  std::string veth(const std::string& host) const { return "pv" + std::to_string(index_.at(host)) + "-" + tag_; }
  std::string bridge_port(const std::string& host) const {
    return "pb" + std::to_string(index_.at(host)) + "-" + tag_;
  }

  std::string tag_;
  bool ok_ = false;
  std::vector<std::string> made_;
  std::map<std::string, std::string> addresses_;
  std::map<std::string, int> index_;
};

double rate_of(const std::string& out, const std::string& pattern) {
  std::smatch m;
  if (!std::regex_search(out, m, std::regex(pattern))) return -1;
  return std::stod(m[1]);
}

class NetnsLan : public ::testing::TestWithParam<std::string> {};

TEST_P(NetnsLan, RoomAcrossHostsSurvivesALinkCutAndAPrimaryKill) {
  if (::geteuid() != 0 || !std::filesystem::exists(kIp)) GTEST_SKIP() << "needs root and iproute2 (ip netns)";
  {
    const std::string probe = "pomnet-probe-" + std::to_string(::getpid());
    if (sh(std::string(kIp) + " netns add " + probe) != 0) GTEST_SKIP() << "ip netns add is not permitted here";
    sh(std::string(kIp) + " netns del " + probe);
  }
  const std::vector<std::string> hosts{"cam-a", "cam-b", "uwb", "fusion1", "fusion2", "sink"};
  Lan lan(hosts);
  ASSERT_TRUE(lan.ok()) << "could not build the test network";

  const std::string which = GetParam();
  std::string profile = deploy_test::read_text(POMNET_SOURCE_DIR "/deploy/profiles/" + which);
  if (which == "lan-unicast.xml") {
    std::string peers;
    for (const auto& h : hosts)
      peers += "<locator><udpv4><address>" + lan.address(h) + "</address></udpv4></locator>\n";
    profile = std::regex_replace(profile, std::regex(R"(<initialPeersList>[\s\S]*</initialPeersList>)"),
                                 "<initialPeersList>\n" + peers + "</initialPeersList>");
  }
  // Discovery servers: the primary on the primary fusion host, the backup on the sink host.
  profile = std::regex_replace(profile, std::regex(R"(192\.168\.10\.10)"), lan.address("fusion1"));
  profile = std::regex_replace(profile, std::regex(R"(192\.168\.10\.11)"), lan.address("sink"));
  profile = std::regex_replace(
      profile, std::regex(R"((<userTransports>[\s\S]*?)\s*<transport_id>pomnet_shm</transport_id>)"), "$1");
  const std::string profile_path = deploy_test::write_temp("netns-" + which, profile);
  std::unique_ptr<ChildProcess> ds0, ds1;
  if (which == "lan-discovery-server-client.xml") {
    if (!std::filesystem::exists(kDiscoveryServer)) GTEST_SKIP() << kDiscoveryServer << " not installed";
    ds0 = std::make_unique<ChildProcess>(
        lan.in("fusion1", {kDiscoveryServer, "-i", "0", "-l", lan.address("fusion1"), "-p", "11811"}),
        temp_path("netns-ds0.log"));
    ds1 = std::make_unique<ChildProcess>(
        lan.in("sink", {kDiscoveryServer, "-i", "1", "-l", lan.address("sink"), "-p", "11812"}),
        temp_path("netns-ds1.log"));
  }
  const int domain = 5;  // each namespace has its own ports
  const std::string room = kTestRoomFile;
  auto server = [&](const std::string& host, const std::string& strength, const std::string& node) {
    return std::make_unique<ChildProcess>(
        lan.in(host, deploy_test::fusion_server_args({room}, profile_path, domain,
                                                     {"--ownership-strength", strength, "--node-name", node})),
        temp_path("netns-" + host + ".log"));
  };
  auto camera_box = [&](const std::string& host, const std::string& camera) {
    return std::make_unique<ChildProcess>(
        lan.in(host, deploy_test::room_publisher_args(room, 60, profile_path, domain,
                                                      {"--cameras", camera, "--uwb", "none", "--node",
                                                       "edge-camera/test-room/" + camera})),
        temp_path("netns-" + host + ".log"));
  };
  auto primary = server("fusion1", "200", "primary");
  const std::string uwb_input = "udp://" + lan.address("uwb") + ":47001";
  ChildProcess gateway(lan.in("uwb", deploy_test::concat({POMNET_EDGE_UWB, "--room", room, "--input", uwb_input},
                                                         deploy_test::dds_args(profile_path, domain))),
                       temp_path("netns-uwb.log"));
  ChildProcess rtls(lan.in("uwb", deploy_test::room_publisher_args(room, 60, profile_path, domain,
                                                                   {"--cameras", "none", "--uwb", uwb_input})),
                    temp_path("netns-rtls.log"));
  auto cam_a = camera_box("cam-a", "a");
  auto cam_b = camera_box("cam-b", "b");
  ChildProcess sink(lan.in("sink", deploy_test::concat({POMNET_DETECTIONS_SINK, "--room", "test-room", "--seconds",
                                                        "60"},
                                                       deploy_test::dds_args(profile_path, domain))),
                    temp_path("netns-sink.log"));
  ASSERT_TRUE(primary->started() && gateway.started() && rtls.started() && cam_a->started() &&
              cam_b->started() && sink.started());
  std::unique_ptr<ChildProcess> standby;
  auto logs = [&] {
    return "\nprimary:\n" + primary->log() + "\nstandby:\n" + (standby ? standby->log() : "(not started)") +
           "\nuwb:\n" + gateway.log() + "\ncam-a:\n" + cam_a->log();
  };

  // Whether the sink's newest set used `camera`; nullopt before any set.
  auto last_set_has_camera = [&](const std::string& camera) -> std::optional<bool> {
    const auto sets = deploy_test::parse_sink_log(sink.log());
    if (sets.empty()) return std::nullopt;
    const std::string cams = "," + sets.back().cameras + ",";
    return cams.find("," + camera + ",") != std::string::npos;
  };

  auto doctor = [&](const std::string& name) {
    ChildProcess d(lan.in("sink", deploy_test::doctor_args(3, {room}, profile_path, domain)),
                   temp_path("netns-doctor-" + name + ".log"));
    const auto code = d.wait_for_exit(30s);
    return std::make_pair(code.value_or(-1), d.log());
  };

  // Discovery over unicast takes a few announcements; the first doctor run
  // may start before the room is up, so allow a second look.
  int code = 0;
  std::string out;
  std::tie(code, out) = doctor("up");
  if (code != 0) std::tie(code, out) = doctor("up-again");
  EXPECT_EQ(code, 0) << out << logs();
  EXPECT_GT(rate_of(out, R"(silhouettes/s\): a ([0-9.]+))"), 15.0) << out;
  EXPECT_GT(rate_of(out, R"(silhouettes/s\): a [0-9.]+ b ([0-9.]+))"), 15.0) << out;
  EXPECT_GT(rate_of(out, R"(readings/s\): 7 ([0-9.]+))"), 2.0) << "from edge-uwb\n" << out << logs();
  EXPECT_GT(rate_of(out, R"(detections: ([0-9.]+) sets/s)"), 10.0) << out << logs();
  // The standby starts once the primary publishes, so its set numbers stay
  // below the primary's (that is how analyse_take_over tells them apart);
  // the cut and restore below give it time to be up before the kill.
  standby = server("fusion2", "100", "standby");

  // Camera box a's link goes down: a is missing, the room goes on with b.
  ASSERT_TRUE(lan.link("cam-a", false));
  EXPECT_TRUE(pomnet::test::wait_until([&] { return last_set_has_camera("a") == false; }, 10s))
      << "the room still fuses camera a after its link went down" << logs();
  const std::int64_t cut_ns = deploy_test::now_ns();
  std::tie(code, out) = doctor("cut");
  const std::int64_t cut_end_ns = deploy_test::now_ns();
  EXPECT_EQ(code, 1) << out;
  EXPECT_NE(out.find("MISSING cameras: a\n"), std::string::npos) << out;
  EXPECT_GT(rate_of(out, R"(silhouettes/s\): b ([0-9.]+))"), 15.0) << out;
  EXPECT_GT(rate_of(out, R"(detections: ([0-9.]+) sets/s)"), 5.0) << "degraded, not stopped\n" << out << logs();

  // Back up: the room recovers without restarting anything.
  ASSERT_TRUE(lan.link("cam-a", true));
  EXPECT_TRUE(pomnet::test::wait_until([&] { return last_set_has_camera("a") == true; }, 15s))
      << "camera a never came back into the room's sets" << logs();
  std::tie(code, out) = doctor("restored");
  if (code != 0) std::tie(code, out) = doctor("restored-again");
  EXPECT_EQ(code, 0) << out;
  EXPECT_GT(rate_of(out, R"(detections: ([0-9.]+) sets/s)"), 10.0) << out;

  // Both servers write the room's detections, the primary stronger.
  EXPECT_NE(out.find("detections writers (ownership, strongest live one is used): primary strength 200, standby "
                     "strength 100\n"),
            std::string::npos)
      << out << logs();

  // The primary fusion server dies: the standby's sets reach the sink.
  const std::int64_t kill_ns = deploy_test::now_ns();
  primary->signal(SIGKILL);
  pomnet::test::wait_until(
      [&] { return deploy_test::analyse_take_over(deploy_test::parse_sink_log(sink.log()), kill_ns).from_standby > 25; },
      15s, 100ms);
  sink.stop(3s);
  const auto sets = deploy_test::parse_sink_log(sink.log());
  const auto t = deploy_test::analyse_take_over(sets, kill_ns);
  for (const auto& p : t.problems) ADD_FAILURE() << p;
  EXPECT_GT(t.from_standby, 25u) << sink.log().substr(0, 2000) << logs();
  // One liveliness lease (750 ms) after the primary's last set, then the
  // standby's next set (40 ms); 1.5 s leaves room for eight processes and a
  // discovery server on a loaded 2-core machine.
  EXPECT_GT(t.gap_s, 0.0);
  EXPECT_LT(t.gap_s, 1.5);
  std::printf("[%s] standby took over %.3f s after the kill (%zu sets from the primary, %zu from the standby)\n",
              which.c_str(), t.gap_s, t.from_primary, t.from_standby);
  // During the cut the sets were solved from camera b alone; before and after, from both.
  std::size_t only_b = 0, both = 0;
  for (const auto& s : sets) {
    if (s.at_ns >= cut_ns && s.at_ns <= cut_end_ns && s.cameras == "b") ++only_b;
    if (s.at_ns > cut_end_ns && s.cameras == "a,b") ++both;
  }
  EXPECT_GT(only_b, 20u) << "sets from camera b alone while a was cut";
  EXPECT_GT(both, 20u) << "sets from both cameras after the restore";

  for (auto* p : {cam_a.get(), cam_b.get(), &rtls, &gateway}) p->stop(3s);
  EXPECT_EQ(standby->stop(3s).value_or(-1), 0) << standby->log();
  std::filesystem::remove(profile_path);
  sh("fastdds shm clean");  // the killed primary's segments, if any
}

INSTANTIATE_TEST_SUITE_P(Profiles, NetnsLan,
                         ::testing::Values("lan-multicast.xml", "lan-unicast.xml", "lan-discovery-server-client.xml"),
                         [](const ::testing::TestParamInfo<std::string>& param_info) {
                           std::string name = param_info.param.substr(0, param_info.param.find('.'));
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

}  // namespace
}  // namespace pomnet
