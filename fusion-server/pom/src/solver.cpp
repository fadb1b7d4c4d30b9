#include "pomnet/pom/solver.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>

#include "kernels.hpp"

namespace pomnet::pom {

const char* solver_kind_name(SolverKind kind) { return kind == SolverKind::naive ? "naive" : "fast"; }

Result<SolverKind> parse_solver_kind(std::string_view name) {
  if (name == "naive") return SolverKind::naive;
  if (name == "fast") return SolverKind::fast;
  return Status::error("unknown solver '" + std::string(name) + "' (naive or fast)");
}

// ---------------------------------------------------------------------------
// Kernel targets.

namespace {

// Every target but automatic, in the order automatic prefers them.
constexpr KernelTarget kPreference[] = {KernelTarget::avx512, KernelTarget::avx2, KernelTarget::sve,
                                        KernelTarget::neon, KernelTarget::scalar};

// The kernels of `target` (not automatic) on this CPU, or nullptr;
// `compiled`: whether the build has them.
const detail::Kernels* find_kernels(KernelTarget target, bool& compiled) {
  compiled = true;
  if (target == KernelTarget::scalar) return &detail::scalar_kernels();
  if (target == KernelTarget::avx512) return detail::avx512_kernels(compiled);
  return detail::vector_kernels(target, compiled);
}

// The same, or why not.
Result<const detail::Kernels*> kernels_of(KernelTarget target) {
  bool compiled = false;
  if (const detail::Kernels* k = find_kernels(target, compiled)) return k;
  return Status::error(std::string("pom solver: kernels ") + kernel_target_name(target) + ": " +
                       (compiled ? "this CPU lacks the instructions" : "not built for this architecture") +
                       " (this CPU runs: auto, " + available_kernel_target_names() + ")");
}

}  // namespace

const char* kernel_target_name(KernelTarget target) {
  switch (target) {
    case KernelTarget::automatic: return "auto";
    case KernelTarget::scalar: return "scalar";
    case KernelTarget::avx2: return "avx2";
    case KernelTarget::avx512: return "avx512";
    case KernelTarget::neon: return "neon";
    case KernelTarget::sve: return "sve";
  }
  return "?";
}

Result<KernelTarget> parse_kernel_target(std::string_view name) {
  if (name == "auto") return KernelTarget::automatic;
  for (KernelTarget t : kPreference) {
    if (name == kernel_target_name(t)) return t;
  }
  return Status::error("unknown kernels '" + std::string(name) +
                       "' (auto, avx512, avx2, sve, neon or scalar; this CPU runs: auto, " +
                       available_kernel_target_names() + ")");
}

std::vector<KernelTarget> available_kernel_targets() {
  std::vector<KernelTarget> out;
  for (KernelTarget t : kPreference) {
    bool compiled = false;
    if (find_kernels(t, compiled)) out.push_back(t);
  }
  return out;
}

KernelTarget best_kernel_target() { return available_kernel_targets().front(); }

KernelTarget kernel_target_for(const SolverOptions& options) {
  if (options.kind == SolverKind::naive || !options.allow_simd) return KernelTarget::scalar;
  return options.kernels == KernelTarget::automatic ? best_kernel_target() : options.kernels;
}

std::string available_kernel_target_names() {
  std::string out;
  for (KernelTarget t : available_kernel_targets()) {
    if (!out.empty()) out += ", ";
    out += kernel_target_name(t);
  }
  return out;
}

// ---------------------------------------------------------------------------
// A small pool: run(n, fn) calls fn(i) for i in [0, n) on the caller and the
// workers, and returns when every call is done. Nothing allocated per run.
class Solver::Pool {
 public:
  explicit Pool(int threads) {
    for (int i = 1; i < threads; ++i) workers_.emplace_back([this] { loop(); });
  }
  ~Pool() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    for (auto& t : workers_) t.join();
  }
  Pool(const Pool&) = delete;
  Pool& operator=(const Pool&) = delete;

  template <typename F>
  void run(int n, F& f) {
    if (workers_.empty() || n <= 1) {
      for (int i = 0; i < n; ++i) f(i);
      return;
    }
    {
      std::lock_guard lock(mutex_);
      ctx_ = &f;
      call_ = [](void* ctx, int i) { (*static_cast<F*>(ctx))(i); };
      n_ = n;
      next_.store(0);
      finished_ = 0;
      ++generation_;
    }
    wake_.notify_all();
    work();
    std::unique_lock lock(mutex_);
    done_.wait(lock, [&] { return finished_ == static_cast<int>(workers_.size()); });
  }

 private:
  void work() {
    for (int i = next_.fetch_add(1); i < n_; i = next_.fetch_add(1)) call_(ctx_, i);
  }
  void loop() {
    unsigned long seen = 0;
    while (true) {
      {
        std::unique_lock lock(mutex_);
        wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
        if (stop_) return;
        seen = generation_;
      }
      work();
      {
        std::lock_guard lock(mutex_);
        ++finished_;
      }
      done_.notify_one();
    }
  }

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable done_;
  bool stop_ = false;
  unsigned long generation_ = 0;
  int finished_ = 0;
  void* ctx_ = nullptr;
  void (*call_)(void*, int) = nullptr;
  int n_ = 0;
  std::atomic<int> next_{0};
};

