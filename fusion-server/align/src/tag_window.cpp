#include "pomnet/tag_window.hpp"

#include <algorithm>
#include <utility>

namespace pomnet::align {

TagWindow::TagWindow(TimeNs window_ns, TimeNs keep_ns) : window_ns_(window_ns), keep_ns_(keep_ns) {}

void TagWindow::add(TagReading reading) {
  auto& list = by_tag_[reading.tag];
  const auto pos = std::upper_bound(list.begin(), list.end(), reading.time_ns,
                                    [](TimeNs t, const TagReading& r) { return t < r.time_ns; });
  list.insert(pos, std::move(reading));
}

std::vector<TagReading> TagWindow::nearest(TimeNs t) const {
  std::vector<TagReading> out;
  for (const auto& [tag, list] : by_tag_) {
    const TagReading* best = nullptr;
    TimeNs best_gap = window_ns_ + 1;
    // The nearest is one of the two readings around t.
    auto after = std::lower_bound(list.begin(), list.end(), t,
                                  [](const TagReading& r, TimeNs v) { return r.time_ns < v; });
    for (auto it : {after, after == list.begin() ? list.end() : std::prev(after)}) {
      if (it == list.end()) continue;
      const TimeNs gap = it->time_ns > t ? it->time_ns - t : t - it->time_ns;
      if (gap < best_gap) {
        best_gap = gap;
        best = &*it;
      }
    }
    if (best) out.push_back(*best);
  }
  return out;
}

void TagWindow::prune(TimeNs t) {
  for (auto it = by_tag_.begin(); it != by_tag_.end();) {
    auto& list = it->second;
    const auto keep_from = std::lower_bound(
        list.begin(), list.end(), t - keep_ns_,
        [](const TagReading& r, TimeNs v) { return r.time_ns < v; });
    list.erase(list.begin(), keep_from);
    it = list.empty() ? by_tag_.erase(it) : std::next(it);
  }
}

std::size_t TagWindow::size() const {
  std::size_t n = 0;
  for (const auto& [tag, list] : by_tag_) n += list.size();
  return n;
}

}  // namespace pomnet::align
