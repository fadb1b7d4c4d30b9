// AVX2/FMA kernels of the fast solver. Only functions carrying the target
// attribute use AVX2 instructions, so the library stays runnable on any x86-64
// (and builds elsewhere); avx2_kernels() checks the CPU at run time.
#include "kernels.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define POMNET_HAVE_AVX2_KERNELS 1
#endif

namespace pomnet::pom::detail {

#ifdef POMNET_HAVE_AVX2_KERNELS
namespace {

#define POMNET_AVX2 __attribute__((target("avx2,fma")))

// Single-precision exp of 8 lanes: 2^n * p(r), n = round(x / ln 2),
// r = x - n ln 2 (two-part ln 2), p a degree-6 polynomial; relative error
// about 2e-7 over [-87, 88]. Below -87 it returns ~1e-38 instead of 0 (the
// sums it feeds never notice).
POMNET_AVX2 inline __m256 exp8(__m256 x) {
  x = _mm256_max_ps(x, _mm256_set1_ps(-87.0f));
  x = _mm256_min_ps(x, _mm256_set1_ps(88.0f));
  const __m256 n = _mm256_round_ps(_mm256_mul_ps(x, _mm256_set1_ps(1.44269504088896341f)),
                                   _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  __m256 r = _mm256_fnmadd_ps(n, _mm256_set1_ps(0.693359375f), x);
  r = _mm256_fnmadd_ps(n, _mm256_set1_ps(-2.12194440e-4f), r);
  __m256 p = _mm256_set1_ps(1.9875691500e-4f);
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(1.3981999507e-3f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(8.3334519073e-3f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(4.1665795894e-2f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(1.6666665459e-1f));
  p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(5.0000001201e-1f));
  p = _mm256_fmadd_ps(p, _mm256_mul_ps(r, r), _mm256_add_ps(r, _mm256_set1_ps(1.0f)));
  const __m256i e = _mm256_slli_epi32(_mm256_add_epi32(_mm256_cvtps_epi32(n), _mm256_set1_epi32(127)), 23);
  return _mm256_mul_ps(p, _mm256_castsi256_ps(e));
}

POMNET_AVX2 void row_span_avx2(const double* col, const float* b, double* pn, double* pnb, int x0,
                               int x1) {
  for (int x = x0; x < x1; x += 8) {
    const __m128 lo = _mm256_cvtpd_ps(_mm256_loadu_pd(col + x));
    const __m128 hi = _mm256_cvtpd_ps(_mm256_loadu_pd(col + x + 4));
    const __m256 n = exp8(_mm256_set_m128(hi, lo));
    const __m256 nb = _mm256_mul_ps(n, _mm256_loadu_ps(b + x));
    const __m256d n_lo = _mm256_cvtps_pd(_mm256_castps256_ps128(n));
    const __m256d n_hi = _mm256_cvtps_pd(_mm256_extractf128_ps(n, 1));
    const __m256d nb_lo = _mm256_cvtps_pd(_mm256_castps256_ps128(nb));
    const __m256d nb_hi = _mm256_cvtps_pd(_mm256_extractf128_ps(nb, 1));
    _mm256_storeu_pd(pn + x, _mm256_add_pd(_mm256_loadu_pd(pn + x), n_lo));
    _mm256_storeu_pd(pn + x + 4, _mm256_add_pd(_mm256_loadu_pd(pn + x + 4), n_hi));
    _mm256_storeu_pd(pnb + x, _mm256_add_pd(_mm256_loadu_pd(pnb + x), nb_lo));
    _mm256_storeu_pd(pnb + x + 4, _mm256_add_pd(_mm256_loadu_pd(pnb + x + 4), nb_hi));
  }
}

POMNET_AVX2 void add_avx2(double* col, int x0, int x1, double v) {
  const __m256d vv = _mm256_set1_pd(v);
  int x = x0;
  for (; x + 3 <= x1; x += 4) _mm256_storeu_pd(col + x, _mm256_add_pd(_mm256_loadu_pd(col + x), vv));
  for (; x <= x1; ++x) col[x] += v;
}

POMNET_AVX2 void sum2_avx2(const double* pn, const double* pnb, int x0, int x1, double* s) {
  __m256d a = _mm256_setzero_pd();
  __m256d c = _mm256_setzero_pd();
  int x = x0;
  for (; x + 3 <= x1; x += 4) {
    a = _mm256_add_pd(a, _mm256_loadu_pd(pn + x));
    c = _mm256_add_pd(c, _mm256_loadu_pd(pnb + x));
  }
  alignas(32) double ta[4];
  alignas(32) double tc[4];
  _mm256_store_pd(ta, a);
  _mm256_store_pd(tc, c);
  double sa = (ta[0] + ta[1]) + (ta[2] + ta[3]);
  double sc = (tc[0] + tc[1]) + (tc[2] + tc[3]);
  for (; x <= x1; ++x) {
    sa += pn[x];
    sc += pnb[x];
  }
  s[0] = sa;
  s[1] = sc;
}

}  // namespace

const Kernels* avx2_kernels() {
  static const Kernels kernels{&row_span_avx2, &add_avx2, &sum2_avx2};
  static const bool supported = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return supported ? &kernels : nullptr;
}

#else

const Kernels* avx2_kernels() { return nullptr; }

#endif

}  // namespace pomnet::pom::detail
