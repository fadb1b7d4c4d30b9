#pragma once
// Injectable clocks. Times are UTC nanoseconds since the Unix epoch, as every
// pomnet topic carries them. Production code takes a Clock&; tests pass a
// ManualClock and never sleep.

#include <atomic>
#include <cstdint>

namespace pomnet {

using TimeNs = std::int64_t;
constexpr TimeNs kNsPerSecond = 1'000'000'000;
constexpr TimeNs kNsPerMs = 1'000'000;

constexpr TimeNs seconds_to_ns(double s) { return static_cast<TimeNs>(s * 1e9); }
constexpr double ns_to_seconds(TimeNs ns) { return static_cast<double>(ns) * 1e-9; }

// CPU time the calling thread has used (CLOCK_THREAD_CPUTIME_ID): what a
// piece of work costs on a shared, loaded machine, where wall time would
// count other threads' slices.
TimeNs thread_cpu_ns();

class Clock {
 public:
  virtual ~Clock() = default;
  virtual TimeNs now_ns() const = 0;
  // Blocks until now_ns() >= t (returns at once when already past).
  virtual void sleep_until(TimeNs t) = 0;
};

// The host's UTC clock (std::chrono::system_clock).
class SystemClock final : public Clock {
 public:
  TimeNs now_ns() const override;
  void sleep_until(TimeNs t) override;
  static SystemClock& instance();
};

// A clock that moves only when told; sleep_until jumps to the target time.
class ManualClock final : public Clock {
 public:
  explicit ManualClock(TimeNs start = 0) : now_(start) {}
  TimeNs now_ns() const override { return now_.load(); }
  void sleep_until(TimeNs t) override {
    if (t > now_.load()) now_.store(t);
  }
  void set(TimeNs t) { now_.store(t); }
  void advance(TimeNs dt) { now_.fetch_add(dt); }

 private:
  std::atomic<TimeNs> now_;
};

}  // namespace pomnet