namespace {

// One cell's log ratio log phi(D1/A1) - log phi(D0/A0) in camera c (POM-MATH
// step 3); A, D the whole-image terms, I, J the rectangle sums of N and N*B.
inline double cell_log_ratio(double A, double D, double I, double J, double a, double inv_2s2) {
  const double lambda = 1 - 1 / a;
  const double a1 = A + I;
  const double d1 = D + I - 2 * J;
  const double a0 = A + lambda * I;
  const double d0 = D + lambda * (I - 2 * J);
  const double x1 = d1 / a1;
  const double x0 = d0 / a0;
  return (x0 * x0 - x1 * x1) * inv_2s2;
}

// --------------------------------------------------------------------------
// naive: the original program's computation, literally.
class NaiveSolver final : public Solver {
 public:
  NaiveSolver(Geometry g, Params p, SolverOptions o) : Solver(std::move(g), p, o) {
    cams_.resize(static_cast<std::size_t>(geometry_.nb_cameras()));
    for (int i = 0; i < geometry_.nb_cameras(); ++i) {
      Camera& c = cams_[static_cast<std::size_t>(i)];
      c.w = geometry_.width(i);
      c.h = geometry_.height(i);
      c.valid = geometry_.valid(i);
      const std::size_t wh = static_cast<std::size_t>(c.w) * c.h;
      const std::size_t ii = static_cast<std::size_t>(c.w + 1) * (c.h + 1);
      c.neg.resize(wh);
      c.ii_neg.resize(ii);
      c.ii_neg_view.resize(ii);
      c.valid_pixels = static_cast<double>(wh);
      if (c.valid) c.valid_pixels = static_cast<double>(std::count(c.valid, c.valid + wh, std::uint8_t{1}));
    }
  }

 private:
  struct Camera {
    int w = 0, h = 0;
    const std::uint8_t* valid = nullptr;  // nullptr: every pixel
    double valid_pixels = 0;
    std::vector<double> neg, ii_neg, ii_neg_view;
    std::vector<double> view;
    double ones = 0;
  };

  void begin_frame(int camera, const float* values) override {
    Camera& cam = cams_[static_cast<std::size_t>(camera)];
    const std::size_t wh = static_cast<std::size_t>(cam.w) * cam.h;
    cam.view.assign(values, values + wh);
    double ones = 0;
    for (std::size_t i = 0; i < wh; ++i) ones += cam.view[i];
    cam.ones = ones;
  }

  void camera_log_ratio(int camera, std::span<const double> absence, std::span<double> ratio) override {
    Camera& cam = cams_[static_cast<std::size_t>(camera)];
    const double* view = cam.view.data();
    const auto& rects = geometry_.rectangles[static_cast<std::size_t>(camera)];
    const int w = cam.w;
    const int h = cam.h;
    // Step 1: N = prod of a_k over the rectangles of the cells not ignored.
    std::fill(cam.neg.begin(), cam.neg.end(), 1.0);
    for (int k = 0; k < geometry_.nb_cells; ++k) {
      const PomRect& r = rects[static_cast<std::size_t>(k)];
      const double a = absence[static_cast<std::size_t>(k)];
      if (!r.visible() || !(a <= params_.proba_ignored)) continue;
      for (int y = r.ymin; y <= r.ymax; ++y) {
        double* row = cam.neg.data() + static_cast<std::size_t>(y) * w;
        for (int x = r.xmin; x <= r.xmax; ++x) row[x] *= a;
      }
    }
    // Invalid pixels count in no sum: N there is 0 (B is 0 there already).
    if (cam.valid) {
      for (std::size_t i = 0; i < cam.neg.size(); ++i) cam.neg[i] *= cam.valid[i];
    }
    // Integral images of N and N*B; S = sum N, sum N*B.
    const int w1 = w + 1;
    double* ii = cam.ii_neg.data();
    double* iiv = cam.ii_neg_view.data();
    std::fill(ii, ii + w1, 0.0);
    std::fill(iiv, iiv + w1, 0.0);
    double s = 0, snb = 0;
    for (int y = 0; y < h; ++y) {
      const double* row = cam.neg.data() + static_cast<std::size_t>(y) * w;
      const double* b = view + static_cast<std::size_t>(y) * w;
      double* cur = ii + static_cast<std::size_t>(y + 1) * w1;
      double* curv = iiv + static_cast<std::size_t>(y + 1) * w1;
      const double* up = cur - w1;
      const double* upv = curv - w1;
      double line = 0, linev = 0;
      cur[0] = 0;
      curv[0] = 0;
      for (int x = 0; x < w; ++x) {
        line += row[x];
        linev += row[x] * b[x];
        cur[x + 1] = up[x + 1] + line;
        curv[x + 1] = upv[x + 1] + linev;
      }
      s += line;
      snb += linev;
    }
    // Step 2.
    const double area = cam.valid_pixels * (1 + params_.unexplained) - s;
    const double diff = area + (2 * snb - cam.ones);
    const double inv_2s2 = 1 / (2 * params_.sigma2);
    auto box = [&](const double* img, const PomRect& r) {
      const std::size_t y0 = static_cast<std::size_t>(r.ymin) * w1;
      const std::size_t y1 = static_cast<std::size_t>(r.ymax + 1) * w1;
      return img[y1 + r.xmax + 1] - img[y1 + r.xmin] - img[y0 + r.xmax + 1] + img[y0 + r.xmin];
    };
    // Step 3.
    for (int k = 0; k < geometry_.nb_cells; ++k) {
      const PomRect& r = rects[static_cast<std::size_t>(k)];
      if (!r.visible()) continue;
      ratio[static_cast<std::size_t>(k)] = cell_log_ratio(area, diff, box(ii, r), box(iiv, r),
                                                          absence[static_cast<std::size_t>(k)], inv_2s2);
    }
  }

