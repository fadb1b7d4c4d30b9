#include "pomnet/view/client_queue.hpp"

#include <algorithm>

namespace pomnet::view {

void ClientQueue::erase_oldest(std::uint32_t subscription_first) {
  auto it = std::find_if(entries_.begin(), entries_.end(),
                         [&](const QueueEntry& e) { return e.subscription == subscription_first; });
  if (it == entries_.end()) it = entries_.begin();
  bytes_ -= it->bytes();
  entries_.erase(it);
  ++dropped_;
}

std::size_t ClientQueue::push(QueueEntry entry) {
  const std::uint64_t before = dropped_;
  const std::size_t same = static_cast<std::size_t>(
      std::count_if(entries_.begin(), entries_.end(),
                    [&](const QueueEntry& e) { return e.subscription == entry.subscription; }));
  if (limits_.per_subscription > 0 && same >= limits_.per_subscription)
    erase_oldest(entry.subscription);
  while (!entries_.empty() &&
         (entries_.size() + 1 > limits_.max_entries || bytes_ + entry.bytes() > limits_.max_bytes))
    erase_oldest(entry.subscription);
  bytes_ += entry.bytes();
  entries_.push_back(std::move(entry));
  return static_cast<std::size_t>(dropped_ - before);
}

bool ClientQueue::pop(QueueEntry& out) {
  if (entries_.empty()) return false;
  out = std::move(entries_.front());
  entries_.pop_front();
  bytes_ -= out.bytes();
  return true;
}

void ClientQueue::remove_subscription(std::uint32_t subscription) {
  for (auto it = entries_.begin(); it != entries_.end();) {
    if (it->subscription == subscription) {
      bytes_ -= it->bytes();
      it = entries_.erase(it);
    } else {
      ++it;
    }
  }
}

}  // namespace pomnet::view
