#pragma once
// DDS domains and ports that no other test process holds at the same time.
//
// ctest runs two tests at once (and a developer may run a second suite beside
// CI); formulas like `100 + pid % 100` collide by chance. Instead each number
// is leased: the lowest free one in a range is taken with an exclusive flock on
// a file in /tmp/pomnet-test-leases, held until the process exits. The kernel
// drops the lock when the process dies, however it dies, so a crashed test
// never leaks a lease. Child processes a test starts get the number on their
// command line; the lease stays with the test, which outlives them.

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <map>
#include <mutex>
#include <stdexcept>
#include <string>

namespace pomnet::test {

namespace detail {

// Takes the lowest number in [first, last] whose lock file no other process
// holds; the descriptor is kept open (and so locked) for the process's life.
inline int lease_number(const std::string& kind, int first, int last) {
  const std::string dir = "/tmp/pomnet-test-leases";
  ::mkdir(dir.c_str(), 0777);
  ::chmod(dir.c_str(), 0777);  // shared by every user that runs the suite
  for (int n = first; n <= last; ++n) {
    const std::string path = dir + "/" + kind + "-" + std::to_string(n);
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return n;  // fd intentionally kept open
    ::close(fd);
  }
  throw std::runtime_error("test lease: every " + kind + " in " + std::to_string(first) + ".." +
                           std::to_string(last) + " is held by another test process");
}

// The n-th number of a kind this process leased, leasing it on first use.
inline int leased(const std::string& kind, int index, int first, int last) {
  static std::mutex mutex;
  static std::map<std::pair<std::string, int>, int> numbers;
  const std::lock_guard lock(mutex);
  const auto key = std::make_pair(kind, index);
  if (const auto it = numbers.find(key); it != numbers.end()) return it->second;
  return numbers[key] = lease_number(kind, first, last);
}

}  // namespace detail

// A DDS domain of this process's own; `index` picks another one for tests that
// need two domains (a live one and a replay one). Fast DDS's default port
// mapping allows domains up to 232; 100..232 stays away from domain 0, where a
// developer's own processes run.
inline int unique_domain(int index = 0) { return detail::leased("domain", index, 100, 232); }

// A TCP/UDP port of this process's own, and the one above it (a discovery
// server and its backup), in a range outside Linux's ephemeral ports
// (32768..60999).
inline int unique_port_pair(int index = 0) { return 21800 + 2 * detail::leased("port-pair", index, 0, 499); }

}  // namespace pomnet::test
