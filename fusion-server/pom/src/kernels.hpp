#pragma once
// Inner loops of the fast solver: a portable scalar version and an AVX-512
// version (kernels_avx512.cpp, compiled with a target attribute and chosen at
// run time), same signatures, both double precision throughout.
//
// The sweep keeps, per column x, the running sum col[x] of log a_k over the
// rectangles covering (x, y) as the row y goes down (each rectangle's log
// enters its columns at its first row and leaves after its last);
// n[x] = exp(col[x]) is N on the rows since the column last changed. The column prefix P_y[x] = sum over rows < y of N(x, .)
// is base[x] + n[x] * y, and that of N * B is basenb[x] + n[x] * CB_y[x] with
// CB_y the column prefix of the view, so nothing is done on rows or columns
// where no rectangle opens or closes.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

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

// Columns [x0, x1) where a row changes col by one constant; b1: the sweep's
// bookkeeping (which of the row's breaks make that constant).
struct Segment {
  int x0, x1;
  int b1;
};

struct Kernels {
  // For each of the count segments s (in column order, contiguous): delta[x] =
  // value[s], factor[x] = fac[s] over its columns. The vector version may
  // write up to 7 columns past the last segment's end.
  void (*fill_segments)(const Segment* segs, int count, const double* value, const double* fac, double* delta,
                        double* factor);
  // One run of columns [x0, x1) at row y, where the row's rectangles change
  // col by delta[x] (factor[x] = exp(delta[x])): for each x, col[x] +=
  // delta[x]; m = exp(col[x]) (the vector version takes n[x] * factor[x]
  // unless col is below -600 before or after, where it recomputes exp(col));
  // base[x] += (n[x] - m) * y; basenb[x] += (n[x] - m) * cb[x - x0]; n[x] = m
  // (so the prefixes at row y are kept); then p = base[x] + m * y and
  // q = basenb[x] + m * cb[x - x0] (P_y and Q_y) are summed along x:
  // ip[x0] = iq[x0] = 0, ip[x + 1] = ip[x] + p, same for iq.
  void (*sweep_run)(const double* delta, const double* factor, double* col, double* n, double* base,
                    double* basenb, const double* cb, double y, int x0, int x1, double* ip, double* iq);
  // For j in [0, count), k = cells[j]: ratio[k] = the cell's log ratio
  // (x0^2 - x1^2) * inv_2s2 with x1 = (D + I - 2J) / (A + I),
  // x0 = (D + l (I - 2J)) / (A + l I), I = sum_n[j], J = sum_nb[j], l = lambda[k].
  void (*log_ratios)(const int* cells, int count, const double* sum_n, const double* sum_nb, const double* lambda,
                     double A, double D, double inv_2s2, double* ratio);
  // out[k] = max(log(a[k]), floor), lambda[k] = 1 - 1 / a[k] for k in [0, count).
  void (*log_floor)(const double* a, double* out, double* lambda, int count, double floor);
  // a[k] = s a[k] + (1 - s) / (1 + exp(t[k])); returns max |change of a[k]|.
  double (*update_absence)(double* a, const double* t, int count, double s);
  // v[k] = exp(v[k]) for k in [0, count).
  void (*exp_in_place)(double* v, int count);
};

const Kernels& scalar_kernels();
// nullptr when the CPU lacks AVX-512F (or the compiler cannot target it).
const Kernels* simd_kernels();

}  // namespace pomnet::pom::detail
