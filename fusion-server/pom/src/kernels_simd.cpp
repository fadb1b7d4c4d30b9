// The fast solver's vector kernels, written once with Google Highway and
// compiled for every target this architecture can dispatch to at run time:
// AVX2 (with FMA) on x86-64, NEON and SVE on arm64. foreach_target.h includes this file once per target; each pass
// defines the kernels in that target's namespace, and the last (HWY_ONCE)
// pass the table that vector_kernels() reads.
//
// AVX-512 is left to the hand-written kernels_avx512.cpp, which stays ahead:
// this source's AVX-512 build (with the prefix scan of kernels_avx512.cpp, or
// with the run sums below) took 15-25 % more CPU time per frame on the
// 320x240 room (bench_pom, AMD Zen 5, alternating runs); the scan-free run
// sums made AVX2 1.3x faster and AVX-512 slower (its reads cost more than
// its scan).
//
// Same computation as the scalar kernels (kernels.hpp), in double precision
// throughout: exp and log are the polynomials of the original AVX-512
// kernels (a few units in the last place), built from plain vector ops so
// that every target computes the same thing. Vectors hold at most 8 doubles
// (CappedTag): the sweep plan is laid out in 8-column steps, which a target
// of N < 8 lanes walks as 8 / N vectors.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels_simd.cpp"
// x86: only AVX2 (SSSE3/SSE4 would only add compile time, AVX-512 see
// above; the static baseline, HWY_SCALAR there, is compiled but never used:
// the portable kernels are kernels_scalar.cpp).
// arm64: NEON and SVE of any vector length (SVE2 and the fixed-length SVE
// builds would add compile time, no speed: nothing here needs SVE2).
#ifndef HWY_DISABLED_TARGETS
#define HWY_DISABLED_TARGETS \
  (HWY_SSSE3 | HWY_SSE4 | HWY_AVX3 | HWY_AVX3_DL | HWY_SVE2 | HWY_SVE_256 | HWY_SVE2_128)
#endif
#if defined(__aarch64__) && defined(__linux__)
#include <sys/auxv.h>  // the CPU's SVE (see cpu_has)
#endif

#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include "kernels.hpp"