  std::vector<Camera> cams_;
};

// --------------------------------------------------------------------------
// fast: one sweep per camera-iteration over the rows where rectangles open or
// close, touching only the columns of those rectangles (see kernels.hpp).
//
// At such a row y, for the union of the event rectangles' columns (runs of
// adjacent columns, computed once from the geometry):
//   1. the column prefixes P_y (of N) and Q_y (of N * B) are formed and summed
//      along x, so each rectangle reads its I and J in O(1): a closing one
//      adds P_y and Q_y over its columns, an opening one subtracts them;
//   2. the rectangles' a_k enter (opening) or leave (closing) N: each segment
//      of the row between two rectangle edges multiplies n by one factor,
//      its change of N (one per segment, not per column: a running product
//      of the row's a_k and 1 / a_k, or where N could underflow the exp of
//      a running sum of their logs), and the prefix bases are brought up to
//      date.
// After the last row, S and sum N * B are the column prefixes at y = H.
// Cost per camera-iteration: O(sum over event rows of the union width +
// rectangles + W), no per-pixel work and nothing allocated.
class FastSolver final : public Solver {
 public:
  FastSolver(Geometry g, Params p, SolverOptions o, KernelTarget target, const detail::Kernels* kernels)
      : Solver(std::move(g), p, o), kernels_(kernels) {
    kernel_target_ = target;
    const auto g_cells = static_cast<std::size_t>(geometry_.nb_cells);
    const int g_cells_int = geometry_.nb_cells;
    signed_log_a_.resize(2 * g_cells);
    signed_factor_.resize(2 * g_cells);
    lambda_.resize(g_cells);
    cams_.resize(static_cast<std::size_t>(geometry_.nb_cameras()));
    for (int c = 0; c < geometry_.nb_cameras(); ++c) {
      Camera& cam = cams_[static_cast<std::size_t>(c)];
      const int w = cam.w = geometry_.width(c);
      const int h = cam.h = geometry_.height(c);
      // Columns are padded so vector kernels may read a little past W + 1.
      const auto cols = static_cast<std::size_t>(w) + 16;
      std::vector<std::vector<Event>> by_row(static_cast<std::size_t>(h) + 1);
      std::vector<int> cover(static_cast<std::size_t>(w) + 1);
      const auto& rects = geometry_.rectangles[static_cast<std::size_t>(c)];
      std::vector<Event> events;  // by row
      std::vector<Break> breaks;  // by row, sorted by column
      std::vector<Seg> segs;      // by row
      std::vector<int> break_seg;  // per break: see BreakRef (-1: the spare)
      for (int k = 0; k < geometry_.nb_cells; ++k) {
        const PomRect& r = rects[static_cast<std::size_t>(k)];
        if (!r.visible()) continue;
        cam.cells.push_back(k);
        by_row[static_cast<std::size_t>(r.ymin)].push_back(Event{k, r.xmin, r.xmax + 1, -1});
        by_row[static_cast<std::size_t>(r.ymax) + 1].push_back(Event{k, r.xmin, r.xmax + 1, +1});
      }
      // Slack before the first run, so that cb + run.cb - x0 lies in the
      // buffer (detail::SweepRun).
      int cb_size = w + 8;
      for (int y = 0; y <= h; ++y) {
        const auto& ev = by_row[static_cast<std::size_t>(y)];
        if (ev.empty()) continue;
        detail::SweepRow row{};
        row.y = y;
        row.read0 = static_cast<int>(events.size());  // one read per event
        events.insert(events.end(), ev.begin(), ev.end());
        row.read1 = static_cast<int>(events.size());
        // The union of the event rectangles' columns, as maximal runs.
        std::fill(cover.begin(), cover.end(), 0);
        for (const Event& e : ev) {
          ++cover[static_cast<std::size_t>(e.x0)];
          --cover[static_cast<std::size_t>(e.x1)];
        }
        row.run0 = static_cast<int>(cam.runs.size());
        int depth = 0;
        for (int x = 0; x < w; ++x) {
          const int before = depth;
          depth += cover[static_cast<std::size_t>(x)];
          if (before == 0 && depth > 0) cam.runs.push_back(detail::SweepRun{x, w, 0, 0, 0, 0});
          if (before > 0 && depth == 0) cam.runs.back().x1 = x;
        }
        row.run1 = static_cast<int>(cam.runs.size());
        // One read per event, run by run (an event's columns lie in one run).
        for (int i = row.run0; i < row.run1; ++i) {
          detail::SweepRun& run = cam.runs[static_cast<std::size_t>(i)];
          run.read0 = static_cast<int>(cam.reads.size());
          for (const Event& e : ev) {
            if (e.x0 >= run.x0 && e.x1 <= run.x1) {
              cam.reads.push_back(detail::SumRead{e.sign > 0 ? e.k : g_cells_int + e.k, e.x0, e.x1});
            }
          }
          run.read1 = static_cast<int>(cam.reads.size());
        }
        // Where the row changes log N: each event's log enters at one end of its
        // columns and leaves at the other; between two consecutive distinct
        // break columns the change is one constant (a segment).
        const auto b0 = breaks.size();
        for (int i = row.read0; i < row.read1; ++i) {
          const Event& e = events[static_cast<std::size_t>(i)];
          // Opening: +log a on [x0, x1); closing: -log a.
          breaks.push_back(Break{e.x0, e.k, e.sign < 0});
          breaks.push_back(Break{e.x1, e.k, e.sign > 0});
        }
        std::stable_sort(breaks.begin() + static_cast<std::ptrdiff_t>(b0), breaks.end(),
                         [](const Break& a, const Break& b) { return a.x < b.x; });
        const auto row_seg0 = segs.size();
        for (auto b = b0; b < breaks.size();) {
          const int x = breaks[b].x;
          while (b < breaks.size() && breaks[b].x == x) ++b;
          if (b < breaks.size()) segs.push_back(Seg{x, breaks[b].x});
          // The running fold after the breaks at x is the change of N of
          // the segment starting at x (at the row's last column there is
          // none: they write the spare slot, set below).
          break_seg.resize(b, b < breaks.size() ? static_cast<int>(segs.size()) - 1 : -1);
        }
        for (int i = row.run0; i < row.run1; ++i) {
          detail::SweepRun& run = cam.runs[static_cast<std::size_t>(i)];
          cb_size += ((run.x0 - cb_size) % 8 + 8) % 8;  // cb[x - x0] aligned as the columns are
          run.cb = cb_size;
          cb_size += run.x1 - run.x0;
          // Each vector step's segments (a run lies inside its row's
          // segments, and 8 columns span at most 8 of them).
          run.step0 = static_cast<int>(cam.step_base.size());
          auto sg = row_seg0;
          for (int xa = run.x0 & ~7; xa < run.x1; xa += 8) {
            std::array<int, 8> lane_seg{};
            for (int lane = 0; lane < 8; ++lane) {
              const int x = std::clamp(xa + lane, run.x0, run.x1 - 1);
              while (segs[sg].x1 <= x) ++sg;
              lane_seg[static_cast<std::size_t>(lane)] = static_cast<int>(sg);
            }
            const int step_base = lane_seg[0] & ~7;
            std::uint64_t lanes = 0;
            for (int lane = 0; lane < 8; ++lane) {
              lanes |= static_cast<std::uint64_t>(lane_seg[static_cast<std::size_t>(lane)] - step_base) << (8 * lane);
            }
            std::uint8_t lane_breaks = 0;
            for (int lane = 1; lane < 8; ++lane) {
              if (lane_seg[static_cast<std::size_t>(lane)] != lane_seg[static_cast<std::size_t>(lane) - 1]) {
                lane_breaks = static_cast<std::uint8_t>(lane_breaks | (1u << lane));
              }
            }
            cam.step_base.push_back(step_base);
            cam.step_lanes.push_back(lanes);
            cam.step_breaks.push_back(lane_breaks);
          }
        }
        cam.rows.push_back(row);
      }
      cam.cb.assign(static_cast<std::size_t>(cb_size) + 16, 0.0);
      cam.cb_last.assign(cols, 0.0);
      cam.colsum.assign(cols, 0.0);
      cam.valid_pixels = static_cast<double>(w) * h;
      if (const std::uint8_t* valid = geometry_.valid(c)) {
        // The column prefixes of the valid mask, laid out as cb: the sweep's
        // prefixes of N count valid pixels only.
        cam.cm.assign(static_cast<std::size_t>(cb_size) + 16, 0.0);
        cam.cm_last.assign(cols, 0.0);
        column_prefixes(cam, valid, cam.cm.data(), cam.cm_last.data(), cam.valid_pixels);
      }
      for (auto* v : {&cam.n, &cam.base, &cam.basenb}) v->assign(cols, 0.0);
      // The prefixes are written at x + 1.
      cam.ip.assign(cols + 16, 0.0, 1);
      cam.iq.assign(cols + 16, 0.0, 1);
      // What the iterations read of the breaks and segments.
      cam.segments = static_cast<int>(segs.size());
      // kChains parts of whole rows, about equal in breaks.
      auto& parts = cam.break_parts;
      parts.assign(kChains + 1, static_cast<int>(breaks.size()));
      parts[0] = 0;
      for (std::size_t part = 1; part < kChains; ++part) {
        const auto goal = static_cast<int>(breaks.size() * part / kChains);
        parts[part] = parts[part - 1];
        for (const detail::SweepRow& row : cam.rows) {
          if (2 * row.read0 <= goal) parts[part] = std::max(parts[part], 2 * row.read0);
        }
      }
      cam.break_parts_common = static_cast<int>(breaks.size());
      for (std::size_t part = 0; part < kChains; ++part) {
        cam.break_parts_common = std::min(cam.break_parts_common, parts[part + 1] - parts[part]);
      }
      for (std::size_t b = 0; b < breaks.size(); ++b) {
        const int seg = break_seg[b] >= 0 ? break_seg[b] : static_cast<int>(segs.size());  // or the spare
        cam.breaks.push_back(BreakRef{breaks[b].adds ? breaks[b].k : g_cells_int + breaks[b].k, seg});
      }
      cam.seg_factor.assign(segs.size() + 16, 0.0);  // a step reads 16 from its base (and one spare)
      // For the exact N where products of factors underflow: the
      // rectangles covering each column.
      cam.column_start.assign(static_cast<std::size_t>(w) + 1, 0);
      for (int k : cam.cells) {
        const PomRect& r = rects[static_cast<std::size_t>(k)];
        for (int x = r.xmin; x <= r.xmax; ++x) ++cam.column_start[static_cast<std::size_t>(x) + 1];
      }
      for (int x = 0; x < w; ++x) cam.column_start[static_cast<std::size_t>(x) + 1] += cam.column_start[static_cast<std::size_t>(x)];
      cam.column_rects.resize(static_cast<std::size_t>(cam.column_start.back()));
      std::vector<int> fill(cam.column_start.begin(), cam.column_start.end() - 1);
      for (int k : cam.cells) {
        const PomRect& r = rects[static_cast<std::size_t>(k)];
        for (int x = r.xmin; x <= r.xmax; ++x) {
          cam.column_rects[static_cast<std::size_t>(fill[static_cast<std::size_t>(x)]++)] = ColumnRect{r.ymin, r.ymax, k};
        }
      }
      // The cells not visible here keep 0, 0.
      cam.sum_n.assign(2 * g_cells, 0.0);
      cam.sum_nb.assign(2 * g_cells, 0.0);
    }
  }

