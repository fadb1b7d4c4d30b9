#include "pomnet/metrics/tracking.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

#include "pomnet/metrics/hungarian.hpp"

namespace pomnet::metrics {
namespace {

double dist(const Point2& a, const Point2& b) { return std::hypot(a.x - b.x, a.y - b.y); }

struct Hyp {
  int track = 0;  // index into the track names
  const TrackPoint* row = nullptr;
};

// One radius's running state over the frames.
class MotAccumulator {
 public:
  MotAccumulator(double radius, std::size_t people, std::size_t tracks)
      : radius_(radius), tracks_(tracks), prev_(people, -1), last_(people, -1), person_(people) {
    score_.radius_m = radius;
  }

  void frame(const std::vector<int>& people, const std::vector<const TruthPoint*>& truth,
             const std::vector<Hyp>& hyps) {
    const std::size_t n = people.size(), m = hyps.size();
    std::vector<int> match_o(n, -1), match_h(m, -1);
    // Keep the previous frame's correspondences that are still within r.
    for (std::size_t i = 0; i < n; ++i) {
      const int t = prev_[people[i]];
      if (t < 0) continue;
      for (std::size_t j = 0; j < m; ++j) {
        if (hyps[j].track == t && match_h[j] < 0 &&
            dist(truth[i]->pos, hyps[j].row->pos) <= radius_) {
          match_o[i] = static_cast<int>(j);
          match_h[j] = static_cast<int>(i);
          break;
        }
      }
    }
    // Match the rest: most pairs within r, then least total distance.
    std::vector<std::size_t> rows, cols;
    for (std::size_t i = 0; i < n; ++i) {
      if (match_o[i] < 0) rows.push_back(i);
    }
    for (std::size_t j = 0; j < m; ++j) {
      if (match_h[j] < 0) cols.push_back(j);
    }
    if (!rows.empty() && !cols.empty()) {
      const double big =
          radius_ * static_cast<double>(std::min(rows.size(), cols.size()) + 1) + 1.0;
      CostMatrix c;
      c.rows = static_cast<int>(rows.size());
      c.cols = static_cast<int>(cols.size());
      c.cost.resize(rows.size() * cols.size());
      for (std::size_t a = 0; a < rows.size(); ++a) {
        for (std::size_t b = 0; b < cols.size(); ++b) {
          const double d = dist(truth[rows[a]]->pos, hyps[cols[b]].row->pos);
          c.cost[a * cols.size() + b] = d > radius_ ? big : d;
        }
      }
      auto assignment = hungarian(c);
      if (assignment.ok()) {
        for (std::size_t a = 0; a < rows.size(); ++a) {
          const int b = assignment->row_to_col[a];
          if (b < 0 || c.at(static_cast<int>(a), b) > radius_) continue;
          const std::size_t i = rows[a], j = cols[b];
          match_o[i] = static_cast<int>(j);
          match_h[j] = static_cast<int>(i);
          const int last = last_[people[i]];
          if (last >= 0 && last != hyps[j].track) ++score_.id_switches;
        }
      }
    }
    // Counts.
    std::fill(prev_.begin(), prev_.end(), -1);
    for (std::size_t i = 0; i < n; ++i) {
      PersonState& ps = person_[people[i]];
      ++ps.present;
      if (match_o[i] < 0) {
        ++score_.fn;
        if (ps.ever_matched) ps.in_gap = true;
        continue;
      }
      const Hyp& h = hyps[match_o[i]];
      ++score_.tp;
      score_.distance_sum += dist(truth[i]->pos, h.row->pos);
      prev_[people[i]] = h.track;
      last_[people[i]] = h.track;
      ++ps.matched;
      if (ps.in_gap) ++score_.fragmentations;
      ps.in_gap = false;
      ps.ever_matched = true;
      if (!h.row->tag.empty()) {
        ++score_.tag_bound;
        if (h.row->tag == truth[i]->tag) ++score_.tag_correct;
      }
    }
    score_.fp +=
        static_cast<long>(m) - static_cast<long>(std::count_if(match_h.begin(), match_h.end(),
                                                               [](int i) { return i >= 0; }));
    // ID measures: every pair within r in this frame.
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = 0; j < m; ++j) {
        if (dist(truth[i]->pos, hyps[j].row->pos) <= radius_) {
          ++overlap_[static_cast<long long>(people[i]) * static_cast<long long>(tracks_) +
                     hyps[j].track];
        }
      }
    }
  }

