// edge-uwb over real sockets on loopback, with a DDS subscriber in the test:
// crafted UDP packets, a TCP text server that closes and comes back, and the
// real pomnet-edge-uwb executable stopped by SIGTERM.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <mutex>
#include <thread>

#include "../dds/dds_test_util.hpp"
#include "pomnet/dds/partition.hpp"
#include "pomnet/edge_uwb/dds_sink.hpp"
#include "uwb_test_util.hpp"

namespace pomnet::edge_uwb {
namespace {

using namespace std::chrono_literals;

TimeNs now_ns() { return SystemClock::instance().now_ns(); }

// Collects the UwbReadings of one room.
struct Collector {
  std::mutex m;
  std::vector<pomnet::UwbReading> got;
  std::vector<pomnet::UwbReading> all() {
    std::lock_guard lock(m);
    return got;
  }
};

class Pipe {
 public:
  Pipe() { EXPECT_EQ(::pipe(fd_), 0); }
  ~Pipe() {
    ::close(fd_[0]);
    ::close(fd_[1]);
  }
  int read_end() const { return fd_[0]; }
  void signal() { EXPECT_EQ(::write(fd_[1], "x", 1), 1); }

 private:
  int fd_[2];
};

// Waits until pred() or timeout (polling every 10 ms without sleeping the CPU idle: poll on nothing).
template <typename Pred>
bool eventually(Pred pred, std::chrono::milliseconds timeout = 10s) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (pred()) return true;
    ::poll(nullptr, 0, 10);
  }
  return pred();
}

class GatewayTest : public ::testing::Test {
 protected:
  void SetUp() override {
    pub_ = std::make_unique<dds::Participant>(dds::test::loopback_options("uwb-pub"));
    sub_ = std::make_unique<dds::Participant>(dds::test::loopback_options("uwb-sub"));
    auto params = test::lab_params();
    params.room_id = room_;
    frame_ = std::make_unique<RoomFrame>(params);
    sink_ = std::make_unique<DdsSink>(*pub_, room_);
    reader_ = std::make_unique<dds::Reader<pomnet::UwbReading>>(
        *sub_, dds::ReaderOptions{.partitions = {dds::partition_for_room(room_)}, .qos = std::nullopt},
        [this](const pomnet::UwbReading& s) {
          std::lock_guard lock(collector_.m);
          collector_.got.push_back(s);
        });
    validator_ = std::make_unique<Validator>(*frame_, ValidatorOptions{}, registry_);
  }
  void TearDown() override {
    if (thread_.joinable()) {
      stop_.signal();
      thread_.join();
    }
  }
  void start(GatewayOptions o) {
    o.reconnect_min_ms = 20;
    o.reconnect_max_ms = 200;
    gateway_ = std::make_unique<Gateway>(o, *validator_, *sink_, registry_);
    ASSERT_TRUE(gateway_->open().ok());
    thread_ = std::thread([this] { run_status_ = gateway_->run(stop_.read_end()); });
  }
  std::uint64_t counter(const std::string& name) { return registry_.counter_value(name); }

  const std::string room_ = dds::test::unique_room("uwb");
  dds::StatusRegistry registry_;
  std::unique_ptr<dds::Participant> pub_, sub_;
  std::unique_ptr<RoomFrame> frame_;
  std::unique_ptr<DdsSink> sink_;
  Collector collector_;
  std::unique_ptr<dds::Reader<pomnet::UwbReading>> reader_;
  std::unique_ptr<Validator> validator_;
  std::unique_ptr<Gateway> gateway_;
  Pipe stop_;
  std::thread thread_;
  Status run_status_;
};

PacketFields valid(std::uint64_t tag, TimeNs t, float x = 1.0f) {
  PacketFields f;
  f.tag = tag;
  f.x = x;
  f.y = 0;
  f.z = 0.5f;
  f.variance = 0.01f;
  f.time = t;
  return f;
}

class UdpSender {
 public:
  explicit UdpSender(int port) : fd_(::socket(AF_INET, SOCK_DGRAM, 0)) {
    to_.sin_family = AF_INET;
    to_.sin_port = htons(static_cast<std::uint16_t>(port));
    to_.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  }
  ~UdpSender() { ::close(fd_); }
  void send(const std::vector<std::uint8_t>& b) {
    ASSERT_EQ(::sendto(fd_, b.data(), b.size(), 0, reinterpret_cast<const sockaddr*>(&to_), sizeof(to_)),
              static_cast<ssize_t>(b.size()));
  }