 private:
  static constexpr int kChains = 4;
  struct Event {
    int k;       // cell
    int x0, x1;  // columns [xmin, xmax + 1)
    int sign;    // -1 opening (ymin == y), +1 closing (ymax + 1 == y)
  };
  struct Break {
    int x;      // column where ...
    int k;      // ... cell k's log a ...
    bool adds;  // ... is added (or taken out) from there on
  };
  // Columns [x0, x1) between two break columns of a row, where log N
  // changes by one constant.
  struct Seg {
    int x0, x1;
  };
  // What the iterations read of a break: its entry in signed_log_a_ and
  // signed_factor_ (k where a_k enters N, nb_cells + k where it leaves), and
  // the segment whose change of N is its row's running fold of breaks once
  // the break's column is passed (segments.size() for a row's last column:
  // a spare).
  struct BreakRef {
    int value;
    int seg;
  };
  struct ColumnRect {
    int ymin, ymax;  // rows, inclusive
    int k;           // cell
  };
  struct Camera {
    int w = 0, h = 0;           // its view size
    std::vector<int> cells;     // visible cells
    std::vector<detail::SumRead> reads;  // per event, by row
    std::vector<detail::SweepRun> runs;  // by row
    std::vector<detail::SweepRow> rows;  // rows with events, in order
    std::vector<BreakRef> breaks;  // by row, by column
    int segments = 0;
    std::vector<int> break_parts;  // the breaks' kChains parts, and their ...
    int break_parts_common = 0;    // ... shortest length
    std::vector<int> step_base;               // per vector step of the runs: see detail::SweepPlan
    std::vector<std::uint64_t> step_lanes;
    std::vector<std::uint8_t> step_breaks;
    detail::ColumnBuffer seg_factor;          // per iteration: each segment's change of log N, then its exp
    std::vector<int> column_start;            // column x's rectangles: column_rects[column_start[x] ...
    std::vector<ColumnRect> column_rects;     // ... column_start[x + 1])
    detail::ColumnBuffer cb;    // per frame: column prefixes of the view over each run
    std::vector<double> cb_last;  // per frame: column sums of the whole view (CB_H)
    detail::ColumnBuffer cm;      // column prefixes of the valid mask, as cb (unset: every pixel valid)
    std::vector<double> cm_last;  // column sums of the valid mask
    double valid_pixels = 0;
    std::vector<double> colsum;   // scratch
    double ones = 0;              // per frame: sum of the view
    detail::ColumnBuffer n, base, basenb, ip, iq;  // sweep state, per column
    // Per cell k, the sums of P and Q over its columns at its closing row
    // (at k) and its opening row (at nb_cells + k): I and J are their
    // differences (0 where k is not visible).
    std::vector<double> sum_n, sum_nb;
  };

