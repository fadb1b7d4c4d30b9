// Portable kernels of the fast solver: double-precision std::exp and std::log.
#include <algorithm>
#include <cmath>

#include "kernels.hpp"

namespace pomnet::pom::detail {
namespace {

void sweep_run_scalar(const double* d, double carry, double* col, double* n, double* base, double* basenb,
                      const double* cb, double y, int x0, int x1, double* ip, double* iq) {
  double sp = 0, sq = 0;
  ip[x0] = 0;
  iq[x0] = 0;
  for (int x = x0; x < x1; ++x) {
    carry += d[x];
    col[x] = carry;
    const double m = std::exp(carry);
    const double dn = n[x] - m;
    const double c = cb[x - x0];
    const double b = base[x] + dn * y;
    const double bnb = basenb[x] + dn * c;
    base[x] = b;
    basenb[x] = bnb;
    n[x] = m;
    sp += b + m * y;
    sq += bnb + m * c;
    ip[x + 1] = sp;
    iq[x + 1] = sq;
  }
}

void log_floor_scalar(const double* a, double* out, int count, double floor) {
  for (int k = 0; k < count; ++k) out[k] = std::max(std::log(a[k]), floor);
}

void exp_in_place_scalar(double* v, int count) {
  for (int k = 0; k < count; ++k) v[k] = std::exp(v[k]);
}

}  // namespace

const Kernels& scalar_kernels() {
  static const Kernels kernels{&sweep_run_scalar, &log_floor_scalar,
                               &exp_in_place_scalar};
  return kernels;
}

}  // namespace pomnet::pom::detail
