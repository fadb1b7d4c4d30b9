#include "pomnet/edge_uwb/gateway.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cstring>
#include <fstream>

namespace pomnet::edge_uwb {

namespace {

std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::string errno_text() { return std::strerror(errno); }

Result<std::pair<std::string, int>> host_port(std::string_view s, std::string_view uri) {
  const auto colon = s.rfind(':');
  if (colon == std::string_view::npos || colon == 0) {
    return Status::error("input '" + std::string(uri) + "': want HOST:PORT");
  }
  int port = -1;
  const std::string_view ps = s.substr(colon + 1);
  const auto [p, ec] = std::from_chars(ps.data(), ps.data() + ps.size(), port);
  if (ps.empty() || ec != std::errc() || p != ps.data() + ps.size() || port < 0 || port > 65535) {
    return Status::error("input '" + std::string(uri) + "': port '" + std::string(ps) + "' is not 0..65535");
  }
  return std::pair{std::string(s.substr(0, colon)), port};
}

// Resolves host:port (IPv4) into a sockaddr.
Result<sockaddr_in> resolve(const std::string& host, int port, bool passive) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_flags = passive ? AI_PASSIVE : 0;
  addrinfo* res = nullptr;
  const int rc = ::getaddrinfo(host.empty() ? nullptr : host.c_str(), nullptr, &hints, &res);
  if (rc != 0 || res == nullptr) {
    return Status::error("cannot resolve '" + host + "': " + ::gai_strerror(rc));
  }
  sockaddr_in a{};
  std::memcpy(&a, res->ai_addr, sizeof(a));
  ::freeaddrinfo(res);
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  return a;
}

class Fd {
 public:
  explicit Fd(int fd = -1) : fd_(fd) {}
  ~Fd() { reset(); }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }
  void reset(int fd = -1) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = fd;
  }

 private:
  int fd_;
};

}  // namespace

Result<InputSpec> parse_input(std::string_view uri) {
  InputSpec spec;
  if (uri.substr(0, 6) == "udp://" || uri.substr(0, 6) == "tcp://") {
    spec.kind = uri[0] == 'u' ? InputSpec::Kind::kUdp : InputSpec::Kind::kTcp;
    auto hp = host_port(uri.substr(6), uri);
    if (!hp) return hp.status();
    spec.host = hp->first;
    spec.port = hp->second;
    if (spec.kind == InputSpec::Kind::kTcp && spec.port == 0) {
      return Status::error("input '" + std::string(uri) + "': a TCP server port cannot be 0");
    }
    return spec;
  }
  if (uri.substr(0, 4) == "csv:" && uri.size() > 4) {
    spec.kind = InputSpec::Kind::kCsv;
    spec.path = std::string(uri.substr(4));
    return spec;
  }
  return Status::error("input '" + std::string(uri) + "': want udp://ADDR:PORT, tcp://HOST:PORT or csv:FILE");
}

Gateway::Gateway(GatewayOptions options, Validator& validator, ReadingSink& sink,
                 dds::StatusRegistry& registry, Clock& clock)
    : options_(std::move(options)),
      validator_(validator),
      sink_(sink),
      registry_(registry),
      clock_(clock),
      published_(registry.counter("published")),
      publish_failed_(registry.counter("publish_failed")),
      connects_(registry.counter("tcp_connects")),
      disconnects_(registry.counter("tcp_disconnects")),
      oversize_(registry.counter("oversize_lines")) {}

Gateway::~Gateway() {
  if (udp_fd_ >= 0) ::close(udp_fd_);
}

Status Gateway::open() {
  const InputSpec& in = options_.input;
  if (in.kind == InputSpec::Kind::kCsv) {
    std::ifstream f(in.path);
    if (!f) return Status::error("input csv:" + in.path + ": cannot open: " + errno_text());
    return Status::ok_status();
  }
  if (in.kind != InputSpec::Kind::kUdp || udp_fd_ >= 0) return Status::ok_status();
  const std::string what = "input udp://" + in.host + ":" + std::to_string(in.port);
  auto addr = resolve(in.host, in.port, true);
  if (!addr) return Status::error(what + ": " + addr.error());
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return Status::error(what + ": socket: " + errno_text());
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  const int rcvbuf = 4 << 20;  // absorb bursts while the publisher is busy
  ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof(rcvbuf));
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&*addr), sizeof(sockaddr_in)) != 0) {
    const std::string e = errno_text();
    ::close(fd);
    return Status::error(what + ": bind: " + e);
  }
  sockaddr_in bound{};
  socklen_t len = sizeof(bound);
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&bound), &len);
  udp_port_ = ntohs(bound.sin_port);
  udp_fd_ = fd;
  return Status::ok_status();
}