HWY_BEFORE_NAMESPACE();
namespace pomnet::pom::detail {
namespace HWY_NAMESPACE {
namespace {

#if HWY_TARGET != HWY_SCALAR
namespace hn = hwy::HWY_NAMESPACE;

using D = hn::CappedTag<double, 8>;
using DI = hn::RebindToSigned<D>;
using DU = hn::RebindToUnsigned<D>;
using V = hn::Vec<D>;

// exp: 2^n * p(r), n = round(x / ln 2), r = x - n ln 2 (two-part ln 2, |r|
// <= 0.347), p the Taylor polynomial of degree 12 (truncation ~2e-16
// relative). Below -700 it returns 0 (as std::exp nearly does: the sums
// never notice, and no denormals reach them); above 709 it saturates.
HWY_INLINE V exp_v(D d, V x) {
  const DI di;
  const auto keep = hn::Ge(x, hn::Set(d, -700.0));
  x = hn::Min(hn::Max(x, hn::Set(d, -700.0)), hn::Set(d, 709.0));
  const V n = hn::Round(hn::Mul(x, hn::Set(d, 1.4426950408889634074)));
  V r = hn::NegMulAdd(n, hn::Set(d, 6.93147180369123816490e-01), x);
  r = hn::NegMulAdd(n, hn::Set(d, 1.90821492927058770002e-10), r);
  V p = hn::Set(d, 1.0 / 479001600.0);
  p = hn::MulAdd(p, r, hn::Set(d, 1.0 / 39916800.0));
  p = hn::MulAdd(p, r, hn::Set(d, 1.0 / 3628800.0));
  p = hn::MulAdd(p, r, hn::Set(d, 1.0 / 362880.0));
  p = hn::MulAdd(p, r, hn::Set(d, 1.0 / 40320.0));
  p = hn::MulAdd(p, r, hn::Set(d, 1.0 / 5040.0));
  p = hn::MulAdd(p, r, hn::Set(d, 1.0 / 720.0));
  p = hn::MulAdd(p, r, hn::Set(d, 1.0 / 120.0));
  p = hn::MulAdd(p, r, hn::Set(d, 1.0 / 24.0));
  p = hn::MulAdd(p, r, hn::Set(d, 1.0 / 6.0));
  p = hn::MulAdd(p, r, hn::Set(d, 0.5));
  p = hn::MulAdd(p, r, hn::Set(d, 1.0));
  p = hn::MulAdd(p, r, hn::Set(d, 1.0));
  // 2^n for n in [-1010, 1023]: n + 2^52 + 2^51 holds n in its low bits.
  const V shift = hn::Set(d, 6755399441055744.0);
  const auto n_int = hn::Sub(hn::BitCast(di, hn::Add(n, shift)), hn::BitCast(di, shift));
  const V two_n = hn::BitCast(d, hn::ShiftLeft<52>(hn::Add(n_int, hn::Set(di, 1023))));
  return hn::IfThenElseZero(keep, hn::Mul(p, two_n));
}

// log of positive normal lanes: a = m 2^e with m in [sqrt(1/2), sqrt(2)),
// log m = 2 atanh(s), s = (m - 1) / (m + 1), |s| <= 0.172, series to s^19.
// (A subnormal or zero lane gives about -709 or less, which the one caller
// floors at -700 as it does the exact log.)
HWY_INLINE V log_v(D d, V a) {
  const DU du;
  const auto bits = hn::BitCast(du, a);
  V m = hn::BitCast(d, hn::Or(hn::And(bits, hn::Set(du, 0x000FFFFFFFFFFFFFull)), hn::Set(du, 0x3FF0000000000000ull)));
  // The biased exponent as 2^52 + it, exactly.
  V e = hn::Sub(hn::BitCast(d, hn::Or(hn::ShiftRight<52>(bits), hn::Set(du, 0x4330000000000000ull))),
                hn::Set(d, 4503599627370496.0 + 1023.0));
  const auto big = hn::Gt(m, hn::Set(d, 1.4142135623730951));
  m = hn::IfThenElse(big, hn::Mul(m, hn::Set(d, 0.5)), m);
  e = hn::IfThenElse(big, hn::Add(e, hn::Set(d, 1.0)), e);
  const V one = hn::Set(d, 1.0);
  const V s = hn::Div(hn::Sub(m, one), hn::Add(m, one));
  const V z = hn::Mul(s, s);
  V p = hn::Set(d, 1.0 / 19);
  p = hn::MulAdd(p, z, hn::Set(d, 1.0 / 17));
  p = hn::MulAdd(p, z, hn::Set(d, 1.0 / 15));
  p = hn::MulAdd(p, z, hn::Set(d, 1.0 / 13));
  p = hn::MulAdd(p, z, hn::Set(d, 1.0 / 11));
  p = hn::MulAdd(p, z, hn::Set(d, 1.0 / 9));
  p = hn::MulAdd(p, z, hn::Set(d, 1.0 / 7));
  p = hn::MulAdd(p, z, hn::Set(d, 1.0 / 5));
  p = hn::MulAdd(p, z, hn::Set(d, 1.0 / 3));
  // 2 s (1 + z p) = 2 s + 2 s z p
  const V two_s = hn::Add(s, s);
  const V lm = hn::MulAdd(hn::Mul(two_s, z), p, two_s);
  const V lo = hn::MulAdd(e, hn::Set(d, 1.90821492927058770002e-10), lm);
  return hn::MulAdd(e, hn::Set(d, 6.93147180369123816490e-01), lo);
}

// The sweep (see Kernels::sweep) with one change that saves the row's
// prefix scan: each run keeps, per lane, the running sums of p and q over
// its vectors so far (acc), and stores them at the vector's columns (s_p,
// s_q). For a column x of the run, the N stored values just before x (the
// lanes of x's vector below x, and those of the vector before at and above
// x's lane) add up to the run's sum of p over its columns before x; so an
// event's sum over [x0, x1) is the difference of two such windows, taken as
// soon as its run is swept (before the next run may overwrite a shared
// vector), with zeros stored in the N columns before the run's first vector.
// The sums are over the run only, which also keeps them small.

// One vector of a step: the N columns from xs (xs % N == 0, so the
// per-column arrays are aligned there); `lanes8` >> 8 * (xs % 8) holds its
// lanes' segments (see SweepPlan). Partial: only the columns in [x0, x1)
// change n and the bases and add to the sums.
#if HWY_TARGET == HWY_AVX2
// AVX2 permutes doubles as pairs of 32-bit lanes, and Highway's 64-bit
// indices would be converted at every use: the 8 patterns of 4 lanes' segments
// (bit i - 1 set when lane i's follows lane i - 1's), as 32-bit indices.
struct PatternIndices {
  alignas(32) std::int32_t idx[8][8];
};
constexpr PatternIndices make_pattern_indices() {
  PatternIndices t{};
  for (int p = 0; p < 8; ++p) {
    int rel = 0;
    for (int lane = 0; lane < 4; ++lane) {
      if (lane > 0) rel += (p >> (lane - 1)) & 1;
      t.idx[p][2 * lane] = 2 * rel;
      t.idx[p][2 * lane + 1] = 2 * rel + 1;
    }
  }
  return t;
}
constexpr PatternIndices kPatternIndices = make_pattern_indices();
#endif

template <bool Partial, bool Checked, bool Masked>
HWY_INLINE void sweep_vector(D d, const ExactN& exact, const double* factor, std::uint64_t lanes8, unsigned breaks,
                             int xs,
                             const double* cb, const double* cm, V yv, int y, int x0, int x1, double* n,
                             double* base, double* basenb, double* s_p, double* s_q, V& acc_p, V& acc_q) {
  const DU du;
  const V old_n = hn::Load(d, n + xs);
  const V old_b = hn::Load(d, base + xs);
  const V old_bnb = hn::Load(d, basenb + xs);
  const V c = hn::LoadU(d, cb + xs);
  const V rows = Masked ? hn::LoadU(d, cm + xs) : yv;
  // P_y and Q_y: the prefixes of the rows above, before this row's change.
  V p = hn::MulAdd(old_n, rows, old_b);
  V q = hn::MulAdd(old_n, c, old_bnb);
  // The columns' factors: the lanes' segments are consecutive from the
  // first lane's (a column has one segment, and segments are runs of
  // columns), so a permutation of the N values from there.
  const std::uint64_t first = lanes8 & 0xFF;
#if HWY_TARGET == HWY_AVX2
  const hn::Repartition<float, D> df;
  const hn::RebindToSigned<decltype(df)> di32;
  const auto idx = hn::IndicesFromVec(df, hn::Load(di32, kPatternIndices.idx[(breaks >> 1) & 7]));
  const V f = hn::BitCast(d, hn::TableLookupLanes(hn::BitCast(df, hn::LoadU(d, factor + first)), idx));
#else
  (void)breaks;
  const auto seg = hn::And(hn::Shr(hn::Set(du, lanes8), hn::ShiftLeft<3>(hn::Iota(du, 0))), hn::Set(du, 0xFF));
  const auto rel = hn::BitCast(DI(), hn::Sub(seg, hn::Set(du, first)));
  const V f = hn::TableLookupLanes(hn::LoadU(d, factor + first), hn::IndicesFromVec(d, rel));
#endif
  V m = hn::Mul(old_n, f);
  const V col = hn::Iota(d, static_cast<double>(xs));
  const auto in_run = hn::And(hn::Ge(col, hn::Set(d, x0)), hn::Lt(col, hn::Set(d, x1)));
  if constexpr (Checked) {
    const V deep_n = hn::Set(d, kDeepN);
    auto deep = hn::Not(hn::And(hn::Ge(old_n, deep_n), hn::Ge(m, deep_n)));
    if constexpr (Partial) deep = hn::And(deep, in_run);
    if (!hn::AllFalse(d, deep)) {
      HWY_ALIGN double mv[8];
      HWY_ALIGN double nv[8];
      hn::Store(m, d, mv);
      hn::Store(old_n, d, nv);
      const int count = static_cast<int>(hn::Lanes(d));
      for (int i = 0; i < count; ++i) {
        const int x = xs + i;
        if (x >= x0 && x < x1 && !(nv[i] >= kDeepN && mv[i] >= kDeepN)) mv[i] = exact.at(exact.ctx, x, y);
      }
      m = hn::Load(d, mv);
    }
  }
  // The bases keep P_y and Q_y with the new n: base + m y = P_y.
  V b = hn::NegMulAdd(m, rows, p);
  V bnb = hn::NegMulAdd(m, c, q);
  if constexpr (Partial) {
    m = hn::IfThenElse(in_run, m, old_n);
    b = hn::IfThenElse(in_run, b, old_b);
    bnb = hn::IfThenElse(in_run, bnb, old_bnb);
    p = hn::IfThenElseZero(in_run, p);
    q = hn::IfThenElseZero(in_run, q);
  }
  hn::Store(m, d, n + xs);
  hn::Store(b, d, base + xs);
  hn::Store(bnb, d, basenb + xs);
  acc_p = hn::Add(acc_p, p);
  acc_q = hn::Add(acc_q, q);
  hn::Store(acc_p, d, s_p + xs);
  hn::Store(acc_q, d, s_q + xs);
}

// One 8-column step from x (a multiple of 8), as 8 / N vectors.
template <bool Partial, bool Checked, bool Masked>
HWY_INLINE void sweep_step(D d, const SweepPlan& plan, const ExactN& exact, int step, int x, const double* cb,
                           const double* cm, V yv, int y, int x0, int x1, double* n, double* base, double* basenb,
                           double* s_p, double* s_q, V& acc_p, V& acc_q) {
  const double* factor = plan.factor + plan.step_base[step];
  const std::uint64_t lanes8 = plan.step_lanes[step];
  const unsigned breaks = plan.step_breaks[step];
  const int lanes = static_cast<int>(hn::Lanes(d));
  for (int j = 0; j < 8; j += lanes) {
    sweep_vector<Partial, Checked, Masked>(d, exact, factor, lanes8 >> (8 * j), breaks >> j, x + j, cb, cm, yv, y, x0, x1, n, base,
                                           basenb, s_p, s_q, acc_p, acc_q);
  }
}

// The N stored values before column x, from the two whole vectors that
// hold them (a load that matches its store: one that straddled two of the
// run's recent stores would wait for both to retire).
#if HWY_HAVE_SCALABLE
HWY_INLINE V window(D d, const double* s, int x) {
  const int lanes = static_cast<int>(hn::Lanes(d));
  const int at = x & -lanes;
  return hn::IfThenElse(hn::FirstN(d, static_cast<size_t>(x - at)), hn::Load(d, s + at), hn::Load(d, s + at - lanes));
}
#else
// FirstN(r) for each r < N, as vectors: a load, not a compare of a broadcast.
struct FirstLanes {
  alignas(64) std::uint64_t bits[8][8];
};
constexpr FirstLanes make_first_lanes() {
  FirstLanes t{};
  for (int r = 0; r < 8; ++r) {
    for (int i = 0; i < r; ++i) t.bits[r][i] = ~std::uint64_t{0};
  }
  return t;
}
constexpr FirstLanes kFirstLanes = make_first_lanes();

HWY_INLINE V window(D d, const double* s, int x) {
  constexpr int lanes = static_cast<int>(hn::MaxLanes(D()));
  const int at = x & -lanes;
  const auto first = hn::MaskFromVec(hn::BitCast(d, hn::Load(DU(), kFirstLanes.bits[x - at])));
  return hn::IfThenElse(first, hn::Load(d, s + at), hn::Load(d, s + at - lanes));
}
#endif

template <bool Checked, bool Masked>
HWY_NOINLINE void sweep_rows(const SweepPlan& plan_in, const ExactN& exact, double* n, double* base, double* basenb,
                             double* ip, double* iq, double* sum_n, double* sum_nb) {
  const D d;
  const int lanes = static_cast<int>(hn::Lanes(d));
  // (By value: the stores below could alias the caller's struct, which would
  // then be read again at every step.)
  const SweepPlan plan = plan_in;
  // The run sums at column x: s_p[x], s_q[x], 64-byte aligned at x % 8 == 0,
  // with room for 8 columns before 0 (ip + 1 is aligned; see Kernels::sweep).
  double* s_p = ip + 9;
  double* s_q = iq + 9;
  for (int r = 0; r < plan.row_count; ++r) {
    const SweepRow row = plan.rows[r];
    const int y = row.y;
    const V yv = hn::Set(d, static_cast<double>(y));
    for (int i = row.run0; i < row.run1; ++i) {
      const SweepRun run = plan.runs[i];
      const int x0 = run.x0;
      const int x1 = run.x1;
      const double* cb = plan.cb + run.cb - x0;  // at column x: cb + x (see SweepRun)
      const double* cm = Masked ? plan.cm + run.cb - x0 : nullptr;  // likewise
      // Steps at columns x % 8 == 0, where the arrays are 64-byte aligned: a
      // partial first step from below x0, whole steps, a partial last one.
      int x = x0 & ~7;
      hn::Store(hn::Zero(d), d, s_p + x - lanes);
      hn::Store(hn::Zero(d), d, s_q + x - lanes);
      V acc_p = hn::Zero(d);
      V acc_q = hn::Zero(d);
      int step = run.step0;
      if (x < x0) {
        sweep_step<true, Checked, Masked>(d, plan, exact, step++, x, cb, cm, yv, y, x0, x1, n, base, basenb, s_p, s_q,
                                          acc_p, acc_q);
        x += 8;
      }
      for (; x + 8 <= x1; x += 8) {
        sweep_step<false, Checked, Masked>(d, plan, exact, step++, x, cb, cm, yv, y, x0, x1, n, base, basenb, s_p,
                                           s_q, acc_p, acc_q);
      }
      if (x < x1) {
        sweep_step<true, Checked, Masked>(d, plan, exact, step, x, cb, cm, yv, y, x0, x1, n, base, basenb, s_p, s_q,
                                          acc_p, acc_q);
      }
      for (int e = run.read0; e < run.read1; ++e) {
        const SumRead rd = plan.reads[e];
        sum_n[rd.slot] = hn::GetLane(hn::SumOfLanes(d, hn::Sub(window(d, s_p, rd.x1), window(d, s_p, rd.x0))));
        sum_nb[rd.slot] = hn::GetLane(hn::SumOfLanes(d, hn::Sub(window(d, s_q, rd.x1), window(d, s_q, rd.x0))));
      }
    }
  }
}

void sweep(const SweepPlan& plan, const ExactN& exact, double* n, double* base, double* basenb, double* ip,
           double* iq, double* sum_n, double* sum_nb) {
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

HWY_INLINE V ratio_of(D d, V i, V jj, V l, V av, V dv, V sv) {
  const V t = hn::NegMulAdd(hn::Set(d, 2.0), jj, i);
  const V x1 = hn::Div(hn::Add(dv, t), hn::Add(av, i));
  const V x0 = hn::Div(hn::MulAdd(l, t, dv), hn::MulAdd(l, i, av));
  return hn::Mul(hn::Mul(hn::Sub(x0, x1), hn::Add(x0, x1)), sv);
}

void log_ratios(int count, const double* sum_n, const double* sum_nb, const double* lambda, double A, double D_,
                double inv_2s2, double* ratio) {
  const D d;
  const int lanes = static_cast<int>(hn::Lanes(d));
  const V av = hn::Set(d, A);
  const V dv = hn::Set(d, D_);
  const V sv = hn::Set(d, inv_2s2);
  int k = 0;
  for (; k + lanes <= count; k += lanes) {
    const V i = hn::Sub(hn::LoadU(d, sum_n + k), hn::LoadU(d, sum_n + count + k));
    const V jj = hn::Sub(hn::LoadU(d, sum_nb + k), hn::LoadU(d, sum_nb + count + k));
    hn::StoreU(ratio_of(d, i, jj, hn::LoadU(d, lambda + k), av, dv, sv), d, ratio + k);
  }
  if (k < count) {
    const auto m = hn::FirstN(d, static_cast<size_t>(count - k));
    const V i = hn::Sub(hn::MaskedLoad(m, d, sum_n + k), hn::MaskedLoad(m, d, sum_n + count + k));
    const V jj = hn::Sub(hn::MaskedLoad(m, d, sum_nb + k), hn::MaskedLoad(m, d, sum_nb + count + k));
    const V l = hn::IfThenElse(m, hn::MaskedLoad(m, d, lambda + k), hn::Set(d, 1.0));
    hn::BlendedStore(ratio_of(d, i, jj, l, av, dv, sv), m, d, ratio + k);
  }
}

// cell_logs of the lanes of a from k; Whole: all lanes lie before count,
// else the first `rest` do and the others are neither read nor written.
// Returns the lanes' logs (0 past count).
template <bool Whole>
HWY_INLINE V cell_logs_vector(D d, const double* a, int k, int count, int rest, V f, V ign, double* out,
                              double* factor, double* lambda) {
  const V one = hn::Set(d, 1.0);
  const auto m = hn::FirstN(d, static_cast<size_t>(rest));
  const V v = Whole ? hn::LoadU(d, a + k) : hn::IfThenElse(m, hn::MaskedLoad(m, d, a + k), one);
  const auto kept = hn::Le(v, ign);
  const V l = hn::IfThenElseZero(kept, hn::Max(log_v(d, v), f));
  const V inverse = hn::Div(one, v);
  if constexpr (Whole) {
    hn::StoreU(l, d, out + k);
    hn::StoreU(hn::Neg(l), d, out + count + k);
    hn::StoreU(hn::IfThenElse(kept, v, one), d, factor + k);
    hn::StoreU(hn::IfThenElse(kept, inverse, one), d, factor + count + k);
    hn::StoreU(hn::Sub(one, inverse), d, lambda + k);
  } else {
    hn::BlendedStore(l, m, d, out + k);
    hn::BlendedStore(hn::Neg(l), m, d, out + count + k);
    hn::BlendedStore(hn::IfThenElse(kept, v, one), m, d, factor + k);
    hn::BlendedStore(hn::IfThenElse(kept, inverse, one), m, d, factor + count + k);
    hn::BlendedStore(hn::Sub(one, inverse), m, d, lambda + k);
  }
  // Lanes past count hold a = 1: log 0, or 0 when left out.
  return l;
}

double cell_logs(const double* a, int count, double floor, double ignored, double* out, double* factor,
                 double* lambda) {
  const D d;
  const int lanes = static_cast<int>(hn::Lanes(d));
  const V f = hn::Set(d, floor);
  const V ign = hn::Set(d, ignored);
  V sum = hn::Zero(d);
  int k = 0;
  for (; k + lanes <= count; k += lanes) {
    sum = hn::Add(sum, cell_logs_vector<true>(d, a, k, count, lanes, f, ign, out, factor, lambda));
  }
  if (k < count) sum = hn::Add(sum, cell_logs_vector<false>(d, a, k, count, count - k, f, ign, out, factor, lambda));
  return hn::GetLane(hn::SumOfLanes(d, sum));
}

double update_absence(double* a, const double* t, int count, double s) {
  const D d;
  const int lanes = static_cast<int>(hn::Lanes(d));
  const V sv = hn::Set(d, s);
  const V rest = hn::Set(d, 1 - s);
  const V one = hn::Set(d, 1.0);
  V e = hn::Zero(d);
  int k = 0;
  for (; k + lanes <= count; k += lanes) {
    const V old_a = hn::LoadU(d, a + k);
    const V x = exp_v(d, hn::LoadU(d, t + k));
    const V np = hn::MulAdd(sv, old_a, hn::Div(rest, hn::Add(one, x)));
    e = hn::Max(e, hn::Abs(hn::Sub(old_a, np)));
    hn::StoreU(np, d, a + k);
  }
  if (k < count) {
    const auto m = hn::FirstN(d, static_cast<size_t>(count - k));
    const V old_a = hn::MaskedLoad(m, d, a + k);
    const V x = exp_v(d, hn::MaskedLoad(m, d, t + k));
    const V np = hn::MulAdd(sv, old_a, hn::Div(rest, hn::Add(one, x)));
    e = hn::IfThenElse(m, hn::Max(e, hn::Abs(hn::Sub(old_a, np))), e);
    hn::BlendedStore(np, m, d, a + k);
  }
  return hn::GetLane(hn::MaxOfLanes(d, e));
}

void exp_kernel(const double* v, double* out, int count) {
  const D d;
  const int lanes = static_cast<int>(hn::Lanes(d));
  int k = 0;
  for (; k + lanes <= count; k += lanes) hn::StoreU(exp_v(d, hn::LoadU(d, v + k)), d, out + k);
  if (k < count) {
    const auto m = hn::FirstN(d, static_cast<size_t>(count - k));
    hn::BlendedStore(exp_v(d, hn::MaskedLoad(m, d, v + k)), m, d, out + k);
  }
}

#endif  // HWY_TARGET != HWY_SCALAR

}  // namespace

// This target's kernels (nullptr for the scalar baseline, which
// kernels_scalar.cpp serves).
const Kernels* target_kernels() {
#if HWY_TARGET != HWY_SCALAR
  static const Kernels kernels{&sweep, &log_ratios, &cell_logs, &update_absence, &exp_kernel};
  return &kernels;
#else
  return nullptr;
#endif
}

}  // namespace HWY_NAMESPACE
}  // namespace pomnet::pom::detail
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace pomnet::pom::detail {

namespace {

// Whether the CPU (and OS) runs a target's code: what Highway's
// SupportedTargets() says, asked directly, since that lives in libhwy.so,
// whose start-up timer calibration costs every process ~60 ms (libhwy
// 1.0.3); the kernels need Highway's headers only. AVX2: the features
// Highway's AVX2 code is compiled for.
bool cpu_has(KernelTarget target) {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  if (target == KernelTarget::avx2) {
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") && __builtin_cpu_supports("bmi") &&
           __builtin_cpu_supports("bmi2") && __builtin_cpu_supports("f16c");
  }
#elif defined(__aarch64__)
  if (target == KernelTarget::neon) return true;  // every arm64 CPU
#if defined(__linux__) && defined(HWCAP_SVE)
  if (target == KernelTarget::sve) return (getauxval(AT_HWCAP) & HWCAP_SVE) != 0;
#endif
#endif
  (void)target;
  return false;
}

// The targets this build has kernels for.
struct Compiled {
  KernelTarget target;
  const Kernels* (*kernels)();
};

constexpr Compiled kCompiled[] = {
#if HWY_TARGETS & HWY_AVX2
    {KernelTarget::avx2, &N_AVX2::target_kernels},
#endif
#if HWY_TARGETS & HWY_SVE
    {KernelTarget::sve, &N_SVE::target_kernels},
#endif
#if HWY_TARGETS & HWY_NEON
    {KernelTarget::neon, &N_NEON::target_kernels},
#endif
    {KernelTarget::scalar, nullptr},
};

}  // namespace

const Kernels* vector_kernels(KernelTarget target, bool& compiled) {
  compiled = false;
  for (const Compiled& c : kCompiled) {
    if (c.target != target || c.kernels == nullptr) continue;
    compiled = true;
    if (cpu_has(target)) return c.kernels();
  }
  return nullptr;
}

}  // namespace pomnet::pom::detail
#endif  // HWY_ONCE
