#pragma once
// What a process reports in its NodeStatus heartbeat: named counters ("every
// drop has a counter"), gauges, recent errors, a state string. No DDS here
// (target pomnet::status_registry), so pure code can count its drops.
//
// counter()/gauge() look a name up under a lock (once, at setup); the
// reference they return stays valid for the registry's life and is a lock-free
// atomic, cheap to update from any thread.

#include <atomic>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace pomnet::dds {

class StatusCounter {
 public:
  void inc(std::uint64_t n = 1) noexcept { value_.fetch_add(n, std::memory_order_relaxed); }
  std::uint64_t value() const noexcept { return value_.load(std::memory_order_relaxed); }

 private:
  std::atomic<std::uint64_t> value_{0};
};

class StatusGauge {
 public:
  void set(double v) noexcept { value_.store(v, std::memory_order_relaxed); }
  double value() const noexcept { return value_.load(std::memory_order_relaxed); }

 private:
  std::atomic<double> value_{0.0};
};

struct StatusSnapshot {
  std::vector<std::pair<std::string, std::uint64_t>> counters;  // sorted by name
  std::vector<std::pair<std::string, double>> gauges;           // sorted by name
  std::vector<std::string> errors;                              // oldest first
  std::string state;
  std::uint64_t queue_depth = 0;
};

class StatusRegistry {
 public:
  static constexpr std::size_t kMaxErrors = 16;

  explicit StatusRegistry(std::string state = "starting") : state_(std::move(state)) {}

  // Created at 0 on first use.
  StatusCounter& counter(std::string_view name);
  StatusGauge& gauge(std::string_view name);
  // Current values, 0 when the name was never used.
  std::uint64_t counter_value(std::string_view name) const;
  double gauge_value(std::string_view name) const;

  // Keeps the newest kMaxErrors messages.
  void add_error(std::string message);
  void set_state(std::string state);
  std::string state() const;
  void set_queue_depth(std::uint64_t depth) noexcept { queue_depth_.store(depth); }

  StatusSnapshot snapshot() const;

 private:
  mutable std::mutex mutex_;
  std::map<std::string, std::unique_ptr<StatusCounter>, std::less<>> counters_;
  std::map<std::string, std::unique_ptr<StatusGauge>, std::less<>> gauges_;
  std::deque<std::string> errors_;
  std::string state_;
  std::atomic<std::uint64_t> queue_depth_{0};
};

}  // namespace pomnet::dds