  void begin_frame(int camera, const float* view) override {
    Camera& cam = cams_[static_cast<std::size_t>(camera)];
    column_prefixes(cam, view, cam.cb.data(), cam.cb_last.data(), cam.ones);
  }

  // The column prefixes of image `img` (w * h, row-major) at each event row
  // over its runs, into `at_rows` (laid out as Camera::cb), its column sums
  // into `last` and its total into `total`.
  template <typename Pixel>
  static void column_prefixes(Camera& cam, const Pixel* img, double* at_rows, double* last, double& total) {
    const int w = cam.w;
    const int h = cam.h;
    double* colsum = cam.colsum.data();
    std::fill(cam.colsum.begin(), cam.colsum.end(), 0.0);
    std::size_t next = 0;
    for (int y = 0; y <= h; ++y) {
      if (next < cam.rows.size() && cam.rows[next].y == y) {
        const detail::SweepRow& row = cam.rows[next++];
        for (int i = row.run0; i < row.run1; ++i) {
          const detail::SweepRun& run = cam.runs[static_cast<std::size_t>(i)];
          std::copy(colsum + run.x0, colsum + run.x1, at_rows + run.cb);
        }
      }
      if (y == h) break;
      const Pixel* src = img + static_cast<std::size_t>(y) * w;
      for (int x = 0; x < w; ++x) colsum[x] += src[x];
    }
    double sum = 0;
    for (int x = 0; x < w; ++x) sum += colsum[x];
    std::copy(colsum, colsum + w, last);
    total = sum;
  }

  void begin_iteration(std::span<const double> absence) override {
    // The log and the factor each cell puts in the synthetic images (0 and 1
    // when left out), and lambda = 1 - 1 / a of step 3.
    const double log_sum =
        kernels_->cell_logs(absence.data(), static_cast<int>(absence.size()), -700.0, params_.proba_ignored,
                            signed_log_a_.data(), signed_factor_.data(), lambda_.data());
    shallow_ = log_sum >= detail::kShallowLogSum;
  }

  double update_absence(std::span<double> absence, std::span<const double> t) override {
    return kernels_->update_absence(absence.data(), t.data(), static_cast<int>(absence.size()), params_.smoothing);
  }

