// The real pomnet-edge-uwb: started on a UDP port with the paper room, its
// readings seen by a DDS subscriber, its NodeStatus seen, stopped by SIGTERM
// with exit status 0; bad arguments give 2, a bad room file 3.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <mutex>

#include "../dds/dds_test_util.hpp"
#include "pomnet/dds/partition.hpp"
#include "uwb_test_util.hpp"

namespace pomnet::edge_uwb {
namespace {

using namespace std::chrono_literals;

pid_t spawn(std::vector<std::string> args) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(POMNET_EDGE_UWB_EXE, argv.data());
    ::_exit(127);
  }
  return pid;
}

// Exit status, or -1 when it did not exit within the timeout.
int wait_exit(pid_t pid, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    int st = 0;
    if (::waitpid(pid, &st, WNOHANG) == pid) return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    ::poll(nullptr, 0, 20);
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  return -1;
}

int free_udp_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a));
  socklen_t len = sizeof(a);
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

const std::string kRoom = POMNET_SOURCE_DIR "/deploy/rooms/paper-room.textproto";

TEST(EdgeUwbExe, PublishesReadingsAndStatusAndStopsOnSigterm) {
  const int port = free_udp_port();
  const int domain = dds::test::test_domain();
  const std::string node = "edge-uwb-test-" + std::to_string(::getpid());
  dds::Participant sub(dds::test::loopback_options("uwb-exe-sub"));
  std::mutex m;
  std::vector<pomnet::UwbReading> got;
  std::vector<std::string> states;
  dds::Reader<pomnet::UwbReading> reader(
      sub, {.partitions = {dds::partition_for_room("paper-room")}, .qos = std::nullopt},
      [&](const pomnet::UwbReading& s) {
        std::lock_guard lock(m);
        got.push_back(s);
      });
  dds::Reader<pomnet::NodeStatus> status(sub, {}, [&](const pomnet::NodeStatus& s) {
    if (s.node() != node) return;
    std::lock_guard lock(m);
    states.push_back(s.state());
  });
  const pid_t pid = spawn({"pomnet-edge-uwb", "--room", kRoom, "--input", "udp://127.0.0.1:" + std::to_string(port),
                           "--profile", dds::test::loopback_profile(), "--domain", std::to_string(domain),
                           "--node", node, "--log-level", "warn"});
  ASSERT_GT(pid, 0);
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<std::uint16_t>(port));
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  // Until a reading comes back (the process needs time to start and match).
  bool arrived = false;
  for (int i = 0; i < 400 && !arrived; ++i) {
    PacketFields f;
    f.tag = 1001;
    f.x = 2.0f;
    f.y = 3.0f;
    f.z = 1.0f;
    f.variance = 0.04f;
    f.time = SystemClock::instance().now_ns();
    const auto b = test::packet(f);
    ::sendto(fd, b.data(), b.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof(to));
    arrived = reader.wait_for_received(1, 50ms);
  }
  ::close(fd);
  ASSERT_TRUE(arrived);
  {
    std::lock_guard lock(m);
    EXPECT_EQ(got.front().person(), "alice");
    EXPECT_EQ(got.front().room(), "paper-room");
    EXPECT_NEAR(got.front().x(), 2.0, 1e-6);  // the paper room's transform is the identity
    EXPECT_NEAR(got.front().sigma(), 0.2, 1e-6);
  }
  ASSERT_TRUE(status.wait_for_received(1, 10s));
  ::kill(pid, SIGTERM);
  EXPECT_EQ(wait_exit(pid, 10s), 0);
  // Its last heartbeat says it stopped.
  EXPECT_TRUE(reader.wait_for_received(1, 1ms));
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  bool stopped = false;
  while (!stopped && std::chrono::steady_clock::now() < deadline) {
    status.wait_for_received(status.received() + 1, 50ms);
    std::lock_guard lock(m);
    stopped = !states.empty() && states.back() == "stopped";
  }
  EXPECT_TRUE(stopped);
}

TEST(EdgeUwbExe, ExitCodes) {
  EXPECT_EQ(wait_exit(spawn({"pomnet-edge-uwb", "--help"}), 10s), 0);
  EXPECT_EQ(wait_exit(spawn({"pomnet-edge-uwb", "--input", "udp://127.0.0.1:0"}), 10s), 2);
  EXPECT_EQ(wait_exit(spawn({"pomnet-edge-uwb", "--room", kRoom, "--input", "ftp://x"}), 10s), 2);
  EXPECT_EQ(wait_exit(spawn({"pomnet-edge-uwb", "--room", "/nonexistent.textproto", "--input", "udp://127.0.0.1:0"}), 10s), 3);
}

}  // namespace
}  // namespace pomnet::edge_uwb
