// Portable kernels of the fast solver: double-precision std::exp and std::log.
#include <algorithm>
#include <cmath>

#include "kernels.hpp"

namespace pomnet::pom::detail {
namespace {

void fill_segments_scalar(const Segment* segs, int count, const double* value, const double* fac, double* delta,
                          double* factor) {
  for (int i = 0; i < count; ++i) {
    std::fill(delta + segs[i].x0, delta + segs[i].x1, value[i]);
    std::fill(factor + segs[i].x0, factor + segs[i].x1, fac[i]);
  }
}

void sweep_run_scalar(const double* delta, const double* /*factor*/, double* col, double* n, double* base,
                      double* basenb, const double* cb, double y, int x0, int x1, double* ip, double* iq) {
  double sp = 0, sq = 0;
  ip[x0] = 0;
  iq[x0] = 0;
  for (int x = x0; x < x1; ++x) {
    col[x] += delta[x];
    const double m = std::exp(col[x]);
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

void log_ratios_scalar(const int* cells, int count, const double* sum_n, const double* sum_nb, const double* lambda,
                       double A, double D, double inv_2s2, double* ratio) {
  for (int j = 0; j < count; ++j) {
    const int k = cells[j];
    const double i = sum_n[j];
    const double t = i - 2 * sum_nb[j];
    const double l = lambda[k];
    const double x1 = (D + t) / (A + i);
    const double x0 = (D + l * t) / (A + l * i);
    ratio[k] = (x0 * x0 - x1 * x1) * inv_2s2;
  }
}

void log_floor_scalar(const double* a, double* out, double* lambda, int count, double floor) {
  for (int k = 0; k < count; ++k) {
    out[k] = std::max(std::log(a[k]), floor);
    lambda[k] = 1 - 1 / a[k];
  }
}

double update_absence_scalar(double* a, const double* t, int count, double s) {
  double e = 0;
  for (int k = 0; k < count; ++k) {
    const double np = s * a[k] + (1 - s) / (1 + std::exp(t[k]));
    e = std::max(e, std::abs(a[k] - np));
    a[k] = np;
  }
  return e;
}

void exp_in_place_scalar(double* v, int count) {
  for (int k = 0; k < count; ++k) v[k] = std::exp(v[k]);
}

}  // namespace

const Kernels& scalar_kernels() {
  static const Kernels kernels{&fill_segments_scalar, &sweep_run_scalar, &log_ratios_scalar, &log_floor_scalar,
                               &update_absence_scalar, &exp_in_place_scalar};
  return kernels;
}

}  // namespace pomnet::pom::detail