  void camera_log_ratio(int camera, std::span<const double> absence, std::span<double> ratio) override {
    Camera& cam = cams_[static_cast<std::size_t>(camera)];
    const detail::Kernels& kern = *kernels_;
    const int w = cam.w;
    const int h = cam.h;
    double* n = cam.n.data();
    double* base = cam.base.data();
    double* basenb = cam.basenb.data();
    cam.n.fill(1.0);
    cam.base.fill(0.0);
    cam.basenb.fill(0.0);
    double* sum_n = cam.sum_n.data();
    double* sum_nb = cam.sum_nb.data();
    const double* log_a = signed_log_a_.data();
    // Each segment's factor this iteration (static geometry, this
    // iteration's a_k): a running product of its row's a_k (opening) and 1 /
    // a_k (closing) over the breaks when nothing can underflow (shallow_),
    // else the exponential of a running sum of their logs.
    if (shallow_) {
      segment_factors(cam, signed_factor_.data(), 1.0, [](double& v, double f) { v *= f; });
    } else {
      segment_factors(cam, log_a, 0.0, [](double& v, double l) { v += l; });
      kern.exp(cam.seg_factor.data(), cam.seg_factor.data(), cam.segments);
    }
    const ExactContext exact_context{&cam, log_a};
    const detail::ExactN exact =
        shallow_ ? detail::ExactN{nullptr, nullptr} : detail::ExactN{&exact_n, &exact_context};
    // At each event row the row's rectangles enter (opening) or leave
    // (closing) N, the columns follow, and P_y, Q_y are summed along the
    // row's runs; then each rectangle reads its sums over its columns in
    // O(1), of P_{ymax+1} when it closes and of P_{ymin} when it opens.
    const detail::SweepPlan plan{cam.rows.data(),       static_cast<int>(cam.rows.size()),
                                 cam.runs.data(),       cam.reads.data(),
                                 cam.step_base.data(),  cam.step_lanes.data(),
                                 cam.seg_factor.data(), cam.cb.data(),
                                 cam.cm_last.empty() ? nullptr : cam.cm.data(),
                                 cam.step_breaks.data()};
    kern.sweep(plan, exact, n, base, basenb, cam.ip.data(), cam.iq.data(), sum_n, sum_nb);
    // Whole-image sums: the column prefixes at y = H.
    const double* cbl = cam.cb_last.data();
    double s = 0, snb = 0;
    if (cam.cm_last.empty()) {
      const double hh = h;
      for (int x = 0; x < w; ++x) s += base[x] + n[x] * hh;
    } else {
      const double* cml = cam.cm_last.data();
      for (int x = 0; x < w; ++x) s += base[x] + n[x] * cml[x];
    }
    for (int x = 0; x < w; ++x) snb += basenb[x] + n[x] * cbl[x];
    const double area = cam.valid_pixels * (1 + params_.unexplained) - s;
    const double diff = area + (2 * snb - cam.ones);
    const double inv_2s2 = 1 / (2 * params_.sigma2);
    (void)absence;  // lambda_ holds what step 3 needs of it
    kern.log_ratios(geometry_.nb_cells, sum_n, sum_nb, lambda_.data(), area, diff, inv_2s2, ratio.data());
  }

  // Every break folds its cell's value (of `values`, at BreakRef::value) into the
  // running value and stores it at its segment; the last one at a column
  // wins: no branch on where a segment's breaks end (it mispredicts at most
  // segments; ~7 % of a 320x240 solve). A row's breaks cancel (each event's
  // value enters and leaves), so the fold runs on across rows; it is taken in
  // kChains parts of whole rows at once, which do not wait on each other.
  template <typename Fold>
  static void segment_factors(Camera& cam, const double* values, double identity, Fold fold) {
    const BreakRef* breaks = cam.breaks.data();
    double* sd = cam.seg_factor.data();
    const auto& part = cam.break_parts;  // kChains + 1 bounds
    const int common = cam.break_parts_common;
    double v[kChains];
    std::fill(v, v + kChains, identity);
    for (int j = 0; j < common; ++j) {
      for (int c = 0; c < kChains; ++c) {
        const int b = part[c] + j;
        fold(v[c], values[breaks[b].value]);
        sd[breaks[b].seg] = v[c];
      }
    }
    for (int c = 0; c < kChains; ++c) {
      for (int b = part[c] + common; b < part[c + 1]; ++b) {
        fold(v[c], values[breaks[b].value]);
        sd[breaks[b].seg] = v[c];
      }
    }
  }

  // N at column x on row y, exactly: exp of the sum of the logs of the
  // rectangles covering it (the sweep's fallback, see detail::kDeepN).
  struct ExactContext {
    const Camera* cam;
    const double* log_a;
  };
  static double exact_n(const void* ctx, int x, int y) {
    const auto& c = *static_cast<const ExactContext*>(ctx);
    const auto x_index = static_cast<std::size_t>(x);
    double sum = 0;
    for (int i = c.cam->column_start[x_index]; i < c.cam->column_start[x_index + 1]; ++i) {
      const ColumnRect& r = c.cam->column_rects[static_cast<std::size_t>(i)];
      if (r.ymin <= y && y <= r.ymax) sum += c.log_a[r.k];
    }
    return std::exp(sum);
  }

  const detail::Kernels* kernels_ = nullptr;
  // Per iteration: log a_k (0 for cells above proba_ignored), then -log a_k.
  std::vector<double> signed_log_a_;
  // Per iteration: a_k (1 for cells above proba_ignored), then 1 / a_k.
  std::vector<double> signed_factor_;
  // This iteration, no N can fall below detail::kDeepN (see kShallowLogSum).
  bool shallow_ = false;
  std::vector<double> lambda_;  // per iteration: 1 - 1 / a_k
  std::vector<Camera> cams_;
};

}  // namespace

// --------------------------------------------------------------------------
Solver::Solver(Geometry geometry, Params params, SolverOptions options)
    : geometry_(std::move(geometry)), params_(params), options_(options) {
  const auto g = static_cast<std::size_t>(geometry_.nb_cells);
  pool_ = std::make_unique<Pool>(std::max(1, std::min(options_.threads, geometry_.nb_cameras())));
  absence_.resize(g);
  frame_term_.resize(g);
  total_.resize(g);
  per_camera_.assign(static_cast<std::size_t>(geometry_.nb_cameras()), std::vector<double>(g, 0.0));
  present_.reserve(static_cast<std::size_t>(geometry_.nb_cameras()));
  for (int c = 0; c < geometry_.nb_cameras(); ++c) {
    const std::uint8_t* valid = geometry_.valid(c);
    const std::size_t wh = static_cast<std::size_t>(geometry_.width(c)) * geometry_.height(c);
    blind_.push_back(valid != nullptr && std::find(valid, valid + wh, std::uint8_t{1}) == valid + wh);
  }
}