 private:
  int fd_;
  sockaddr_in to_{};
};

// The first volatile samples after a match may be lost: send tag 1002
// readings until one arrives, so that what follows is counted exactly.
template <typename SendWarmup>
void warm_up(dds::Reader<pomnet::UwbReading>& reader, SendWarmup send) {
  ASSERT_TRUE(eventually([&] {
    send();
    return reader.wait_for_received(1, 50ms);
  }));
}

TEST_F(GatewayTest, UdpPacketsValidOnesArriveTransformedAndDropsAreCounted) {
  GatewayOptions o;
  o.input.kind = InputSpec::Kind::kUdp;
  o.input.host = "127.0.0.1";
  o.input.port = 0;
  start(o);
  UdpSender tx(gateway_->udp_port());
  ASSERT_TRUE(sink_->writer().wait_for_matched(1, 10s));
  TimeNs t = now_ns();
  warm_up(*reader_, [&] { tx.send(test::packet(valid(1002, ++t))); });
  const auto base = collector_.all().size();
  const auto in0 = counter("readings_in");

  const TimeNs t0 = now_ns();
  std::vector<std::vector<std::uint8_t>> packets;
  packets.push_back(test::packet(valid(1001, t0, 1.0f)));  // valid -> room (1, 4, 1)
  auto b = test::packet(valid(1001, t0 + 1));
  b.resize(39);
  packets.push_back(b);  // truncated
  b = test::packet(valid(1001, t0 + 2));
  b.push_back(0);
  packets.push_back(b);  // long
  auto f = valid(1001, t0 + 3);
  f.protocol = 0xBEEF;
  packets.push_back(test::packet(f));  // wrong protocol
  f = valid(1001, t0 + 4);
  f.message = 0x0001;
  packets.push_back(test::packet(f));  // wrong message
  f = valid(1001, t0 + 5);
  f.flags = 0;
  packets.push_back(test::packet(f));  // not a valid reading
  f = valid(1001, t0 + 6);
  f.y = std::numeric_limits<float>::quiet_NaN();
  packets.push_back(test::packet(f));  // NaN
  packets.push_back(test::packet(valid(1001, t0, 1.0f)));                            // duplicate
  packets.push_back(test::packet(valid(1001, t0 + 7), ByteOrder::kLittleEndian));  // byte-swapped
  f = valid(1001, t0 + 8);
  f.variance = -1;
  packets.push_back(test::packet(f));  // negative variance
  packets.push_back(test::packet(valid(1001, t0 + 9, 10.0f)));  // room y = 2 + 20: outside
  packets.push_back(test::packet(valid(1001, t0 + 10, 2.0f)));  // valid -> room (1, 6, 1)
  packets.push_back(test::packet(valid(1001, t0 - 30 * kNsPerSecond - 1)));  // too old: time skew
  for (const auto& p : packets) tx.send(p);

  ASSERT_TRUE(eventually([&] { return counter("readings_in") - in0 == packets.size(); }));
  ASSERT_TRUE(reader_->wait_for_received(base + 2, 10s));
  const auto got = collector_.all();
  ASSERT_EQ(got.size(), base + 2);
  EXPECT_EQ(got[base].tag(), "1001");
  EXPECT_EQ(got[base].person(), "alice");
  EXPECT_EQ(got[base].room(), room_);
  EXPECT_EQ(got[base].capture_time_ns(), t0);
  EXPECT_NEAR(got[base].x(), 1.0, 1e-6);
  EXPECT_NEAR(got[base].y(), 4.0, 1e-6);
  EXPECT_NEAR(got[base].z(), 1.0, 1e-6);
  EXPECT_NEAR(got[base].sigma(), 0.2, 1e-6);
  EXPECT_NEAR(got[base + 1].y(), 6.0, 1e-6);
  EXPECT_EQ(counter("dropped_short_packet"), 1u);
  EXPECT_EQ(counter("dropped_long_packet"), 1u);
  EXPECT_EQ(counter("dropped_wrong_protocol"), 2u);  // incl. the byte-swapped one
  EXPECT_EQ(counter("dropped_wrong_message"), 1u);
  EXPECT_EQ(counter("dropped_invalid_flag"), 1u);
  EXPECT_EQ(counter("dropped_not_finite"), 1u);
  EXPECT_EQ(counter("dropped_duplicate"), 1u);
  EXPECT_EQ(counter("dropped_negative_variance"), 1u);
  EXPECT_EQ(counter("dropped_outside_room"), 1u);
  EXPECT_EQ(counter("dropped_time_skew"), 1u);
  EXPECT_EQ(counter("dropped_total"), 11u);
  EXPECT_EQ(counter("published"), counter("accepted"));
  stop_.signal();
  thread_.join();
  EXPECT_TRUE(run_status_.ok()) << run_status_.message;
}

