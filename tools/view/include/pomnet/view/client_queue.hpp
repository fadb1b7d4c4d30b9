#pragma once
// What waits to be sent to one WebSocket client: bounded, newest wins.
//
// The DDS side pushes without ever waiting; the client's sender pops when
// its socket can take more. When a push would exceed a bound, older entries
// go first and each is counted as a drop:
//   - a subscription holds at most per_subscription entries (its oldest goes),
//   - the queue at most max_entries and max_bytes in all (the oldest entry of
//     the same subscription goes first, else the oldest of all),
// so a fast channel (silhouette images) displaces its own backlog before a
// slow one's (detections). One entry larger than max_bytes is still taken,
// alone. Not thread-safe: the owner locks.

#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>

namespace pomnet::view {

struct QueueLimits {
  std::size_t max_entries = 256;
  std::size_t max_bytes = 16u << 20;
  std::size_t per_subscription = 16;
};

struct QueueEntry {
  std::uint32_t subscription = 0;
  std::uint64_t log_time_ns = 0;
  std::shared_ptr<const std::string> payload;  // shared by every client that gets it
  std::size_t bytes() const { return payload ? payload->size() : 0; }
};

class ClientQueue {
 public:
  explicit ClientQueue(QueueLimits limits = {}) : limits_(limits) {}

  // Returns how many older entries were dropped to make room.
  std::size_t push(QueueEntry entry);
  // False when empty.
  bool pop(QueueEntry& out);
  // Drops the entries of a subscription (unsubscribed; not counted).
  void remove_subscription(std::uint32_t subscription);

  std::size_t size() const { return entries_.size(); }
  std::size_t bytes() const { return bytes_; }
  std::uint64_t dropped() const { return dropped_; }
  const QueueLimits& limits() const { return limits_; }

 private:
  void erase_oldest(std::uint32_t subscription_first);

  QueueLimits limits_;
  std::deque<QueueEntry> entries_;
  std::size_t bytes_ = 0;
  std::uint64_t dropped_ = 0;
};

}  // namespace pomnet::view