Solver::~Solver() = default;

bool Solver::uses_simd() const { return kernel_target_ != KernelTarget::scalar; }

double Solver::update_absence(std::span<double> absence, std::span<const double> t) {
  const double s = params_.smoothing;
  double e = 0;
  for (std::size_t k = 0; k < absence.size(); ++k) {
    const double np = s * absence[k] + (1 - s) / (1 + std::exp(t[k]));
    e = std::max(e, std::abs(absence[k] - np));
    absence[k] = np;
  }
  return e;
}

int Geometry::width(int camera) const {
  const auto c = static_cast<std::size_t>(camera);
  return c < camera_views.size() && camera_views[c].width > 0 ? camera_views[c].width : view_width;
}

int Geometry::height(int camera) const {
  const auto c = static_cast<std::size_t>(camera);
  return c < camera_views.size() && camera_views[c].height > 0 ? camera_views[c].height : view_height;
}

const std::uint8_t* Geometry::valid(int camera) const {
  const auto c = static_cast<std::size_t>(camera);
  return c < camera_views.size() && !camera_views[c].valid.empty() ? camera_views[c].valid.data() : nullptr;
}

Result<std::unique_ptr<Solver>> Solver::create(Geometry geometry, Params params, SolverOptions options) {
  if (geometry.nb_cells <= 0) return Status::error("pom solver: no cells");
  if (geometry.rectangles.empty()) return Status::error("pom solver: no cameras");
  if (!geometry.camera_views.empty() && geometry.camera_views.size() != geometry.rectangles.size()) {
    return Status::error("pom solver: " + std::to_string(geometry.camera_views.size()) + " camera views for " +
                         std::to_string(geometry.rectangles.size()) + " cameras");
  }
  for (std::size_t c = 0; c < geometry.rectangles.size(); ++c) {
    const int camera = static_cast<int>(c);
    const int w = geometry.width(camera);
    const int h = geometry.height(camera);
    const std::string which = "pom solver: camera " + std::to_string(c);
    if (w <= 0 || h <= 0 || w > 65536 || h > 65536) {
      return Status::error(which + ": view size must be positive, got " + std::to_string(w) + "x" +
                           std::to_string(h));
    }
    if (c < geometry.camera_views.size()) {
      const auto& valid = geometry.camera_views[c].valid;
      if (!valid.empty() && valid.size() != static_cast<std::size_t>(w) * h) {
        return Status::error(which + ": valid-pixel mask has " + std::to_string(valid.size()) + " pixels, the " +
                             std::to_string(w) + "x" + std::to_string(h) + " view " +
                             std::to_string(static_cast<std::size_t>(w) * h));
      }
      for (std::uint8_t v : valid) {
        if (v > 1) return Status::error(which + ": valid-pixel mask values must be 0 or 1");
      }
    }
    const auto& rects = geometry.rectangles[c];
    if (rects.size() != static_cast<std::size_t>(geometry.nb_cells)) {
      return Status::error(which + " has " + std::to_string(rects.size()) + " rectangles for " +
                           std::to_string(geometry.nb_cells) + " cells");
    }
    for (std::size_t k = 0; k < rects.size(); ++k) {
      const PomRect& r = rects[k];
      if (r.visible() && (r.xmin < 0 || r.ymin < 0 || r.xmax >= w || r.ymax >= h)) {
        return Status::error(which + " cell " + std::to_string(k) + ": rectangle outside the " +
                             std::to_string(w) + "x" + std::to_string(h) + " view");
      }
    }
  }
  if (!(params.prior > 0 && params.prior < 1)) return Status::error("pom solver: prior must be in (0, 1)");
  if (!(params.sigma2 > 0)) return Status::error("pom solver: sigma2 must be positive");
  if (!(params.unexplained > 0)) return Status::error("pom solver: unexplained share must be positive");
  if (!(params.smoothing >= 0 && params.smoothing < 1)) {
    return Status::error("pom solver: smoothing must be in [0, 1)");
  }
  if (!(params.tolerance >= 0)) return Status::error("pom solver: tolerance must not be negative");
  if (params.stable_iterations < 1) return Status::error("pom solver: stable_iterations must be at least 1");
  if (params.max_iterations < 1) return Status::error("pom solver: max_iterations must be at least 1");
  if (std::isnan(params.proba_ignored)) return Status::error("pom solver: proba_ignored is NaN");
  if (options.threads < 1) return Status::error("pom solver: threads must be at least 1");
  std::unique_ptr<Solver> s;
  if (options.kind == SolverKind::naive) {
    s.reset(new NaiveSolver(std::move(geometry), params, options));
  } else {
    const KernelTarget target = kernel_target_for(options);
    auto kernels = kernels_of(target);
    if (!kernels) return kernels.status();
    s.reset(new FastSolver(std::move(geometry), params, options, target, *kernels));
  }
  return s;
}

