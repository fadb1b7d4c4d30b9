#pragma once
// The edge-uwb input loop: reads one input (UDP packets, a TCP text stream,
// or a CSV log), parses, validates and hands each valid reading to a sink.
// No DDS here: the sink is an interface (dds_sink.hpp has the DDS one).
//
// UDP: bound socket, poll() with a timeout (never a busy loop), up to 64
//   datagrams per wake-up. TCP: the gateway is the client; when the server
//   closes or cannot be reached it reconnects with exponential back-off
//   (reconnect_min doubling up to reconnect_max, reset after a connection).
//   CSV: line by line, at the log's original pace (realtime) or at once.
//
// State (registry state string): "starting", "listening" (UDP), "connecting",
// "connected", "reconnecting" (TCP), "replaying", "source-ended" (CSV),
// "stopped". Counters besides the Validator's: published, publish_failed,
// tcp_connects, tcp_disconnects, oversize_lines. Gauges each second:
// rate_hz/tag/<id> (published per tag), latency_us_p50 / _p99 (packet arrival
// to publish over the last second).

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "pomnet/clock.hpp"
#include "pomnet/dds/status_registry.hpp"
#include "pomnet/edge_uwb/core.hpp"
#include "pomnet/edge_uwb/parse.hpp"
#include "pomnet/status.hpp"

namespace pomnet::edge_uwb {

struct InputSpec {
  enum class Kind { kUdp, kTcp, kCsv };
  Kind kind = Kind::kUdp;
  std::string host;  // UDP: bind address; TCP: server host
  int port = 0;      // UDP: 0 picks a free port (see Gateway::udp_port)
  std::string path;  // CSV file
};
// "udp://ADDR:PORT", "tcp://HOST:PORT" or "csv:FILE".
Result<InputSpec> parse_input(std::string_view uri);

class ReadingSink {
 public:
  virtual ~ReadingSink() = default;
  // False when the reading could not be published (counted publish_failed).
  virtual bool publish(const Reading& reading) = 0;
};

struct GatewayOptions {
  InputSpec input;
  PacketOptions packet;
  LineOptions line;                       // TCP lines
  LineOptions csv = csv_log_options();    // CSV log lines
  bool realtime = true;                   // CSV: keep the log's timing
  int poll_timeout_ms = 100;              // how often the loop looks at the stop fd
  int reconnect_min_ms = 100;
  int reconnect_max_ms = 5000;
  int connect_timeout_ms = 2000;
  // When set, every arrival-to-publish latency (ns) is appended (bench).
  std::vector<std::int64_t>* latency_log = nullptr;
};

class Gateway {
 public:
  Gateway(GatewayOptions options, Validator& validator, ReadingSink& sink, dds::StatusRegistry& registry,
          Clock& clock = SystemClock::instance());
  ~Gateway();
  Gateway(const Gateway&) = delete;
  Gateway& operator=(const Gateway&) = delete;

  // Binds the UDP socket / opens the CSV file (TCP connects in run()).
  // Errors name the input.
  Status open();
  // The bound UDP port (after open()).
  int udp_port() const { return udp_port_; }
  // Runs until `stop_fd` becomes readable, the CSV log ends, or a fatal
  // error (returned). stop_fd < 0: no stop fd.
  Status run(int stop_fd);

 private:
  Status run_udp(int stop_fd);
  Status run_tcp(int stop_fd);
  Status run_csv(int stop_fd);
  void handle(const Parsed& parsed, std::int64_t arrival_ns);
  void handle_line(std::string_view line, const LineOptions& o, std::int64_t arrival_ns);
  void tick();  // once a second: gauges
  void maybe_tick();
  bool wait_stop(int stop_fd, int timeout_ms);

  GatewayOptions options_;
  Validator& validator_;
  ReadingSink& sink_;
  dds::StatusRegistry& registry_;
  Clock& clock_;
  dds::StatusCounter& published_;
  dds::StatusCounter& publish_failed_;
  dds::StatusCounter& connects_;
  dds::StatusCounter& disconnects_;
  dds::StatusCounter& oversize_;
  int udp_fd_ = -1;
  int udp_port_ = 0;
  std::map<std::uint64_t, std::uint64_t> per_tag_;  // published since last tick
  std::vector<std::int64_t> latencies_;             // since last tick
  std::int64_t last_tick_ns_ = 0;
};

}  // namespace pomnet::edge_uwb