Status Gateway::run(int stop_fd) {
  last_tick_ns_ = steady_ns();
  Status s;
  switch (options_.input.kind) {
    case InputSpec::Kind::kUdp: s = run_udp(stop_fd); break;
    case InputSpec::Kind::kTcp: s = run_tcp(stop_fd); break;
    case InputSpec::Kind::kCsv: s = run_csv(stop_fd); break;
  }
  tick();
  return s;
}

void Gateway::handle(const Parsed& parsed, std::int64_t arrival_ns) {
  const auto reading = validator_.process(parsed);
  if (!reading) return;
  if (!sink_.publish(*reading)) {
    publish_failed_.inc();
    return;
  }
  published_.inc();
  ++per_tag_[reading->tag];
  const std::int64_t latency = steady_ns() - arrival_ns;
  latencies_.push_back(latency);
  if (options_.latency_log != nullptr) options_.latency_log->push_back(latency);
}

void Gateway::handle_line(std::string_view line, const LineOptions& o, std::int64_t arrival_ns) {
  handle(parse_line(line, o), arrival_ns);
}

void Gateway::maybe_tick() {
  if (steady_ns() - last_tick_ns_ >= kNsPerSecond) tick();
}

void Gateway::tick() {
  const std::int64_t now = steady_ns();
  const double secs = std::max(1e-9, ns_to_seconds(now - last_tick_ns_));
  for (auto& [tag, n] : per_tag_) {
    registry_.gauge("rate_hz/tag/" + std::to_string(tag)).set(static_cast<double>(n) / secs);
    n = 0;
  }
  if (!latencies_.empty()) {
    auto pct = [&](double q) {
      const auto k = static_cast<std::size_t>(q * static_cast<double>(latencies_.size() - 1));
      std::nth_element(latencies_.begin(), latencies_.begin() + static_cast<long>(k), latencies_.end());
      return static_cast<double>(latencies_[k]) / 1e3;
    };
    registry_.gauge("latency_us_p50").set(pct(0.5));
    registry_.gauge("latency_us_p99").set(pct(0.99));
    latencies_.clear();
  }
  last_tick_ns_ = now;
}

bool Gateway::wait_stop(int stop_fd, int timeout_ms) {
  pollfd p{stop_fd, POLLIN, 0};
  if (stop_fd < 0) {
    ::poll(nullptr, 0, timeout_ms);
    return false;
  }
  return ::poll(&p, 1, timeout_ms) > 0;
}

Status Gateway::run_udp(int stop_fd) {
  if (udp_fd_ < 0) {
    if (Status s = open(); !s) return s;
  }
  registry_.set_state("listening");
  std::uint8_t buf[2048];
  pollfd fds[2] = {{udp_fd_, POLLIN, 0}, {stop_fd, POLLIN, 0}};
  for (;;) {
    const int r = ::poll(fds, stop_fd >= 0 ? 2 : 1, options_.poll_timeout_ms);
    if (r < 0 && errno != EINTR) return Status::error("udp poll: " + errno_text());
    if (stop_fd >= 0 && (fds[1].revents & POLLIN)) return Status::ok_status();
    if (r > 0 && (fds[0].revents & POLLIN)) {
      for (int i = 0; i < 64; ++i) {
        // MSG_TRUNC: the datagram's real length, so an overlong packet is seen as such.
        const ssize_t n = ::recv(udp_fd_, buf, sizeof(buf), MSG_TRUNC);
        if (n < 0) break;  // EAGAIN: drained
        const std::int64_t arrival = steady_ns();
        const std::size_t len = static_cast<std::size_t>(n);
        if (len > sizeof(buf)) {
          handle(Parsed::dropped(DropReason::kLongPacket), arrival);
          continue;
        }
        handle(parse_packet(std::span<const std::uint8_t>(buf, len), options_.packet), arrival);
      }
    }
    maybe_tick();
  }
}

