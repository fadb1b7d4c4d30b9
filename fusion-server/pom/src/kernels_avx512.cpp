// AVX-512 kernels of the fast solver, hand-written: kept beside the Highway
// kernels of the other targets (kernels_simd.cpp) because they stay ahead of
// Highway's AVX-512 build (see there). Only functions carrying the target
// attribute use AVX-512 instructions, so the library stays runnable on any
// x86-64 (and builds elsewhere); avx512_kernels() checks the CPU at run time. Double precision throughout:
// exp and log are polynomials accurate to a few units in the last place.
#include "kernels.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
// GCC 12 reports its own AVX-512 intrinsics (which pass _mm512_undefined_pd()
// as the unused source operand) as "(may be) used uninitialized" once inlined.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#include <immintrin.h>
#define POMNET_HAVE_SIMD_KERNELS 1
#endif

namespace pomnet::pom::detail {

#ifdef POMNET_HAVE_SIMD_KERNELS
namespace {

#define POMNET_AVX512 __attribute__((target("avx512f,avx512dq,avx512vl")))

POMNET_AVX512 inline __mmask8 lanes(int remaining) {
  return remaining >= 8 ? static_cast<__mmask8>(0xFF) : static_cast<__mmask8>((1u << remaining) - 1u);
}

// Inclusive prefix sum of the 8 lanes.
POMNET_AVX512 inline __m512d scan8(__m512d v) {
  const __m512i zero = _mm512_setzero_si512();
  v = _mm512_add_pd(v, _mm512_castsi512_pd(_mm512_alignr_epi64(_mm512_castpd_si512(v), zero, 7)));
  v = _mm512_add_pd(v, _mm512_castsi512_pd(_mm512_alignr_epi64(_mm512_castpd_si512(v), zero, 6)));
  v = _mm512_add_pd(v, _mm512_castsi512_pd(_mm512_alignr_epi64(_mm512_castpd_si512(v), zero, 4)));
  return v;
}

POMNET_AVX512 inline __m512d last_lane(__m512d v) { return _mm512_permutexvar_pd(_mm512_set1_epi64(7), v); }

// exp of 8 lanes: 2^n * p(r), n = round(x / ln 2), r = x - n ln 2 (two-part
// ln 2, |r| <= 0.347), p the Taylor polynomial of degree 12 (truncation
// ~2e-16 relative). Below -700 it returns 0 (as std::exp nearly does: the
// sums never notice, and no denormals reach them); above 709 it saturates.
POMNET_AVX512 inline __m512d exp8(__m512d x) {
  const __mmask8 keep = _mm512_cmp_pd_mask(x, _mm512_set1_pd(-700.0), _CMP_GE_OQ);
  x = _mm512_max_pd(x, _mm512_set1_pd(-700.0));
  x = _mm512_min_pd(x, _mm512_set1_pd(709.0));
  const __m512d n = _mm512_roundscale_pd(_mm512_mul_pd(x, _mm512_set1_pd(1.4426950408889634074)),
                                         _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  __m512d r = _mm512_fnmadd_pd(n, _mm512_set1_pd(6.93147180369123816490e-01), x);
  r = _mm512_fnmadd_pd(n, _mm512_set1_pd(1.90821492927058770002e-10), r);
  __m512d p = _mm512_set1_pd(1.0 / 479001600.0);
  p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0 / 39916800.0));
  p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0 / 3628800.0));
  p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0 / 362880.0));
  p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0 / 40320.0));
  p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0 / 5040.0));
  p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0 / 720.0));
  p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0 / 120.0));
  p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0 / 24.0));
  p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0 / 6.0));
  p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(0.5));
  p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0));
  p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(1.0));
  return _mm512_maskz_mov_pd(keep, _mm512_scalef_pd(p, n));
}

