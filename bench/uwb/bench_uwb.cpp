// bench_uwb: how many readings per second the edge-uwb gateway forwards on
// one core, and the latency it adds (packet arrival -> DDS write returned).
//
// In one process: the real Gateway (UDP on loopback, validation, transform,
// DdsSink publishing on the loopback profile) on a thread pinned to CPU 0, a
// DDS subscriber in a second participant, and a sender on CPU 1. Two runs:
// flat out (throughput = readings published / gateway thread CPU seconds, and
// / wall seconds) and paced at a realistic rate (latency without queueing).
//   bench_uwb [--readings N] [--paced-rate R] [--tags T]
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "pomnet/options/options.hpp"
#include "pomnet/clock.hpp"
#include "pomnet/dds/partition.hpp"
#include "pomnet/edge_uwb/dds_sink.hpp"

namespace pomnet::edge_uwb {
namespace {

void pin(int cpu) {
  const int n = static_cast<int>(std::thread::hardware_concurrency());
  if (n <= 1) return;
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu % n, &set);
  pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
}

double thread_cpu_s() {
  return ns_to_seconds(thread_cpu_ns());
}

double pct(std::vector<std::int64_t> v, double q) {
  if (v.empty()) return 0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return static_cast<double>(v[k]) / 1e3;
}

struct RunResult {
  std::uint64_t sent = 0, in = 0, published = 0, delivered = 0, dropped = 0, failed = 0;
  double gateway_cpu_s = 0, wall_s = 0;
  std::vector<std::int64_t> latency;
};

RunResult run(int readings, double rate, int tags) {
  dds::ParticipantOptions po;
  po.profile_file = POMNET_SOURCE_DIR "/deploy/profiles/loopback.xml";
  po.domain_id = 90 + static_cast<int>(::getpid() % 10);
  po.name = "bench-uwb-pub";
  dds::Participant pub(po);
  po.name = "bench-uwb-sub";
  dds::Participant sub(po);
  const std::string room = "bench-" + std::to_string(::getpid());
  std::atomic<std::uint64_t> delivered{0};
  dds::Reader<pomnet::UwbReading> reader(sub, {.partitions = {dds::partition_for_room(room)}, .qos = std::nullopt},
                                         [&](const pomnet::UwbReading&) { delivered.fetch_add(1); });
  RoomFrame::Params p;
  p.room_id = room;
  p.xmax = 10;
  p.ymax = 10;
  for (int t = 0; t < tags; ++t) p.persons[static_cast<std::uint64_t>(1000 + t)] = "p" + std::to_string(t);
  dds::StatusRegistry registry;
  Validator validator(RoomFrame(p), ValidatorOptions{}, registry);
  DdsSink sink(pub, room);
  RunResult r;
  r.latency.reserve(static_cast<std::size_t>(readings) + 1000);
  GatewayOptions o;
  o.input.kind = InputSpec::Kind::kUdp;
  o.input.host = "127.0.0.1";
  o.latency_log = &r.latency;
  Gateway gateway(o, validator, sink, registry);
  if (!gateway.open().ok()) std::exit(3);
  int stop[2];
  if (::pipe(stop) != 0) std::exit(3);
  std::thread gw([&] {
    pin(0);
    const double c0 = thread_cpu_s();
    (void)gateway.run(stop[0]);
    r.gateway_cpu_s = thread_cpu_s() - c0;
  });

  pin(1);
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<std::uint16_t>(gateway.udp_port()));
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  auto send = [&](std::uint64_t tag, TimeNs t) {
    PacketFields f;
    f.tag = tag;
    f.x = 2.0f;
    f.y = 3.0f;
    f.z = 1.0f;
    f.variance = 0.01f;
    f.time = t;
    std::array<std::uint8_t, kPacketSize> b{};
    encode_packet(f, b);
    ::sendto(fd, b.data(), b.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof(to));
  };
  // Warm up until readings flow end to end.
  sink.writer().wait_for_matched(1, std::chrono::seconds(10));
  TimeNs t = SystemClock::instance().now_ns();
  for (int i = 0; i < 500 && delivered.load() == 0; ++i) {
    send(999, ++t);
    reader.wait_for_received(1, std::chrono::milliseconds(10));
  }
  r.latency.clear();
  const auto in0 = registry.counter_value("readings_in");
  const auto pub0 = registry.counter_value("published");
  const auto del0 = delivered.load();
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < readings; ++i) {
    if (rate > 0) {
      const auto due = start + std::chrono::nanoseconds(static_cast<std::int64_t>(i * 1e9 / rate));
      while (std::chrono::steady_clock::now() < due) {
      }
    }
    // Host-clock times (the validator drops readings > 2 s off), strictly increasing.
    t = std::max(SystemClock::instance().now_ns(), t + 1);
    send(static_cast<std::uint64_t>(1000 + i % tags), t);
  }
  r.sent = static_cast<std::uint64_t>(readings);
  // Until the gateway has taken everything the kernel delivered to it.
  std::uint64_t last = 0;
  for (int quiet = 0; quiet < 20;) {
    ::poll(nullptr, 0, 10);
    const auto now_in = registry.counter_value("readings_in");
    quiet = now_in == last ? quiet + 1 : 0;
    last = now_in;
    if (now_in - in0 >= r.sent) break;
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ::poll(nullptr, 0, 200);
  if (::write(stop[1], "x", 1) != 1) std::exit(3);
  gw.join();
  ::close(fd);
  ::close(stop[0]);
  ::close(stop[1]);
  r.in = registry.counter_value("readings_in") - in0;
  r.published = registry.counter_value("published") - pub0;
  r.delivered = delivered.load() - del0;
  r.dropped = registry.counter_value("dropped_total");
  r.failed = registry.counter_value("publish_failed");
  return r;
}

}  // namespace
}  // namespace pomnet::edge_uwb

