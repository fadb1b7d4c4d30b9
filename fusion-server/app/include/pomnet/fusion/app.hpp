#pragma once
// The fusion-server process behind pomnet-fusion-server's main, testable in
// one process: configure() loads and checks the room files (and the offline
// inputs), run() serves the rooms over DDS until stop(), a signal or
// --duration (or, with --offline, runs on the files and returns), stop()
// may come from any thread. Exit codes: pomnet/exit_codes.hpp; a failure has
// its one line in error().

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "pomnet/config/room.hpp"
#include "pomnet/dds/shutdown.hpp"
#include "pomnet/fusion/app_options.hpp"

namespace pomnet::fusion {

class FusionApp {
 public:
  explicit FusionApp(AppOptions options);
  FusionApp(const FusionApp&) = delete;
  FusionApp& operator=(const FusionApp&) = delete;

  // kExitOk, kExitUsage (options that do not go together), kExitConfig (a
  // room file unreadable or invalid, a room given twice).
  int configure();
  // After configure(). Online: kExitOk once stopped, kExitRuntime when DDS
  // setup fails. Offline: kExitOk when the files are done, kExitRuntime when
  // an input or output fails. `signal`, when given, stops it too.
  int run(dds::ShutdownSignal* signal = nullptr);
  // Finishes and publishes the sets in hand, then run() returns. Thread-safe.
  void stop();

  // The one line of the last failure.
  const std::string& error() const { return error_; }
  const std::vector<config::Room>& rooms() const { return rooms_; }
  const AppOptions& options() const { return options_; }
  // Online: true from when the server runs until it has stopped.
  bool serving() const { return serving_.load(); }
  // Online: sets published so far (after run(): in all).
  std::uint64_t sets_published() const { return sets_published_.load(); }

 private:
  int fail(int code, std::string message);
  int run_online(dds::ShutdownSignal* signal);
  int run_offline();

  AppOptions options_;
  std::vector<config::Room> rooms_;
  std::string error_;
  bool configured_ = false;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_requested_ = false;
  std::atomic<bool> serving_{false};
  std::atomic<std::uint64_t> sets_published_{0};
};

}  // namespace pomnet::fusion