// log of 8 positive lanes: a = m 2^e with m in [sqrt(1/2), sqrt(2)),
// log m = 2 atanh(s), s = (m - 1) / (m + 1), |s| <= 0.172, series to s^19.
POMNET_AVX512 inline __m512d log8(__m512d a) {
  __m512d m = _mm512_getmant_pd(a, _MM_MANT_NORM_1_2, _MM_MANT_SIGN_zero);
  __m512d e = _mm512_getexp_pd(a);
  const __mmask8 big = _mm512_cmp_pd_mask(m, _mm512_set1_pd(1.4142135623730951), _CMP_GT_OQ);
  m = _mm512_mask_mul_pd(m, big, m, _mm512_set1_pd(0.5));
  e = _mm512_mask_add_pd(e, big, e, _mm512_set1_pd(1.0));
  const __m512d one = _mm512_set1_pd(1.0);
  const __m512d s = _mm512_div_pd(_mm512_sub_pd(m, one), _mm512_add_pd(m, one));
  const __m512d z = _mm512_mul_pd(s, s);
  __m512d p = _mm512_set1_pd(1.0 / 19);
  p = _mm512_fmadd_pd(p, z, _mm512_set1_pd(1.0 / 17));
  p = _mm512_fmadd_pd(p, z, _mm512_set1_pd(1.0 / 15));
  p = _mm512_fmadd_pd(p, z, _mm512_set1_pd(1.0 / 13));
  p = _mm512_fmadd_pd(p, z, _mm512_set1_pd(1.0 / 11));
  p = _mm512_fmadd_pd(p, z, _mm512_set1_pd(1.0 / 9));
  p = _mm512_fmadd_pd(p, z, _mm512_set1_pd(1.0 / 7));
  p = _mm512_fmadd_pd(p, z, _mm512_set1_pd(1.0 / 5));
  p = _mm512_fmadd_pd(p, z, _mm512_set1_pd(1.0 / 3));
  // 2 s (1 + z p) = 2 s + 2 s z p
  const __m512d two_s = _mm512_add_pd(s, s);
  const __m512d lm = _mm512_fmadd_pd(_mm512_mul_pd(two_s, z), p, two_s);
  const __m512d lo = _mm512_fmadd_pd(e, _mm512_set1_pd(1.90821492927058770002e-10), lm);
  return _mm512_fmadd_pd(e, _mm512_set1_pd(6.93147180369123816490e-01), lo);
}

// The lanes of m in `deep` (see kDeepN), exactly.
POMNET_AVX512 __attribute__((noinline)) __m512d exact_lanes(__m512d m, __mmask8 deep, const ExactN& exact, int x,
                                                            int y) {
  alignas(64) double v[8];
  _mm512_store_pd(v, m);
  for (int i = 0; i < 8; ++i) {
    if (deep & (1u << i)) v[i] = exact.at(exact.ctx, x + i, y);
  }
  return _mm512_load_pd(v);
}

// One vector step of a run (see SweepPlan) over the 8 columns from x (a
// multiple of 8); step is its entry in step_base, step_lanes, and cb points
// at column x's view prefix. Partial is true only for a run's first and
// last vectors, whose lanes outside the run (not in k) keep their n and
// prefix bases and add 0 to the row's prefix sums; the lanes not in `write`
// keep the prefix sums stored there (a run's first vector: those before x0,
// which the row's earlier runs wrote). Every load and store is a whole
// vector (masked stores are slow on some CPUs, AMD Zen 4 among them), which
// the columns' padding allows.
template <bool Partial, bool Checked>
POMNET_AVX512 inline void sweep_step(const SweepPlan& plan, const ExactN& exact, int step, double* n, double* base,
                                     double* basenb, const double* cb, int y, __m512d yv, int x, __mmask8 k,
                                     __mmask8 write, double* ip, double* iq, __m512d& cp, __m512d& cq) {
  const __m512d old_n = _mm512_load_pd(n + x);
  const __m512d old_b = _mm512_load_pd(base + x);
  const __m512d old_bnb = _mm512_load_pd(basenb + x);
  const __m512d c = _mm512_loadu_pd(cb);
  // P_y and Q_y: the prefixes of the rows above, before this row's change.
  __m512d p = _mm512_fmadd_pd(old_n, yv, old_b);
  __m512d q = _mm512_fmadd_pd(old_n, c, old_bnb);
  // The 8 columns' factors: a permutation of the 16 segment values from the
  // step's (aligned) base.
  const double* f = plan.factor + plan.step_base[step];
  const __m512i seg =
      _mm512_cvtepu8_epi64(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(plan.step_lanes + step)));
  const __m512d factor = _mm512_permutex2var_pd(_mm512_load_pd(f), seg, _mm512_load_pd(f + 8));
  __m512d m = _mm512_mul_pd(old_n, factor);
  if constexpr (Checked) {
    // (_mm512_min_pd returns its second operand where either is NaN.)
    const __mmask8 deep =
        _mm512_mask_cmp_pd_mask(k, _mm512_min_pd(old_n, m), _mm512_set1_pd(kDeepN), _CMP_NGE_UQ);
    if (deep) m = exact_lanes(m, deep, exact, x, y);
  }
  // The bases keep P_y and Q_y with the new n: base + m y = P_y.
  __m512d b = _mm512_fnmadd_pd(m, yv, p);
  __m512d bnb = _mm512_fnmadd_pd(m, c, q);
  if constexpr (Partial) {
    m = _mm512_mask_mov_pd(old_n, k, m);
    b = _mm512_mask_mov_pd(old_b, k, b);
    bnb = _mm512_mask_mov_pd(old_bnb, k, bnb);
    p = _mm512_maskz_mov_pd(k, p);
    q = _mm512_maskz_mov_pd(k, q);
  }
  _mm512_store_pd(n + x, m);
  _mm512_store_pd(base + x, b);
  _mm512_store_pd(basenb + x, bnb);
  const __m512d local_p = scan8(p);
  const __m512d local_q = scan8(q);
  __m512d sp = _mm512_add_pd(local_p, cp);
  __m512d sq = _mm512_add_pd(local_q, cq);
  if constexpr (Partial) {
    sp = _mm512_mask_mov_pd(_mm512_load_pd(ip + x + 1), write, sp);
    sq = _mm512_mask_mov_pd(_mm512_load_pd(iq + x + 1), write, sq);
  }
  _mm512_store_pd(ip + x + 1, sp);
  _mm512_store_pd(iq + x + 1, sq);
  // The carry is the last column's prefix (a permute on the carried chain,
  // but no add).
  cp = last_lane(sp);
  cq = last_lane(sq);
}