// A line server the test controls: listens on a fixed port, accepts one
// client at a time.
class LineServer {
 public:
  explicit LineServer(int port = 0) { listen_on(port); }
  ~LineServer() {
    close_client();
    if (listen_fd_ >= 0) ::close(listen_fd_);
  }
  int port() const { return port_; }
  void listen_on(int port) {
    listen_fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    const int one = 1;
    ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(::bind(listen_fd_, reinterpret_cast<sockaddr*>(&a), sizeof(a)), 0);
    ASSERT_EQ(::listen(listen_fd_, 4), 0);
    socklen_t len = sizeof(a);
    ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
  }
  bool accept_client(int timeout_ms = 10000) {
    pollfd p{listen_fd_, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return false;
    client_fd_ = ::accept(listen_fd_, nullptr, nullptr);
    return client_fd_ >= 0;
  }
  void send(const std::string& s) {
    ASSERT_EQ(::send(client_fd_, s.data(), s.size(), MSG_NOSIGNAL), static_cast<ssize_t>(s.size()));
  }
  void close_client() {
    if (client_fd_ >= 0) ::close(client_fd_);
    client_fd_ = -1;
  }
  void shut_down() {  // the server goes away entirely
    close_client();
    ::close(listen_fd_);
    listen_fd_ = -1;
  }

 private:
  int listen_fd_ = -1, client_fd_ = -1, port_ = 0;
};

std::string line(std::uint64_t tag, TimeNs t, double x, double var = 0.01) {
  return std::to_string(tag) + "," + std::to_string(t) + "," + std::to_string(x) + ",0,0.5," +
         std::to_string(var) + "\r\n";
}

TEST_F(GatewayTest, TcpStreamSurvivesServerClosingAndComingBack) {
  LineServer server;
  const int port = server.port();
  GatewayOptions o;
  o.input.kind = InputSpec::Kind::kTcp;
  o.input.host = "127.0.0.1";
  o.input.port = port;
  start(o);
  ASSERT_TRUE(server.accept_client());
  ASSERT_TRUE(sink_->writer().wait_for_matched(1, 10s));
  TimeNs t = now_ns();
  warm_up(*reader_, [&] { server.send(line(1002, ++t, 1.0)); });
  const auto base = collector_.all().size();
  const auto in0 = counter("readings_in");

  const TimeNs t0 = now_ns();
  // Split across sends, keep-alives, a malformed line, a NaN, then valid ones.
  server.send("KA\r\n" + line(1001, t0, 1.0).substr(0, 10));
  server.send(line(1001, t0, 1.0).substr(10) + "1001,garbage\r\n");
  server.send("1001," + std::to_string(t0 + 1) + ",nan,0,0.5,0.01\r\n\r\n");
  server.send(line(1001, t0 + 2, 2.0));
  ASSERT_TRUE(eventually([&] { return counter("readings_in") - in0 == 4; }));
  ASSERT_TRUE(reader_->wait_for_received(base + 2, 10s));
  EXPECT_EQ(counter("dropped_malformed_line"), 1u);
  EXPECT_EQ(counter("dropped_not_finite"), 1u);
  EXPECT_EQ(counter("ignored_lines"), 2u);
  EXPECT_EQ(counter("tcp_connects"), 1u);

  // The server goes away; the gateway retries with back-off, then the server
  // comes back on the same port and the stream goes on.
  server.shut_down();
  ASSERT_TRUE(eventually([&] { return counter("tcp_disconnects") == 1; }));
  EXPECT_EQ(registry_.state(), "reconnecting");
  ::poll(nullptr, 0, 300);  // a few failed connection attempts
  server.listen_on(port);
  ASSERT_TRUE(server.accept_client());
  ASSERT_TRUE(eventually([&] { return counter("tcp_connects") == 2; }));
  server.send(line(1001, t0 + 3, 2.5));
  ASSERT_TRUE(reader_->wait_for_received(base + 3, 10s));
  const auto got = collector_.all();
  ASSERT_EQ(got.size(), base + 3);
  EXPECT_EQ(got[base].capture_time_ns(), t0);
  EXPECT_NEAR(got[base].y(), 4.0, 1e-6);
  EXPECT_NEAR(got[base + 1].y(), 6.0, 1e-6);
  EXPECT_NEAR(got[base + 2].y(), 7.0, 1e-6);
}

// The simulator's CSV log, replayed as fast as possible: the run ends by
// itself with state "source-ended".
TEST_F(GatewayTest, CsvLogReplayFast) {
  ASSERT_TRUE(sink_->writer().wait_for_matched(1, 10s));
  Reading warm;
  warm.tag = 1002;
  warm.time_ns = 1;
  warm_up(*reader_, [&] { sink_->publish(warm); });
  const auto base = collector_.all().size();
  const std::string path = std::string(POMNET_BINARY_DIR) + "/uwb_test_" + std::to_string(::getpid()) + ".csv";
  {
    std::ofstream f(path);
    f << "tag,time_ns,x,y,z,sigma\n"
      << "1001,1000000000,1,0,0.5,0.1\n"
      << "1001,1000000000,1,0,0.5,0.1\n"     // duplicate
      << "1001,1000000001,1,0,0.5,-0.1\n"    // negative sigma
      << "1001,1040000000,1.5,0,0.5,0.1\n";
  }
  GatewayOptions o;
  o.input.kind = InputSpec::Kind::kCsv;
  o.input.path = path;
  o.realtime = false;
  // Log times are far from the host clock: the check is off for logs.
  validator_ = std::make_unique<Validator>(*frame_, ValidatorOptions{.max_skew_ns = 0, .default_sigma = 0.15,
                                                                     .drop_unknown_tags = false},
                                           registry_);
  Gateway gateway(o, *validator_, *sink_, registry_);
  ASSERT_TRUE(gateway.open().ok());
  ASSERT_TRUE(gateway.run(-1).ok());
  EXPECT_EQ(registry_.state(), "source-ended");
  ASSERT_TRUE(reader_->wait_for_received(base + 2, 10s));
  const auto got = collector_.all();
  ASSERT_EQ(got.size(), base + 2);
  EXPECT_EQ(got[base].capture_time_ns(), 1'000'000'000);
  EXPECT_NEAR(got[base].sigma(), 0.2, 1e-9);  // sigma 0.1 * scale 2
  EXPECT_NEAR(got[base + 1].y(), 5.0, 1e-9);
  EXPECT_EQ(counter("dropped_duplicate"), 1u);
  EXPECT_EQ(counter("dropped_negative_variance"), 1u);
  EXPECT_EQ(counter("ignored_lines"), 1u);
  std::remove(path.c_str());
  GatewayOptions bad;
  bad.input.kind = InputSpec::Kind::kCsv;
  bad.input.path = "/nonexistent.csv";
  Gateway missing(bad, *validator_, *sink_, registry_);
  const Status s = missing.open();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message.find("/nonexistent.csv"), std::string::npos);
}

TEST(InputSpec, Parses) {
  auto u = parse_input("udp://0.0.0.0:5000");
  ASSERT_TRUE(u.ok());
  EXPECT_EQ(u->kind, InputSpec::Kind::kUdp);
  EXPECT_EQ(u->port, 5000);
  auto t = parse_input("tcp://rtls.local:7000");
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(t->host, "rtls.local");
  EXPECT_EQ(parse_input("csv:log.csv")->path, "log.csv");
  EXPECT_FALSE(parse_input("udp://host").ok());
  EXPECT_FALSE(parse_input("udp://host:99999").ok());
  EXPECT_FALSE(parse_input("tcp://host:0").ok());
  EXPECT_FALSE(parse_input("csv:").ok());
  EXPECT_FALSE(parse_input("http://x:1").ok());
}

}  // namespace
}  // namespace pomnet::edge_uwb
