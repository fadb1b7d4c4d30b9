#pragma once
// Inner loops of the fast solver: a portable scalar version and an AVX2/FMA
// version (kernels_avx2.cpp, compiled with a target attribute and chosen at
// run time), same signatures.

#include <cstdint>

namespace pomnet::pom::detail {

struct Kernels {
  // For x in [x0, x1): n = exp(col[x]); pn[x] += n; pnb[x] += n * b[x].
  // x0 and x1 are multiples of 8 for the vector version.
  void (*row_span)(const double* col, const float* b, double* pn, double* pnb, int x0, int x1);
  // col[x] += v for x in [x0, x1].
  void (*add)(double* col, int x0, int x1, double v);
  // (sum of pn[x0..x1], sum of pnb[x0..x1]) into s[0], s[1].
  void (*sum2)(const double* pn, const double* pnb, int x0, int x1, double* s);
};

const Kernels& scalar_kernels();
// nullptr when the CPU lacks AVX2 or FMA (or the compiler cannot target them).
const Kernels* avx2_kernels();

}  // namespace pomnet::pom::detail
