#pragma once
// Inner loops of the fast solver: a portable scalar version
// (kernels_scalar.cpp), vector versions written once with Google Highway
// (kernels_simd.cpp: AVX2, NEON, SVE) and hand-written AVX-512 ones
// (kernels_avx512.cpp, faster than Highway's there), chosen at run time,
// same signatures, all double precision throughout.
//
// The sweep keeps, per column x, n[x] = N(x, y), the product of a_k over the
// rectangles covering (x, y), as the row y goes down: at a row where
// rectangles open or close it is multiplied by the exponential of the row's
// change of log N there. The column prefix P_y[x] = sum over rows < y of
// N(x, .) is base[x] + n[x] * y, and that of N * B is basenb[x] + n[x] *
// CB_y[x] with CB_y the column prefix of the view, so nothing is done on rows
// or columns where no rectangle opens or closes.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "pomnet/pom/kernel_target.hpp"

namespace pomnet::pom::detail {

// Per-column doubles whose element `aligned_index` sits on a 64-byte
// boundary, so that the vector kernels' 8-column steps at columns x with
// x % 8 == 0 never straddle two cache lines (split loads and stores cost
// more; with the unmasked whole-vector steps, ~8 % of a 320x240 solve).
class ColumnBuffer {
 public:
  void assign(std::size_t count, double value, std::size_t aligned_index = 0) {
    constexpr std::size_t kSlack = 64 / sizeof(double);
    storage_.assign(count + kSlack, value);
    const auto address = reinterpret_cast<std::uintptr_t>(storage_.data() + aligned_index);
    offset_ = ((64 - address % 64) % 64) / sizeof(double);
    count_ = count;
  }
  void fill(double value) { std::fill(data(), data() + count_, value); }
  double* data() { return storage_.data() + offset_; }
  const double* data() const { return storage_.data() + offset_; }

