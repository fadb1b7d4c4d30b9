#pragma once
// Inner loops of the fast solver: a portable scalar version and an AVX-512
// version (kernels_avx2.cpp, compiled with a target attribute and chosen at
// run time), same signatures, both double precision throughout.
//
// The sweep keeps, per column x, the running sum col[x] of log a_k over the
// rectangles covering (x, y) as the row y goes down, as a difference array d
// (each rectangle adds its log at d[xmin] and takes it out at d[xmax + 1] when
// it opens and when it closes); n[x] = exp(col[x]) is N on the rows since the
// column last changed. The column prefix P_y[x] = sum over rows < y of N(x, .)
// is base[x] + n[x] * y, and that of N * B is basenb[x] + n[x] * CB_y[x] with
// CB_y the column prefix of the view, so nothing is done on rows or columns
// where no rectangle opens or closes.

namespace pomnet::pom::detail {

struct Kernels {
  // One run of columns [x0, x1) at row y, after the row's rectangles have
  // entered or left the difference array d: for each x, col[x] = carry + sum
  // of d[x0..x]; m = exp(col[x]); base[x] += (n[x] - m) * y; basenb[x] +=
  // (n[x] - m) * cb[x - x0]; n[x] = m (so the prefixes at row y are kept);
  // then p = base[x] + m * y, q = basenb[x] + m * cb[x - x0] (P_y and Q_y) are
  // summed along x: ip[x0] = iq[x0] = 0, ip[x + 1] = ip[x] + p, same for iq.
  void (*sweep_run)(const double* d, double carry, double* col, double* n, double* base, double* basenb,
                    const double* cb, double y, int x0, int x1, double* ip, double* iq);
  // out[k] = max(log(a[k]), floor) for k in [0, count).
  void (*log_floor)(const double* a, double* out, int count, double floor);
  // v[k] = exp(v[k]) for k in [0, count).
  void (*exp_in_place)(double* v, int count);
};

const Kernels& scalar_kernels();
// nullptr when the CPU lacks AVX-512F (or the compiler cannot target it).
const Kernels* simd_kernels();

}  // namespace pomnet::pom::detail
