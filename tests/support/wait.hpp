#pragma once
// Waiting for a condition instead of sleeping a fixed time: a fixed sleep is
// either too long (slow suite) or, on a loaded 2-core CI machine, too short
// (a test that fails by chance).

#include <chrono>
#include <thread>

namespace pomnet::test {

// Polls `done()` every `poll` until it holds; false after `timeout`.
template <typename Done>
bool wait_until(Done&& done, std::chrono::milliseconds timeout,
                std::chrono::milliseconds poll = std::chrono::milliseconds(20)) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() >= until) return false;
    std::this_thread::sleep_for(poll);
  }
  return true;
}

// Waits until `count()` has not grown for `quiet` (the last samples of a run
// have arrived), for at most `timeout`.
template <typename Count>
void wait_until_settled(Count&& count, std::chrono::milliseconds quiet = std::chrono::milliseconds(300),
                        std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  auto last = count();
  auto last_change = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const auto now_count = count();
    const auto now = std::chrono::steady_clock::now();
    if (now_count != last) {
      last = now_count;
      last_change = now;
    } else if (now - last_change >= quiet) {
      return;
    }
  }
}

}  // namespace pomnet::test