 private:
  std::vector<double> storage_;
  std::size_t offset_ = 0;
  std::size_t count_ = 0;
};

// A camera's sweep: its event rows in order, each with runs of columns
// (the union of its events' columns, maximal runs) and its events' reads.
//
// How a row changes N over a run: the row's breaks (where an opening or
// closing rectangle's columns start or end) split it into segments, each
// with one factor, the change of N there. The run's vector steps start at
// column x0 & ~7, 8 columns each; lane i of the run's step t (column (x0 &
// ~7) + 8 t + i) takes factor[step_base[step0 + t] + byte i of
// step_lanes[step0 + t]], with step_base a multiple of 8 and the byte at
// most 15 (lanes outside the run repeat a neighbour's). factor is 64-byte
// aligned and may be read 16 values from any step_base. cb + run.cb points
// at the view's column prefixes CB_y over the run's columns (aligned as the
// columns are: cb[run.cb + x - x0] at x % 8 == 0 is 64-byte aligned), and
// run.cb >= x0 + 8, so that cb + run.cb - x0 (and the first vector's 7
// columns before x0) lie in the buffer.
struct SweepRun {
  int x0, x1;        // columns [x0, x1)
  int cb;            // offset of its view prefixes in SweepPlan::cb
  int step0;         // its first vector step in step_base, step_lanes
  int read0, read1;  // the reads of its row's events that lie in it
};
// An event's read of its row's prefix sums: its columns [x0, x1), and
// where its sums go in sum_n, sum_nb.
struct SumRead {
  int slot;
  int x0, x1;
};
struct SweepRow {
  int y;
  int run0, run1;    // its runs
  int read0, read1;  // its events' reads (run by run)
};
struct SweepPlan {
  const SweepRow* rows;
  int row_count;
  const SweepRun* runs;
  const SumRead* reads;
  const int* step_base;
  const std::uint64_t* step_lanes;
  const double* factor;  // per segment, this iteration
  const double* cb;      // this frame
  // The column prefixes CM_y of the camera's valid-pixel mask, laid out as
  // cb; nullptr when every pixel is valid (CM_y = y).
  const double* cm;
  // Per step, bit i (1..7) set when lane i's segment follows lane i - 1's
  // (so segments are consecutive: step_lanes in another form).
  const std::uint8_t* step_breaks;
};

// Below kDeepN, products of factors lose N (or never get it back once a
// tiny a_k's rectangle closes): where N before or after a row is below it
// (or the product is not a number), the sweep takes the exact value instead,
// at(ctx, x, y): N at column x on row y, after that row's events. at ==
// nullptr tells the sweep that N stays above kDeepN everywhere (see
// kShallowLogSum), so it checks nothing.
inline constexpr double kDeepN = 1e-260;
struct ExactN {
  double (*at)(const void* ctx, int x, int y);
  const void* ctx;
};

// N at any pixel is a product of some of the a_k <= 1, so it is at least the
// product of all of them. When their log sum is at least this (log kDeepN
// plus a margin far beyond rounding), no N, no factor and no running product
// of a row's factors leaves [e^-559, e^559]: nothing underflows, and the
// sweep needs no check.
inline constexpr double kShallowLogSum = -598.67 + 40;

struct Kernels {
  // Each row of the plan in order (see SweepPlan); n, base and basenb hold
  // 1, 0 and 0 on every column at the start (the caller's). For each x of
  // each run, p = base[x] + n[x] * CM_y[x] and q = basenb[x] + n[x] * CB_y[x]
  // are P_y and Q_y (CM_y[x] = y without a valid mask); m = n[x] * the
  // column's factor (or exact.at, see kDeepN); n[x] = m, base[x] = p - m *
  // CM_y[x], basenb[x] = q - m * CB_y[x] (so the
  // prefixes at row y are kept); and p, q are summed along the row from 0 at
  // its first run: ip[x0] = the sum before x0, ip[x + 1] = ip[x] + p, same
  // for iq (written between runs too). Then each of the row's reads:
  // sum_n[slot] = ip[x1] - ip[x0], sum_nb[slot] = iq[x1] - iq[x0]. (ip
  // and iq are the kernel's scratch, W + 32 doubles each with ip + 1 and
  // iq + 1 64-byte aligned; a kernel may lay them out otherwise.)
  void (*sweep)(const SweepPlan& plan, const ExactN& exact, double* n, double* base, double* basenb, double* ip,
                double* iq, double* sum_n, double* sum_nb);
  // For k in [0, count): ratio[k] = the cell's log ratio (x0 - x1) (x0 +
  // x1) inv_2s2 with x1 = (D + I - 2J) / (A + I), x0 = (D + l (I - 2J)) /
  // (A + l I), I = sum_n[k] - sum_n[count + k], J = sum_nb[k] -
  // sum_nb[count + k], l = lambda[k]. A cell not in the view (I = J = 0,
  // so x0 = x1) gets exactly 0, which x0^2 - x1^2 with a fused multiply-
  // subtract would not give.
  void (*log_ratios)(int count, const double* sum_n, const double* sum_nb, const double* lambda, double A,
                     double D, double inv_2s2, double* ratio);
  // For k in [0, count): out[k] = max(log(a[k]), floor), or 0 where a[k] >
  // ignored; out[count + k] = -out[k]; factor[k] = a[k] and factor[count +
  // k] = 1 / a[k], or 1 and 1 where a[k] > ignored; lambda[k] = 1 - 1 /
  // a[k]. Returns the sum of out[k] over k < count.
  double (*cell_logs)(const double* a, int count, double floor, double ignored, double* out, double* factor,
                      double* lambda);
  // a[k] = s a[k] + (1 - s) / (1 + exp(t[k])); returns max |change of a[k]|.
  double (*update_absence)(double* a, const double* t, int count, double s);
  // out[k] = exp(v[k]) for k in [0, count); out may be v.
  void (*exp)(const double* v, double* out, int count);
};

const Kernels& scalar_kernels();
// Highway's kernels of `target` (avx2, neon or sve), or nullptr: `compiled`
// says whether this build has them (for this architecture), and then
// nullptr means the CPU lacks the instructions.
const Kernels* vector_kernels(KernelTarget target, bool& compiled);
// The hand-written AVX-512 kernels; nullptr when the CPU lacks
// AVX-512F/DQ/VL (`compiled` as above: false off x86-64).
const Kernels* avx512_kernels(bool& compiled);

}  // namespace pomnet::pom::detail
