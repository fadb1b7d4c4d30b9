#include "pomnet/dds/status_reporter.hpp"

#include <unistd.h>

#include <array>

#include <spdlog/spdlog.h>

namespace pomnet::dds {

namespace {

std::string host_name() {
  std::array<char, 256> buf{};
  if (::gethostname(buf.data(), buf.size() - 1) != 0) return "unknown";
  return buf.data();
}

}  // namespace

pomnet::NodeStatus build_node_status(const StatusReporterOptions& options, const StatusSnapshot& snap,
                                     TimeNs now_ns, double uptime_s, double rate_hz) {
  static const std::string host = host_name();
  pomnet::NodeStatus s;
  s.node(options.node);
  s.schema_version(1);
  s.kind(options.kind);
  s.room(options.room);
  s.host(host);
  s.pid(static_cast<int32_t>(::getpid()));
  s.time_ns(now_ns);
  s.uptime_s(uptime_s);
  s.state(snap.state);
  s.rate_hz(rate_hz);
  s.queue_depth(static_cast<uint32_t>(snap.queue_depth));
  for (const auto& [name, value] : snap.counters) {
    pomnet::Counter c;
    c.name(name);
    c.value(value);
    s.counters().push_back(std::move(c));
  }
  for (const auto& [name, value] : snap.gauges) {
    pomnet::Gauge g;
    g.name(name);
    g.value(value);
    s.gauges().push_back(std::move(g));
  }
  s.errors(snap.errors);
  return s;
}

StatusReporter::StatusReporter(Participant& participant, StatusRegistry& registry,
                               StatusReporterOptions options, Clock& clock)
    : registry_(registry),
      options_(std::move(options)),
      clock_(clock),
      writer_(participant, WriterOptions{.partitions = options_.partitions, .qos = std::nullopt}),
      start_ns_(clock_.now_ns()),
      last_ns_(start_ns_) {}

StatusReporter::~StatusReporter() { stop(); }

void StatusReporter::start() {
  std::lock_guard lock(mutex_);
  if (thread_.joinable() || stopped_) return;
  thread_ = std::thread([this] { run(); });
}

void StatusReporter::stop() {
  {
    std::lock_guard lock(mutex_);
    if (stopped_) return;
    stopping_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
  registry_.set_state("stopped");
  publish_now();
  // It is reliable: give matched monitors a moment to acknowledge the last
  // heartbeat before the writer goes (an unacknowledged sample dies with it,
  // and the process's "stopped" would never be seen).
  writer_.get().wait_for_acknowledgments(eprosima::fastrtps::Duration_t(0, 300'000'000));
  std::lock_guard lock(mutex_);
  stopped_ = true;
}

bool StatusReporter::publish_now() {
  std::lock_guard lock(mutex_);
  const TimeNs now = clock_.now_ns();
  double rate = 0.0;
  if (!options_.rate_counter.empty()) {
    const std::uint64_t count = registry_.counter_value(options_.rate_counter);
    if (now > last_ns_) rate = static_cast<double>(count - last_count_) / ns_to_seconds(now - last_ns_);
    last_count_ = count;
  }
  last_ns_ = now;
  const pomnet::NodeStatus s =
      build_node_status(options_, registry_.snapshot(), now, ns_to_seconds(now - start_ns_), rate);
  return writer_.write(s);
}

void StatusReporter::run() {
  auto next = std::chrono::steady_clock::now();
  for (;;) {
    try {
      publish_now();
    } catch (const std::exception& e) {
      spdlog::error("status reporter: {}", e.what());
    }
    next += options_.period;
    std::unique_lock lock(mutex_);
    if (cv_.wait_until(lock, next, [&] { return stopping_; })) return;
  }
}

}  // namespace pomnet::dds
