#pragma once
// Keeps recent UWB tag readings and answers, for a frame set's time, each
// tag's reading nearest that time within a window; readings outside the
// window (stale, or from too far ahead) are not used. Pure.

#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "pomnet/clock.hpp"

namespace pomnet::align {

struct TagReading {
  std::string tag;
  std::string person;  // may be empty
  TimeNs time_ns = 0;
  double x = 0;
  double y = 0;
  double z = 0;
  double sigma = 0;  // reported standard error, metres
};

class TagWindow {
 public:
  // window_ns: a reading is used for time t only if |reading time - t| <= window.
  // keep_ns: readings older than the newest set time minus this are forgotten.
  explicit TagWindow(TimeNs window_ns, TimeNs keep_ns = 5 * kNsPerSecond);

  void add(TagReading reading);
  // Per tag (in tag order), the reading nearest t within the window.
  std::vector<TagReading> nearest(TimeNs t) const;
  // Forget readings older than t - keep.
  void prune(TimeNs t);

  std::size_t size() const;
  TimeNs window_ns() const { return window_ns_; }

 private:
  TimeNs window_ns_;
  TimeNs keep_ns_;
  std::map<std::string, std::vector<TagReading>> by_tag_;  // each sorted by time
};

}  // namespace pomnet::align
