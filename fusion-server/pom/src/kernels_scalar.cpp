// Portable kernels of the fast solver: double-precision std::exp and std::log.
#include <algorithm>
#include <cmath>

#include "kernels.hpp"

namespace pomnet::pom::detail {
namespace {

void sweep_scalar(const SweepPlan& plan, const ExactN& exact, double* n, double* base, double* basenb, double* ip,
                  double* iq, double* sum_n, double* sum_nb) {
  for (int r = 0; r < plan.row_count; ++r) {
    const SweepRow& row = plan.rows[r];
    const double yd = row.y;
    double sp = 0, sq = 0;
    for (int i = row.run0; i < row.run1; ++i) {
      const SweepRun& run = plan.runs[i];
      ip[run.x0] = sp;
      iq[run.x0] = sq;
      const int first = run.x0 & ~7;
      for (int x = run.x0; x < run.x1; ++x) {
        const int t = run.step0 + (x - first) / 8;
        const int lane = (x - first) % 8;
        const int s = plan.step_base[t] + static_cast<int>((plan.step_lanes[t] >> (8 * lane)) & 0xFF);
        const double c = plan.cb[run.cb + x - run.x0];
        const double rows = plan.cm ? plan.cm[run.cb + x - run.x0] : yd;
        const double p = base[x] + n[x] * rows;
        const double q = basenb[x] + n[x] * c;
        double m = n[x] * plan.factor[s];
        if (exact.at && !(n[x] >= kDeepN && m >= kDeepN)) m = exact.at(exact.ctx, x, row.y);
        base[x] = p - m * rows;
        basenb[x] = q - m * c;
        n[x] = m;
        sp += p;
        sq += q;
        ip[x + 1] = sp;
        iq[x + 1] = sq;
      }
    }
    for (int i = row.read0; i < row.read1; ++i) {
      const SumRead& e = plan.reads[i];
      sum_n[e.slot] = ip[e.x1] - ip[e.x0];
      sum_nb[e.slot] = iq[e.x1] - iq[e.x0];
    }
  }
}

void log_ratios_scalar(int count, const double* sum_n, const double* sum_nb, const double* lambda, double A,
                       double D, double inv_2s2, double* ratio) {
  for (int k = 0; k < count; ++k) {
    const double i = sum_n[k] - sum_n[count + k];
    const double t = i - 2 * (sum_nb[k] - sum_nb[count + k]);
    const double l = lambda[k];
    const double x1 = (D + t) / (A + i);
    const double x0 = (D + l * t) / (A + l * i);
    ratio[k] = (x0 - x1) * (x0 + x1) * inv_2s2;
  }
}

double cell_logs_scalar(const double* a, int count, double floor, double ignored, double* out, double* factor,
                        double* lambda) {
  double sum = 0;
  for (int k = 0; k < count; ++k) {
    const bool kept = a[k] <= ignored;
    out[k] = kept ? std::max(std::log(a[k]), floor) : 0.0;
    out[count + k] = -out[k];
    factor[k] = kept ? a[k] : 1.0;
    factor[count + k] = kept ? 1 / a[k] : 1.0;
    lambda[k] = 1 - 1 / a[k];
    sum += out[k];
  }
  return sum;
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

void exp_scalar(const double* v, double* out, int count) {
  for (int k = 0; k < count; ++k) out[k] = std::exp(v[k]);
}

}  // namespace

const Kernels& scalar_kernels() {
  static const Kernels kernels{&sweep_scalar, &log_ratios_scalar, &cell_logs_scalar, &update_absence_scalar,
                               &exp_scalar};
  return kernels;
}

}  // namespace pomnet::pom::detail
