#include "pomnet/dds/shutdown.hpp"

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <stdexcept>

namespace pomnet::dds {

namespace {

std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
int g_pipe[2] = {-1, -1};
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<int>::is_always_lock_free,
              "signal handler needs lock-free atomics");

void notify_pipe() {
  const int saved = errno;
  const char byte = 1;
  // Non-blocking: when the pipe is full it is readable already.
  [[maybe_unused]] const auto n = ::write(g_pipe[1], &byte, 1);
  errno = saved;
}

extern "C" void on_signal(int sig) {
  g_signal.store(sig);
  g_stop.store(true);
  notify_pipe();
}

}  // namespace

ShutdownSignal::ShutdownSignal() {
  if (::pipe2(g_pipe, O_CLOEXEC | O_NONBLOCK) != 0) throw std::runtime_error("pipe2 failed");
  struct sigaction sa {};
  sa.sa_handler = &on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  if (::sigaction(SIGINT, &sa, nullptr) != 0 || ::sigaction(SIGTERM, &sa, nullptr) != 0) {
    throw std::runtime_error("sigaction failed");
  }
}

ShutdownSignal& ShutdownSignal::install() {
  static ShutdownSignal instance;
  return instance;
}

bool ShutdownSignal::stop_requested() const { return g_stop.load(); }

void ShutdownSignal::request_stop() {
  g_stop.store(true);
  notify_pipe();
}

bool ShutdownSignal::wait() {
  while (!wait_for(std::chrono::milliseconds(1000))) {
  }
  return true;
}

bool ShutdownSignal::wait_for(std::chrono::milliseconds timeout) {
  if (g_stop.load()) return true;
  pollfd p{g_pipe[0], POLLIN, 0};
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!g_stop.load()) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) break;
    const int r = ::poll(&p, 1, static_cast<int>(left.count()));
    if (r > 0) break;
    if (r < 0 && errno != EINTR) break;
  }
  return g_stop.load();
}

int ShutdownSignal::signal_number() const { return g_signal.load(); }

int ShutdownSignal::fd() const { return g_pipe[0]; }

}  // namespace pomnet::dds