int main(int argc, char** argv) {
  int readings = 200000, tags = 10;
  double paced = 2000;
  {
    namespace options = pomnet::options;
    CLI::App app{"Times the UWB gateway: UDP loopback -> validate -> DDS publish.", "bench_uwb"};
    options::setup(app, "[options]");
    app.add_option("--readings", readings, "readings sent flat out")->option_text("N")->check(options::whole(1, 100000000));
    app.add_option("--paced-rate", paced, "readings per second of the paced run")
        ->option_text("R")
        ->check(options::positive());
    app.add_option("--tags", tags, "tags")->option_text("N")->check(options::whole(1, 100000));
    if (const auto code = options::parse(app, argc, argv)) return *code;
  }
  using pomnet::edge_uwb::pct;
  std::printf("bench_uwb: gateway on CPU 0 (UDP loopback -> validate -> DDS publish, loopback profile,\n"
              "           one subscriber in-process), sender on CPU 1, %d tags, %u hardware threads\n",
              tags, std::thread::hardware_concurrency());
  const auto flat = pomnet::edge_uwb::run(readings, 0, tags);
  std::printf("flat out: sent %llu, gateway got %llu (the rest overflowed the socket buffer), "
              "validation drops %llu, publish failed %llu, published %llu, subscriber got %llu\n",
              static_cast<unsigned long long>(flat.sent), static_cast<unsigned long long>(flat.in),
              static_cast<unsigned long long>(flat.dropped), static_cast<unsigned long long>(flat.failed),
              static_cast<unsigned long long>(flat.published), static_cast<unsigned long long>(flat.delivered));
  std::printf("  forwarded: %.0f readings/s per gateway CPU second (%.3f s CPU), %.0f readings/s wall\n",
              static_cast<double>(flat.published) / std::max(1e-9, flat.gateway_cpu_s), flat.gateway_cpu_s,
              static_cast<double>(flat.published) / flat.wall_s);
  std::printf("  added latency arrival->publish: p50 %.1f us, p99 %.1f us\n", pct(flat.latency, 0.5),
              pct(flat.latency, 0.99));
  const int paced_n = static_cast<int>(std::min<double>(readings, paced * 5));
  const auto slow = pomnet::edge_uwb::run(paced_n, paced, tags);
  std::printf("paced %.0f/s: sent %llu, gateway got %llu, validation drops %llu, publish failed %llu, "
              "published %llu, subscriber got %llu\n", paced,
              static_cast<unsigned long long>(slow.sent), static_cast<unsigned long long>(slow.in),
              static_cast<unsigned long long>(slow.dropped), static_cast<unsigned long long>(slow.failed),
              static_cast<unsigned long long>(slow.published),
              static_cast<unsigned long long>(slow.delivered));
  std::printf("  added latency arrival->publish: p50 %.1f us, p99 %.1f us\n", pct(slow.latency, 0.5),
              pct(slow.latency, 0.99));
  return 0;
}
