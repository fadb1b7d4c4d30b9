#pragma once
// Clean stop on SIGINT/SIGTERM. The handler only sets a flag and writes one
// byte to a pipe (both async-signal-safe); mains wait on it, then return
// normally so that their Participants are deleted (no /dev/shm leftovers).
//
//   auto& stop = dds::ShutdownSignal::install();
//   while (!stop.wait_for(std::chrono::milliseconds(100))) { ... }
//
// fd() becomes readable once a stop is requested and stays so: a poll() loop
// can watch it next to its sockets.

#include <chrono>

namespace pomnet::dds {

class ShutdownSignal {
 public:
  // Installs the handlers once per process; later calls return the same object.
  static ShutdownSignal& install();

  bool stop_requested() const;
  // Requests a stop as if a signal had come (from any thread).
  void request_stop();
  // Blocks until a stop is requested; returns true.
  bool wait();
  // True if a stop was requested within the duration.
  bool wait_for(std::chrono::milliseconds timeout);
  // The signal number that requested the stop, 0 for request_stop() or none.
  int signal_number() const;
  int fd() const;

 private:
  ShutdownSignal();
};

}  // namespace pomnet::dds