  MotScore finish(long truth_points, long track_points) {
    MotScore s = score_;
    const double gt = static_cast<double>(truth_points);
    s.mota = gt > 0 ? 1.0 - static_cast<double>(s.fn + s.fp + s.id_switches) / gt : 0.0;
    s.motp_m = s.tp > 0 ? s.distance_sum / static_cast<double>(s.tp) : 0.0;
    for (const auto& ps : person_) {
      if (ps.present == 0) continue;
      const double ratio = static_cast<double>(ps.matched) / static_cast<double>(ps.present);
      if (ratio >= 0.8) {
        ++s.mostly_tracked;
      } else if (ratio < 0.2) {
        ++s.mostly_lost;
      } else {
        ++s.partially_tracked;
      }
    }
    // Global trajectory matching: persons x tracks that overlap at all.
    std::map<int, int> row_of, col_of;
    for (const auto& [key, count] : overlap_) {
      row_of.try_emplace(static_cast<int>(key / static_cast<long long>(tracks_)), 0);
      col_of.try_emplace(static_cast<int>(key % static_cast<long long>(tracks_)), 0);
    }
    int k = 0;
    for (auto& [p, r] : row_of) r = k++;
    k = 0;
    for (auto& [t, c] : col_of) c = k++;
    if (!row_of.empty()) {
      CostMatrix c;
      c.rows = static_cast<int>(row_of.size());
      c.cols = static_cast<int>(col_of.size());
      c.cost.assign(row_of.size() * col_of.size(), 0.0);
      for (const auto& [key, count] : overlap_) {
        const int r = row_of[static_cast<int>(key / static_cast<long long>(tracks_))];
        const int col = col_of[static_cast<int>(key % static_cast<long long>(tracks_))];
        c.cost[static_cast<std::size_t>(r) * c.cols + col] = -static_cast<double>(count);
      }
      auto a = hungarian(c);
      if (a.ok()) {
        for (int r = 0; r < c.rows; ++r) {
          if (a->row_to_col[r] >= 0) s.idtp += static_cast<long>(-c.at(r, a->row_to_col[r]));
        }
      }
    }
    s.idfn = truth_points - s.idtp;
    s.idfp = track_points - s.idtp;
    s.idp =
        track_points > 0 ? static_cast<double>(s.idtp) / static_cast<double>(track_points) : 0.0;
    s.idr = truth_points > 0 ? static_cast<double>(s.idtp) / gt : 0.0;
    s.idf1 = truth_points + track_points > 0 ? 2.0 * static_cast<double>(s.idtp) /
                                                   static_cast<double>(truth_points + track_points)
                                             : 0.0;
    s.tag_accuracy = s.tag_bound > 0
                         ? static_cast<double>(s.tag_correct) / static_cast<double>(s.tag_bound)
                         : 0.0;
    s.tag_coverage = s.tp > 0 ? static_cast<double>(s.tag_bound) / static_cast<double>(s.tp) : 0.0;
    return s;
  }

 private:
  struct PersonState {
    long present = 0;
    long matched = 0;
    bool ever_matched = false;
    bool in_gap = false;
  };
  double radius_;
  std::size_t tracks_;
  std::vector<int> prev_;  // person -> track matched in the previous frame, -1
  std::vector<int> last_;  // person -> track last matched, -1
  std::vector<PersonState> person_;
  std::unordered_map<long long, long> overlap_;  // person * tracks + track -> frames within r
  MotScore score_;
};

bool scored(const TrackPoint& t, const TrackEvalOptions& o) {
  switch (t.state) {
    case TrackPointState::Confirmed:
      return true;
    case TrackPointState::Lost:
      return o.include_lost;
    case TrackPointState::Tentative:
      return o.include_tentative;
  }
  return false;
}

}  // namespace

Result<TrackEvaluation> evaluate_tracks(const GroundTruth& truth,
                                        const std::vector<TrackPoint>& tracks,
                                        const TrackEvalOptions& options) {
  for (double r : options.radii_m) {
    if (!(r > 0) || !std::isfinite(r)) return Status::error("evaluate_tracks: radius must be > 0");
  }
  TrackEvaluation ev;
  std::map<std::string, int> person_index, track_index;
  for (const auto& f : truth.frames) {
    for (const auto& p : f.points)
      person_index.try_emplace(p.person, static_cast<int>(person_index.size()));
  }
  // Rows by frame; only frames of the truth and scored states.
  std::map<std::int64_t, std::vector<const TrackPoint*>> by_frame;
  for (const auto& f : truth.frames) by_frame[f.frame];
  for (const auto& t : tracks) {
    auto it = by_frame.find(t.frame);
    if (it == by_frame.end() || !scored(t, options)) {
      ++ev.ignored_points;
      continue;
    }
    track_index.try_emplace(t.track, static_cast<int>(track_index.size()));
    it->second.push_back(&t);
  }
  ev.people = static_cast<long>(person_index.size());
  ev.tracks = static_cast<long>(track_index.size());
  std::vector<MotAccumulator> acc;
  for (double r : options.radii_m)
    acc.emplace_back(r, person_index.size(), std::max<std::size_t>(track_index.size(), 1));
  std::vector<int> people;
  std::vector<const TruthPoint*> points;
  std::vector<Hyp> hyps;
  for (const auto& f : truth.frames) {
    ++ev.frames;
    people.clear();
    points.clear();
    hyps.clear();
    for (const auto& p : f.points) {
      people.push_back(person_index[p.person]);
      points.push_back(&p);
    }
    for (const TrackPoint* t : by_frame[f.frame]) hyps.push_back(Hyp{track_index[t->track], t});
    ev.truth_points += static_cast<long>(points.size());
    ev.track_points += static_cast<long>(hyps.size());
    for (auto& a : acc) a.frame(people, points, hyps);
  }
  for (auto& a : acc) ev.scores.push_back(a.finish(ev.truth_points, ev.track_points));
  return ev;
}

}  // namespace pomnet::metrics
