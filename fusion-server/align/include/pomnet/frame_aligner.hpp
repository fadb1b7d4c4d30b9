#pragma once
// Groups one frame per expected camera around a common capture time.
//
// A set's capture times must all lie within the tolerance of one common time,
// i.e. span at most twice the tolerance. A frame joins the pending set, not
// yet holding its camera, that keeps that true and whose time (the mean of
// its capture times) is nearest; otherwise it opens a new set. Checking the
// span rather than the distance to the first frame makes the grouping
// independent of the order in which skewed cameras arrive. A set is ready when
//   - every expected camera is in it (complete), or
//   - it can no longer complete: each missing camera has already delivered a
//     frame newer than the set (cameras deliver in capture order), or
//   - the deadline has passed since its first frame arrived, or
//   - more than max_pending sets wait (the oldest goes).
// Ready sets leave in time order, each with the time it became ready (how
// long it then waited is the caller's lag). Frames that cannot be used are
// dropped with a reason: unknown camera, duplicate, late (its set has already
// left), out of order (older than the camera's last frame). Clock skew
// between camera boxes within the tolerance is absorbed because matching is
// by capture time only.
//
// Pure: time is a parameter (arrival time, poll time), nothing sleeps.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "pomnet/clock.hpp"

namespace pomnet::align {

struct AlignerOptions {
  std::vector<std::string> cameras;  // the expected cameras, in output order
  TimeNs tolerance_ns = 20 * kNsPerMs;  // half a frame period at 25 fps
  TimeNs deadline_ns = 100 * kNsPerMs;  // after a set's first arrival
  std::size_t max_pending = 16;
};

enum class Admission { accepted, unknown_camera, duplicate, late, out_of_order };

constexpr std::string_view to_string(Admission a) {
  switch (a) {
    case Admission::accepted: return "accepted";
    case Admission::unknown_camera: return "unknown_camera";
    case Admission::duplicate: return "duplicate";
    case Admission::late: return "late";
    case Admission::out_of_order: return "out_of_order";
  }
  return "?";
}

template <typename Frame>
struct FrameSet {
  TimeNs time_ns = 0;            // mean capture time of the frames in the set
  TimeNs first_arrival_ns = 0;   // when the set's first frame arrived
  TimeNs last_arrival_ns = 0;    // when its latest frame arrived
  TimeNs ready_ns = 0;           // when it became ready (set as it leaves poll)
  TimeNs earliest_capture_ns = 0;  // oldest capture time in the set
  TimeNs latest_capture_ns = 0;    // newest capture time in the set
  std::vector<std::optional<Frame>> frames;  // one slot per expected camera

  // Adds a frame's capture time to the mean (offsets from the first keep the
  // sum far from overflow).
  void add_capture(TimeNs capture_ns) {
    if (count_ == 0) first_capture_ns_ = capture_ns;
    offset_sum_ns_ += capture_ns - first_capture_ns_;
    ++count_;
    time_ns = first_capture_ns_ + offset_sum_ns_ / count_;
    earliest_capture_ns = count_ == 1 ? capture_ns : std::min(earliest_capture_ns, capture_ns);
    latest_capture_ns = count_ == 1 ? capture_ns : std::max(latest_capture_ns, capture_ns);
  }

  std::size_t present() const {
    return static_cast<std::size_t>(
        std::count_if(frames.begin(), frames.end(), [](const auto& f) { return f.has_value(); }));
  }
  bool complete() const { return present() == frames.size(); }

 private:
  TimeNs first_capture_ns_ = 0;
  TimeNs offset_sum_ns_ = 0;
  std::int64_t count_ = 0;
};

template <typename Frame>
class FrameAligner {
 public:
  explicit FrameAligner(AlignerOptions options)
      : options_(std::move(options)),
        last_capture_(options_.cameras.size()),
        last_arrival_(options_.cameras.size(), 0) {}

  const AlignerOptions& options() const { return options_; }

  std::optional<std::size_t> camera_index(std::string_view camera) const {
    for (std::size_t i = 0; i < options_.cameras.size(); ++i)
      if (options_.cameras[i] == camera) return i;
    return std::nullopt;
  }

  Admission offer(std::string_view camera, TimeNs capture_ns, TimeNs arrival_ns, Frame frame) {
    const auto index = camera_index(camera);
    if (!index) return Admission::unknown_camera;
    const auto& last = last_capture_[*index];
    if (last && capture_ns == *last) return Admission::duplicate;
    if (last && capture_ns < *last) return Admission::out_of_order;
    if (last_emitted_ && capture_ns <= *last_emitted_ + options_.tolerance_ns)
      return Admission::late;

    auto set = best_set(*index, capture_ns);
    if (set == pending_.end()) set = open_set(capture_ns, arrival_ns);
    set->frames[*index] = std::move(frame);
    set->add_capture(capture_ns);
    set->last_arrival_ns = std::max(set->last_arrival_ns, arrival_ns);
    last_capture_[*index] = capture_ns;
    last_arrival_[*index] = arrival_ns;
    return Admission::accepted;
  }