Status Gateway::run_tcp(int stop_fd) {
  const InputSpec& in = options_.input;
  const std::string what = "tcp://" + in.host + ":" + std::to_string(in.port);
  int backoff = options_.reconnect_min_ms;
  constexpr std::size_t kMaxLine = 4096;
  for (;;) {
    registry_.set_state(connects_.value() == 0 ? "connecting" : "reconnecting");
    auto addr = resolve(in.host, in.port, false);
    Fd sock;
    bool connected = false;
    if (addr) {
      sock.reset(::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0));
      if (sock.get() >= 0) {
        const int rc = ::connect(sock.get(), reinterpret_cast<const sockaddr*>(&*addr), sizeof(sockaddr_in));
        if (rc == 0) {
          connected = true;
        } else if (errno == EINPROGRESS) {
          pollfd fds[2] = {{sock.get(), POLLOUT, 0}, {stop_fd, POLLIN, 0}};
          const int r = ::poll(fds, stop_fd >= 0 ? 2 : 1, options_.connect_timeout_ms);
          if (stop_fd >= 0 && (fds[1].revents & POLLIN)) return Status::ok_status();
          int err = 0;
          socklen_t len = sizeof(err);
          if (r > 0 && ::getsockopt(sock.get(), SOL_SOCKET, SO_ERROR, &err, &len) == 0 && err == 0) {
            connected = true;
          }
        }
      }
    } else {
      registry_.add_error(what + ": " + addr.error());
    }
    if (connected) {
      connects_.inc();
      registry_.set_state("connected");
      backoff = options_.reconnect_min_ms;
      LineFramer framer(kMaxLine);
      char buf[8192];
      pollfd fds[2] = {{sock.get(), POLLIN, 0}, {stop_fd, POLLIN, 0}};
      bool open_conn = true;
      while (open_conn) {
        const int r = ::poll(fds, stop_fd >= 0 ? 2 : 1, options_.poll_timeout_ms);
        if (stop_fd >= 0 && (fds[1].revents & POLLIN)) return Status::ok_status();
        if (r > 0 && (fds[0].revents & (POLLIN | POLLHUP | POLLERR))) {
          const ssize_t n = ::recv(sock.get(), buf, sizeof(buf), 0);
          if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR)) {
            open_conn = false;
          } else if (n > 0) {
            const std::int64_t arrival = steady_ns();
            framer.feed(
                std::string_view(buf, static_cast<std::size_t>(n)),
                [&](std::string_view line) { handle_line(line, options_.line, arrival); },
                [&] {
                  oversize_.inc();
                  handle(Parsed::dropped(DropReason::kMalformedLine), arrival);
                });
          }
        }
        maybe_tick();
      }
      disconnects_.inc();
      registry_.add_error(what + ": server closed the connection");
    }
    registry_.set_state("reconnecting");
    if (wait_stop(stop_fd, backoff)) return Status::ok_status();
    maybe_tick();
    backoff = std::min(backoff * 2, options_.reconnect_max_ms);
  }
}

Status Gateway::run_csv(int stop_fd) {
  const std::string& path = options_.input.path;
  std::ifstream f(path);
  if (!f) return Status::error("input csv:" + path + ": cannot open: " + errno_text());
  registry_.set_state("replaying");
  std::string line;
  bool have_start = false;
  TimeNs log_start = 0, clock_start = 0;
  std::size_t line_no = 0;
  while (std::getline(f, line)) {
    ++line_no;
    const Parsed p = parse_line(line, options_.csv);
    if (options_.realtime && p.kind == Parsed::Kind::kReading) {
      if (!have_start) {
        have_start = true;
        log_start = p.reading.time_ns;
        clock_start = clock_.now_ns();
      }
      TimeNs offset = 0;
      if (__builtin_sub_overflow(p.reading.time_ns, log_start, &offset)) offset = 0;
      const TimeNs target = clock_start + std::max<TimeNs>(0, offset);
      for (TimeNs now = clock_.now_ns(); now < target; now = clock_.now_ns()) {
        const auto ms = static_cast<int>(std::min<TimeNs>((target - now) / kNsPerMs + 1, options_.poll_timeout_ms));
        if (wait_stop(stop_fd, ms)) return Status::ok_status();
        maybe_tick();
      }
    } else if ((line_no & 1023) == 0 && wait_stop(stop_fd, 0)) {
      return Status::ok_status();
    }
    handle(p, steady_ns());
    maybe_tick();
  }
  registry_.set_state("source-ended");
  return Status::ok_status();
}

}  // namespace pomnet::edge_uwb