// Masked: the prefixes of N count the valid pixels of each column (CM_y
// from plan.cm) instead of the rows above (y).
template <bool Checked, bool Masked>
POMNET_AVX512 void sweep_rows(const SweepPlan& plan_in, const ExactN& exact, double* n, double* base,
                              double* basenb, double* ip, double* iq, double* sum_n, double* sum_nb) {
  // (By value: the stores below could alias the caller's struct, which would
  // then be read again at every step.)
  const SweepPlan plan = plan_in;
  for (int r = 0; r < plan.row_count; ++r) {
    const SweepRow row = plan.rows[r];
    const int y = row.y;
    const __m512d yv = _mm512_set1_pd(y);
    __m512d cp = _mm512_setzero_pd();
    __m512d cq = _mm512_setzero_pd();
    for (int i = row.run0; i < row.run1; ++i) {
      const SweepRun run = plan.runs[i];
      const int x0 = run.x0;
      const int x1 = run.x1;
      const double* cb = plan.cb + run.cb - x0;  // at column x: cb + x (see SweepRun)
      const double* cm = Masked ? plan.cm + run.cb - x0 : nullptr;  // likewise
      ip[x0] = _mm512_cvtsd_f64(cp);
      iq[x0] = _mm512_cvtsd_f64(cq);
      // Steps at columns x % 8 == 0, where the arrays are 64-byte aligned: a
      // partial first step from below x0, whole vectors, a partial last one.
      // The row's prefix sums continue from run to run, so the last step may
      // write them past x1 too: the columns up to the next run read the
      // carry, and the next run's first step keeps what lies before its x0.
      int x = x0 & ~7;
      int step = run.step0;
      if (x < x0) {
        const auto head = static_cast<__mmask8>(lanes(x1 - x) & ~lanes(x0 - x));
        sweep_step<true, Checked>(plan, exact, step++, n, base, basenb, cb + x, y,
                                  Masked ? _mm512_loadu_pd(cm + x) : yv, x, head,
                                  static_cast<__mmask8>(~lanes(x0 - x)), ip, iq, cp, cq);
        x += 8;
      }
      for (; x + 8 <= x1; x += 8) {
        sweep_step<false, Checked>(plan, exact, step++, n, base, basenb, cb + x, y,
                                   Masked ? _mm512_loadu_pd(cm + x) : yv, x, 0xFF, 0xFF, ip, iq, cp, cq);
      }
      if (x < x1) {
        sweep_step<true, Checked>(plan, exact, step, n, base, basenb, cb + x, y,
                                  Masked ? _mm512_loadu_pd(cm + x) : yv, x, lanes(x1 - x), 0xFF, ip, iq, cp, cq);
      }
    }
    for (int i = row.read0; i < row.read1; ++i) {
      const SumRead e = plan.reads[i];
      sum_n[e.slot] = ip[e.x1] - ip[e.x0];
      sum_nb[e.slot] = iq[e.x1] - iq[e.x0];
    }
  }
}

POMNET_AVX512 void sweep_avx512(const SweepPlan& plan, const ExactN& exact, double* n, double* base,
                                double* basenb, double* ip, double* iq, double* sum_n, double* sum_nb) {
  if (plan.cm) {
    if (exact.at) {
      sweep_rows<true, true>(plan, exact, n, base, basenb, ip, iq, sum_n, sum_nb);
    } else {
      sweep_rows<false, true>(plan, exact, n, base, basenb, ip, iq, sum_n, sum_nb);
    }
  } else if (exact.at) {
    sweep_rows<true, false>(plan, exact, n, base, basenb, ip, iq, sum_n, sum_nb);
  } else {
    sweep_rows<false, false>(plan, exact, n, base, basenb, ip, iq, sum_n, sum_nb);
  }
}