Status Solver::solve(const Frame& frame, Solution& out, IterationObserver* observer) {
  const auto g = static_cast<std::size_t>(geometry_.nb_cells);
  const int nc = geometry_.nb_cameras();
  if (frame.views.size() != static_cast<std::size_t>(nc)) {
    return Status::error("pom solver: " + std::to_string(frame.views.size()) + " views for " +
                         std::to_string(nc) + " cameras (pass nullptr for a missing camera)");
  }
  if (!frame.priors.empty() && frame.priors.size() != g) {
    return Status::error("pom solver: " + std::to_string(frame.priors.size()) + " priors for " +
                         std::to_string(g) + " cells");
  }
  if (!frame.constant_term.empty() && frame.constant_term.size() != g) {
    return Status::error("pom solver: " + std::to_string(frame.constant_term.size()) +
                         " constant terms for " + std::to_string(g) + " cells");
  }
  for (std::size_t k = 0; k < frame.priors.size(); ++k) {
    if (!(frame.priors[k] > 0 && frame.priors[k] < 1)) {
      return Status::error("pom solver: prior of cell " + std::to_string(k) + " not in (0, 1)");
    }
  }
  for (std::size_t k = 0; k < frame.constant_term.size(); ++k) {
    if (!std::isfinite(frame.constant_term[k])) {
      return Status::error("pom solver: constant term of cell " + std::to_string(k) + " is not finite");
    }
  }
  present_.clear();
  for (int c = 0; c < nc; ++c) {
    const View& v = frame.views[static_cast<std::size_t>(c)];
    // A camera with no valid pixel says nothing (and its image area is 0).
    if (!v.present() || blind_[static_cast<std::size_t>(c)]) continue;
    const auto w = static_cast<std::size_t>(geometry_.width(c));
    const std::size_t wh = w * static_cast<std::size_t>(geometry_.height(c));
    values_.resize(wh);
    // Converted and checked in one branch-free pass (it vectorises); the
    // first bad pixel is looked for only when there is one.
    bool in_range = true;
    if (v.mask) {
      std::uint8_t high = 0;
      for (std::size_t i = 0; i < wh; ++i) {
        high = std::max(high, v.mask[i]);
        values_[i] = static_cast<float>(v.mask[i]);
      }
      in_range = high <= 1;
    } else {
      for (std::size_t i = 0; i < wh; ++i) {
        const float x = v.values[i];
        in_range &= x >= 0.0f && x <= 1.0f;
        values_[i] = x;
      }
    }
    if (!in_range) {
      std::size_t i = 0;
      while (values_[i] >= 0.0f && values_[i] <= 1.0f) ++i;
      return Status::error("pom solver: view of camera " + std::to_string(c) + " has value " +
                           std::to_string(values_[i]) + " at pixel (" + std::to_string(i % w) + ", " +
                           std::to_string(i / w) + "); view values are in [0, 1]");
    }
    if (const std::uint8_t* valid = geometry_.valid(c)) {
      for (std::size_t i = 0; i < wh; ++i) values_[i] *= static_cast<float>(valid[i]);
    }
    present_.push_back(c);
    begin_frame(c, values_.data());
  }
  for (auto& v : per_camera_) std::fill(v.begin(), v.end(), 0.0);

  for (std::size_t k = 0; k < g; ++k) {
    const double p = frame.priors.empty() ? params_.prior : frame.priors[k];
    frame_term_[k] = std::log(p / (1 - p)) + (frame.constant_term.empty() ? 0.0 : frame.constant_term[k]);
    absence_[k] = 1 - p;
  }
  auto camera_task = [&](int i) {
    const int c = present_[static_cast<std::size_t>(i)];
    // Zeroed at the start of the frame; every visible cell is overwritten.
    camera_log_ratio(c, absence_, per_camera_[static_cast<std::size_t>(c)]);
  };
  int stable = 0;
  int it = 0;
  for (; stable < params_.stable_iterations && it < params_.max_iterations; ++it) {
    begin_iteration(absence_);
    pool_->run(static_cast<int>(present_.size()), camera_task);
    // t[k] = the frame's term plus each camera's log ratio, in one pass
    // per camera.
    const double* from = frame_term_.data();
    for (int c : present_) {
      const double* r = per_camera_[static_cast<std::size_t>(c)].data();
      for (std::size_t k = 0; k < g; ++k) total_[k] = from[k] + r[k];
      from = total_.data();
    }
    if (present_.empty()) std::copy(frame_term_.begin(), frame_term_.end(), total_.begin());
    const double e = update_absence(absence_, total_);
    stable = e < params_.tolerance ? stable + 1 : 0;
    if (observer) {
      IterationInfo info;
      info.iteration = it;
      info.max_change = e;
      info.absence = absence_;
      info.camera_log_ratio = per_camera_;
      observer->on_iteration(info);
    }
  }
  out.occupancy.resize(g);
  for (std::size_t k = 0; k < g; ++k) out.occupancy[k] = 1 - absence_[k];
  out.iterations = it;
  out.converged = stable >= params_.stable_iterations;
  return Status::ok_status();
}

void pixel_off_probability(const Geometry& geometry, int camera, std::span<const double> occupancy,
                           std::vector<double>& out) {
  if (camera < 0 || camera >= geometry.nb_cameras()) {
    out.clear();
    return;
  }
  const int w = geometry.width(camera);
  out.assign(static_cast<std::size_t>(w) * geometry.height(camera), 1.0);
  const auto& rects = geometry.rectangles[static_cast<std::size_t>(camera)];
  for (std::size_t k = 0; k < rects.size() && k < occupancy.size(); ++k) {
    const PomRect& r = rects[k];
    if (!r.visible()) continue;
    const double a = 1 - occupancy[k];
    for (int y = r.ymin; y <= r.ymax; ++y) {
      for (int x = r.xmin; x <= r.xmax; ++x) out[static_cast<std::size_t>(y) * w + x] *= a;
    }
  }
}

}  // namespace pomnet::pom
