// Several "hosts" on one machine: network namespaces on a bridge (a switch
// in its own namespace), each with one veth link and an address only on it
// (10.77.0.0/24). The fusion server runs in one namespace, a room publisher
// (the room's edge processes) in a second, `pomnet doctor` in a third; all
// with profile (b), lan-unicast.xml, peers rewritten to the test addresses
// and shared memory removed (namespaces share /dev/shm, so Fast DDS would
// otherwise bypass the network). The same with profile (a),
// lan-multicast.xml, over the bridge, and (c), discovery-server clients with
// the primary server on the fusion host and the backup on the sink host.
// Checked: the doctor in its own namespace
// sees the silhouettes of both cameras, tag 7 and the server's detections.
// Then the publisher's link goes down: the room's silhouettes stop at the
// doctor; back up, they return.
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
#include <memory>
#include <tuple>
#include <utility>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "deploy_test_util.hpp"
#include "pomnet/child_process.hpp"

namespace pomnet {
namespace {

using namespace std::chrono_literals;
using deploy_test::temp_path;

const std::string kRoomFile = POMNET_SOURCE_DIR "/tests/data/test-room.textproto";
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
  std::string veth(const std::string& host) const { return "pv" + host.substr(0, 2) + tag_; }
  std::string bridge_port(const std::string& host) const { return "pb" + host.substr(0, 2) + tag_; }

  std::string tag_;
  bool ok_ = false;
  std::vector<std::string> made_;
  std::map<std::string, std::string> addresses_;
};

double rate_of(const std::string& out, const std::string& pattern) {
  std::smatch m;
  if (!std::regex_search(out, m, std::regex(pattern))) return -1;
  return std::stod(m[1]);
}

class NetnsLan : public ::testing::TestWithParam<std::string> {};

TEST_P(NetnsLan, RoomAcrossThreeHostsSurvivesALinkCut) {
  if (::geteuid() != 0 || !std::filesystem::exists(kIp)) GTEST_SKIP() << "needs root and iproute2 (ip netns)";
  {
    const std::string probe = "pomnet-probe-" + std::to_string(::getpid());
    if (sh(std::string(kIp) + " netns add " + probe) != 0) GTEST_SKIP() << "ip netns add is not permitted here";
    sh(std::string(kIp) + " netns del " + probe);
  }
  Lan lan({"fusion", "edge", "sink"});
  ASSERT_TRUE(lan.ok()) << "could not build the test network";

  const std::string which = GetParam();
  std::string profile = deploy_test::read_text(POMNET_SOURCE_DIR "/deploy/profiles/" + which);
  if (which == "lan-unicast.xml") {
    std::string peers;
    for (const char* h : {"fusion", "edge", "sink"})
      peers += "<locator><udpv4><address>" + lan.address(h) + "</address></udpv4></locator>\n";
    profile = std::regex_replace(profile, std::regex(R"(<initialPeersList>[\s\S]*</initialPeersList>)"),
                                 "<initialPeersList>\n" + peers + "</initialPeersList>");
  }
  // Discovery servers: the primary on the fusion host, the backup on the sink host.
  profile = std::regex_replace(profile, std::regex(R"(192\.168\.10\.10)"), lan.address("fusion"));
  profile = std::regex_replace(profile, std::regex(R"(192\.168\.10\.11)"), lan.address("sink"));
  profile = std::regex_replace(
      profile, std::regex(R"((<userTransports>[\s\S]*?)\s*<transport_id>pomnet_shm</transport_id>)"), "$1");
  const std::string profile_path = deploy_test::write_temp("netns-" + which, profile);
  std::unique_ptr<ChildProcess> ds0, ds1;
  if (which == "lan-discovery-server-client.xml") {
    if (!std::filesystem::exists(kDiscoveryServer)) GTEST_SKIP() << kDiscoveryServer << " not installed";
    ds0 = std::make_unique<ChildProcess>(
        lan.in("fusion", {kDiscoveryServer, "-i", "0", "-l", lan.address("fusion"), "-p", "11811"}),
        temp_path("netns-ds0.log"));
    ds1 = std::make_unique<ChildProcess>(
        lan.in("sink", {kDiscoveryServer, "-i", "1", "-l", lan.address("sink"), "-p", "11812"}),
        temp_path("netns-ds1.log"));
  }
  const std::string domain = "5";  // each namespace has its own ports

  ChildProcess server(lan.in("fusion", {POMNET_FUSION_SERVER, "--room", kRoomFile, "--profile", profile_path,
                                        "--domain", domain}),
                      temp_path("netns-fusion.log"));
  ChildProcess edge(lan.in("edge", {POMNET_ROOM_PUBLISHER, "--room", kRoomFile, "--seconds", "40", "--profile",
                                    profile_path, "--domain", domain}),
                    temp_path("netns-edge.log"));
  ASSERT_TRUE(server.started() && edge.started());

  auto doctor = [&](const std::string& name) {
    ChildProcess d(lan.in("sink", {POMNET_TOOL, "doctor", "--duration", "4", "--room", kRoomFile, "--profile",
                                   profile_path, "--domain", domain}),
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
  EXPECT_EQ(code, 0) << out << "\nserver:\n" << server.log() << "\nedge:\n" << edge.log();
  EXPECT_GT(rate_of(out, R"(silhouettes/s\): a ([0-9.]+))"), 15.0) << out;
  EXPECT_GT(rate_of(out, R"(readings/s\): 7 ([0-9.]+))"), 2.0) << out;
  EXPECT_GT(rate_of(out, R"(detections: ([0-9.]+) sets/s)"), 10.0) << out << server.log();

  // The camera box's link goes down: its silhouettes no longer reach anyone.
  ASSERT_TRUE(lan.link("edge", false));
  std::this_thread::sleep_for(1s);
  std::tie(code, out) = doctor("cut");
  EXPECT_EQ(code, 1) << out;
  EXPECT_NE(out.find("MISSING cameras: a b"), std::string::npos) << out;

  // Back up: the room recovers without restarting anything.
  ASSERT_TRUE(lan.link("edge", true));
  std::this_thread::sleep_for(3s);
  std::tie(code, out) = doctor("restored");
  if (code != 0) std::tie(code, out) = doctor("restored-again");
  EXPECT_EQ(code, 0) << out;
  EXPECT_GT(rate_of(out, R"(detections: ([0-9.]+) sets/s)"), 10.0) << out;

  edge.stop(3s);
  EXPECT_EQ(server.stop(3s).value_or(-1), 0) << server.log();
  std::filesystem::remove(profile_path);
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