POMNET_AVX512 void log_ratios_avx512(int count, const double* sum_n, const double* sum_nb, const double* lambda,
                                     double A, double D, double inv_2s2, double* ratio) {
  const __m512d av = _mm512_set1_pd(A);
  const __m512d dv = _mm512_set1_pd(D);
  const __m512d sv = _mm512_set1_pd(inv_2s2);
  for (int k = 0; k < count; k += 8) {
    const __mmask8 m = lanes(count - k);
    const __m512d i = _mm512_sub_pd(_mm512_maskz_loadu_pd(m, sum_n + k), _mm512_maskz_loadu_pd(m, sum_n + count + k));
    const __m512d jj =
        _mm512_sub_pd(_mm512_maskz_loadu_pd(m, sum_nb + k), _mm512_maskz_loadu_pd(m, sum_nb + count + k));
    const __m512d t = _mm512_fnmadd_pd(_mm512_set1_pd(2.0), jj, i);
    const __m512d l = _mm512_mask_loadu_pd(_mm512_set1_pd(1.0), m, lambda + k);
    const __m512d x1 = _mm512_div_pd(_mm512_add_pd(dv, t), _mm512_add_pd(av, i));
    const __m512d x0 = _mm512_div_pd(_mm512_fmadd_pd(l, t, dv), _mm512_fmadd_pd(l, i, av));
    const __m512d r = _mm512_mul_pd(_mm512_mul_pd(_mm512_sub_pd(x0, x1), _mm512_add_pd(x0, x1)), sv);
    _mm512_mask_storeu_pd(ratio + k, m, r);
  }
}

POMNET_AVX512 double cell_logs_avx512(const double* a, int count, double floor, double ignored, double* out,
                                      double* factor, double* lambda) {
  const __m512d f = _mm512_set1_pd(floor);
  const __m512d one = _mm512_set1_pd(1.0);
  const __m512d zero = _mm512_setzero_pd();
  __m512d sum = zero;
  for (int k = 0; k < count; k += 8) {
    const __mmask8 m = lanes(count - k);
    const __m512d v = _mm512_mask_loadu_pd(one, m, a + k);
    const __mmask8 kept = _mm512_cmp_pd_mask(v, _mm512_set1_pd(ignored), _CMP_LE_OQ);
    const __m512d l = _mm512_maskz_mov_pd(kept, _mm512_max_pd(log8(v), f));
    const __m512d inverse = _mm512_div_pd(one, v);
    _mm512_mask_storeu_pd(out + k, m, l);
    _mm512_mask_storeu_pd(out + count + k, m, _mm512_sub_pd(zero, l));
    _mm512_mask_storeu_pd(factor + k, m, _mm512_mask_mov_pd(one, kept, v));
    _mm512_mask_storeu_pd(factor + count + k, m, _mm512_mask_mov_pd(one, kept, inverse));
    _mm512_mask_storeu_pd(lambda + k, m, _mm512_sub_pd(one, inverse));
    sum = _mm512_mask_add_pd(sum, m, sum, l);
  }
  return _mm512_reduce_add_pd(sum);
}

POMNET_AVX512 double update_absence_avx512(double* a, const double* t, int count, double s) {
  const __m512d sv = _mm512_set1_pd(s);
  const __m512d rest = _mm512_set1_pd(1 - s);
  const __m512d one = _mm512_set1_pd(1.0);
  __m512d e = _mm512_setzero_pd();
  for (int k = 0; k < count; k += 8) {
    const __mmask8 m = lanes(count - k);
    const __m512d old_a = _mm512_maskz_loadu_pd(m, a + k);
    const __m512d x = exp8(_mm512_maskz_loadu_pd(m, t + k));
    const __m512d np = _mm512_fmadd_pd(sv, old_a, _mm512_div_pd(rest, _mm512_add_pd(one, x)));
    const __m512d change = _mm512_abs_pd(_mm512_sub_pd(old_a, np));
    e = _mm512_mask_max_pd(e, m, e, change);
    _mm512_mask_storeu_pd(a + k, m, np);
  }
  return _mm512_reduce_max_pd(e);
}

POMNET_AVX512 void exp_avx512(const double* v, double* out, int count) {
  for (int k = 0; k < count; k += 8) {
    const __mmask8 m = lanes(count - k);
    _mm512_mask_storeu_pd(out + k, m, exp8(_mm512_maskz_loadu_pd(m, v + k)));
  }
}

}  // namespace

const Kernels* avx512_kernels(bool& compiled) {
  compiled = true;
  static const Kernels kernels{&sweep_avx512, &log_ratios_avx512, &cell_logs_avx512, &update_absence_avx512,
                               &exp_avx512};
  static const bool supported = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
                                __builtin_cpu_supports("avx512vl");
  return supported ? &kernels : nullptr;
}

#pragma GCC diagnostic pop

#else

const Kernels* avx512_kernels(bool& compiled) {
  compiled = false;
  return nullptr;
}

#endif

}  // namespace pomnet::pom::detail