  // The sets ready at `now_ns`, oldest first.
  std::vector<FrameSet<Frame>> poll(TimeNs now_ns) {
    std::vector<FrameSet<Frame>> ready;
    while (!pending_.empty()) {
      const auto since = ready_since(pending_.front(), now_ns);
      if (!since) break;
      last_emitted_ = pending_.front().time_ns;
      ready.push_back(std::move(pending_.front()));
      ready.back().ready_ns = *since;
      pending_.pop_front();
    }
    return ready;
  }

  // Everything pending, oldest first (at shutdown: finish the sets in hand).
  std::vector<FrameSet<Frame>> flush() {
    std::vector<FrameSet<Frame>> all(std::make_move_iterator(pending_.begin()),
                                     std::make_move_iterator(pending_.end()));
    for (auto& set : all) set.ready_ns = set.last_arrival_ns;
    if (!all.empty()) last_emitted_ = all.back().time_ns;
    pending_.clear();
    return all;
  }

  // When the oldest pending set's deadline falls, for a caller that waits.
  std::optional<TimeNs> next_deadline() const {
    if (pending_.empty()) return std::nullopt;
    return pending_.front().first_arrival_ns + options_.deadline_ns;
  }

  std::size_t pending() const { return pending_.size(); }

 private:
  using Sets = std::deque<FrameSet<Frame>>;

  typename Sets::iterator best_set(std::size_t camera, TimeNs capture_ns) {
    auto best = pending_.end();
    TimeNs best_gap = 0;
    for (auto it = pending_.begin(); it != pending_.end(); ++it) {
      if (it->frames[camera]) continue;
      const TimeNs lo = std::min(it->earliest_capture_ns, capture_ns);
      const TimeNs hi = std::max(it->latest_capture_ns, capture_ns);
      if (hi - lo > 2 * options_.tolerance_ns) continue;
      const TimeNs gap = capture_ns > it->time_ns ? capture_ns - it->time_ns : it->time_ns - capture_ns;
      if (best == pending_.end() || gap < best_gap) {
        best_gap = gap;
        best = it;
      }
    }
    return best;
  }

  typename Sets::iterator open_set(TimeNs capture_ns, TimeNs arrival_ns) {
    FrameSet<Frame> set;
    set.time_ns = capture_ns;
    set.first_arrival_ns = arrival_ns;
    set.last_arrival_ns = arrival_ns;
    set.frames.resize(options_.cameras.size());
    auto pos = std::upper_bound(pending_.begin(), pending_.end(), capture_ns,
                                [](TimeNs t, const FrameSet<Frame>& s) { return t < s.time_ns; });
    return pending_.insert(pos, std::move(set));
  }

  // When the set became ready, if it is at now_ns: the earliest moment one
  // of the conditions above held (for a set whose missing cameras moved past
  // it, the arrival of their latest frames, no earlier than that moment).
  std::optional<TimeNs> ready_since(const FrameSet<Frame>& set, TimeNs now_ns) const {
    if (set.complete()) return std::min(set.last_arrival_ns, now_ns);
    std::optional<TimeNs> since;
    auto held_from = [&](TimeNs t) { since = std::min(since.value_or(t), std::min(t, now_ns)); };
    const TimeNs deadline = set.first_arrival_ns + options_.deadline_ns;
    if (now_ns >= deadline) held_from(deadline);
    if (pending_.size() > options_.max_pending) held_from(now_ns);
    bool moved_past = true;
    TimeNs moved_at = set.last_arrival_ns;
    for (std::size_t i = 0; i < set.frames.size() && moved_past; ++i) {
      if (set.frames[i]) continue;
      const auto& last = last_capture_[i];
      moved_past = last && *last > set.time_ns + options_.tolerance_ns;
      if (moved_past) moved_at = std::max(moved_at, last_arrival_[i]);
    }
    if (moved_past) held_from(moved_at);
    return since;
  }

  AlignerOptions options_;
  Sets pending_;
  std::vector<std::optional<TimeNs>> last_capture_;  // per camera
  std::vector<TimeNs> last_arrival_;                  // per camera, of its latest frame
  std::optional<TimeNs> last_emitted_;
};

}  // namespace pomnet::align
