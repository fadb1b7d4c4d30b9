// Portable kernels of the fast solver: double-precision std::exp.
#include <cmath>

#include "kernels.hpp"

namespace pomnet::pom::detail {
namespace {

void row_span_scalar(const double* col, const float* b, double* pn, double* pnb, int x0, int x1) {
  for (int x = x0; x < x1; ++x) {
    const double n = std::exp(col[x]);
    pn[x] += n;
    pnb[x] += n * b[x];
  }
}

void add_scalar(double* col, int x0, int x1, double v) {
  for (int x = x0; x <= x1; ++x) col[x] += v;
}

void sum2_scalar(const double* pn, const double* pnb, int x0, int x1, double* s) {
  double a = 0, c = 0;
  for (int x = x0; x <= x1; ++x) {
    a += pn[x];
    c += pnb[x];
  }
  s[0] = a;
  s[1] = c;
}

}  // namespace

const Kernels& scalar_kernels() {
  static const Kernels kernels{&row_span_scalar, &add_scalar, &sum2_scalar};
  return kernels;
}

}  // namespace pomnet::pom::detail
