// AVX2+FMA builds of the kernels in kernels.hpp; callers check detail::cpu_has_avx2_fma() first.
#include "kernels.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "hmmotion/core/detail/exp_avx2.hpp"
#include "hmmotion/core/fast_exp.hpp"
#include "lanes_avx2.hpp"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>

namespace hmmotion::hmm::kernels {

namespace {
// lanes [0, n) of v into out (n in 1..4), by 128- and 64-bit stores (a masked store is slow on AMD cores)
__attribute__((target("avx2,fma"))) inline void store_head(double* out, __m256d v, Index n) {
  if (n >= 4) {
    _mm256_storeu_pd(out, v);
    return;
  }
  const __m128d lo = _mm256_castpd256_pd128(v);
  if (n == 1) {
    _mm_store_sd(out, lo);
    return;
  }
  _mm_storeu_pd(out, lo);
  if (n == 3) _mm_store_sd(out + 2, _mm256_extractf128_pd(v, 1));
}
}  // namespace

__attribute__((target("avx2,fma"))) void diag_emissions_states_avx2(const double* x, Index d, const double* mu_t,
                                                                    const double* hp_t, const double* ln, Index kp,
                                                                    Index k0, Index k1, double* out) {
  // four states per vector: sum_j (x_j - mu_ij)^2 hp_ij, two accumulators over the dimensions
  for (Index i = k0; i < k1; i += 4) {
    __m256d a0 = _mm256_setzero_pd(), a1 = _mm256_setzero_pd();
    Index j = 0;
    for (; j + 1 < d; j += 2) {
      const __m256d e0 = _mm256_sub_pd(_mm256_set1_pd(x[j]), _mm256_loadu_pd(mu_t + j * kp + i));
      const __m256d e1 = _mm256_sub_pd(_mm256_set1_pd(x[j + 1]), _mm256_loadu_pd(mu_t + (j + 1) * kp + i));
      a0 = _mm256_fmadd_pd(_mm256_mul_pd(e0, e0), _mm256_loadu_pd(hp_t + j * kp + i), a0);
      a1 = _mm256_fmadd_pd(_mm256_mul_pd(e1, e1), _mm256_loadu_pd(hp_t + (j + 1) * kp + i), a1);
    }
    if (j < d) {
      const __m256d e0 = _mm256_sub_pd(_mm256_set1_pd(x[j]), _mm256_loadu_pd(mu_t + j * kp + i));
      a0 = _mm256_fmadd_pd(_mm256_mul_pd(e0, e0), _mm256_loadu_pd(hp_t + j * kp + i), a0);
    }
    store_head(out + i, _mm256_sub_pd(_mm256_loadu_pd(ln + i), _mm256_add_pd(a0, a1)), k1 - i);
  }
}

namespace {
// DN > 0: the dimension known at compile time (every loop unrolled, the z_q chains interleaved)
template <int DN>
__attribute__((target("avx2,fma"))) inline void full_states(const double* x, Index d_rt, const double* mu_t,
                                                            const double* u_t, const double* ln, Index kp, Index k0,
                                                            Index k1, double* out) {
  const Index d = DN > 0 ? DN : d_rt;
  for (Index i = k0; i < k1; i += 4) {
    __m256d e[DN > 0 ? DN : 16];
    for (Index p = 0; p < d; ++p) e[p] = _mm256_sub_pd(_mm256_set1_pd(x[p]), _mm256_loadu_pd(mu_t + p * kp + i));
    const double* u = u_t + i;
    __m256d s0 = _mm256_setzero_pd(), s1 = _mm256_setzero_pd();
    for (Index q = 0; q < d; ++q) {
      __m256d z0 = _mm256_mul_pd(e[0], _mm256_loadu_pd(u)), z1 = _mm256_setzero_pd();
      u += kp;
      Index p = 1;
      for (; p + 1 <= q; p += 2) {
        z0 = _mm256_fmadd_pd(e[p], _mm256_loadu_pd(u), z0);
        z1 = _mm256_fmadd_pd(e[p + 1], _mm256_loadu_pd(u + kp), z1);
        u += 2 * kp;
      }
      if (p <= q) {
        z0 = _mm256_fmadd_pd(e[p], _mm256_loadu_pd(u), z0);
        u += kp;
      }
      const __m256d z = _mm256_add_pd(z0, z1);
      if (q & 1)
        s1 = _mm256_fmadd_pd(z, z, s1);
      else
        s0 = _mm256_fmadd_pd(z, z, s0);
    }
    const __m256d half = _mm256_set1_pd(0.5);
    store_head(out + i, _mm256_fnmadd_pd(half, _mm256_add_pd(s0, s1), _mm256_loadu_pd(ln + i)), k1 - i);
  }
}
}  // namespace

__attribute__((target("avx2,fma"))) void full_emissions_states_avx2(const double* x, Index d, const double* mu_t,
                                                                    const double* u_t, const double* ln, Index kp,
                                                                    Index k0, Index k1, double* out) {
  // four states per vector: e = x - mu, z_q = sum_{p <= q} e_p U(p, q), log N = log_norm - |z|^2 / 2
  switch (d) {
    case 2: return full_states<2>(x, d, mu_t, u_t, ln, kp, k0, k1, out);
    case 3: return full_states<3>(x, d, mu_t, u_t, ln, kp, k0, k1, out);
    case 4: return full_states<4>(x, d, mu_t, u_t, ln, kp, k0, k1, out);
    case 6: return full_states<6>(x, d, mu_t, u_t, ln, kp, k0, k1, out);
    default: return full_states<0>(x, d, mu_t, u_t, ln, kp, k0, k1, out);
  }
}

__attribute__((target("avx2,fma"))) void moments_avx2(const double* v, Index ld, Index lo, Index hi, const double* g,
                                                      double w, double* occ, double* m) {
  for (Index k = lo; k < hi; ++k) {
    const double gk = w * g[k];
    if (gk == 0.0) continue;
    occ[k] += gk;
    const __m256d gv = _mm256_set1_pd(gk);
    double* mk = m + k * ld;
    for (Index j = 0; j < ld; j += 4)
      _mm256_storeu_pd(mk + j, _mm256_fmadd_pd(gv, _mm256_loadu_pd(v + j), _mm256_loadu_pd(mk + j)));
  }
}

namespace {
// ln x for positive normal x: x = 2^e f with f in [sqrt(1/2), sqrt(2)), ln f = 2 atanh(z), z = (f - 1) / (f + 1),
// |z| <= 0.1716, by its series to z^21 (truncation below 1e-19 relative); ln 2 in two parts
__attribute__((target("avx2,fma"))) inline __m256d log_positive(__m256d x) {
  const __m256i bits = _mm256_castpd_si256(x);
  const __m256i exp_bits = _mm256_srli_epi64(bits, 52);
  __m256d f = _mm256_castsi256_pd(_mm256_or_si256(_mm256_and_si256(bits, _mm256_set1_epi64x(0x000FFFFFFFFFFFFFLL)),
                                                  _mm256_set1_epi64x(0x3FF0000000000000LL)));
  // the exponent as a double: its bits under 2^52's, minus 2^52
  const __m256d two52 = _mm256_set1_pd(4503599627370496.0);
  __m256d e = _mm256_sub_pd(_mm256_castsi256_pd(_mm256_or_si256(exp_bits, _mm256_castpd_si256(two52))), two52);
  e = _mm256_sub_pd(e, _mm256_set1_pd(1023.0));
  const __m256d big = _mm256_cmp_pd(f, _mm256_set1_pd(1.4142135623730950488), _CMP_GT_OQ);
  f = _mm256_blendv_pd(f, _mm256_mul_pd(f, _mm256_set1_pd(0.5)), big);
  e = _mm256_add_pd(e, _mm256_and_pd(big, _mm256_set1_pd(1.0)));
  const __m256d one = _mm256_set1_pd(1.0);
  const __m256d z = _mm256_div_pd(_mm256_sub_pd(f, one), _mm256_add_pd(f, one));
  const __m256d z2 = _mm256_mul_pd(z, z), z4 = _mm256_mul_pd(z2, z2), z8 = _mm256_mul_pd(z4, z4);
  // sum_n z2^n / (2n + 1), n <= 10, by Estrin's scheme (a short dependency chain)
#define HMMOTION_C(n) _mm256_set1_pd(1.0 / (2 * (n) + 1))
  const __m256d p01 = _mm256_fmadd_pd(HMMOTION_C(1), z2, HMMOTION_C(0)),
                p23 = _mm256_fmadd_pd(HMMOTION_C(3), z2, HMMOTION_C(2));
  const __m256d p45 = _mm256_fmadd_pd(HMMOTION_C(5), z2, HMMOTION_C(4)),
                p67 = _mm256_fmadd_pd(HMMOTION_C(7), z2, HMMOTION_C(6));
  const __m256d p89 = _mm256_fmadd_pd(HMMOTION_C(9), z2, HMMOTION_C(8));
  const __m256d q0 = _mm256_fmadd_pd(p23, z4, p01), q1 = _mm256_fmadd_pd(p67, z4, p45);
  const __m256d q2 = _mm256_fmadd_pd(HMMOTION_C(10), z4, p89);
  const __m256d p = _mm256_fmadd_pd(_mm256_fmadd_pd(q2, z8, q1), z8, q0);
#undef HMMOTION_C
  const __m256d lnf = _mm256_mul_pd(_mm256_add_pd(z, z), p);
  return _mm256_fmadd_pd(e, _mm256_set1_pd(hmmotion::detail::kLn2Hi),
                         _mm256_fmadd_pd(e, _mm256_set1_pd(hmmotion::detail::kLn2Lo), lnf));
}
}  // namespace

namespace {
// NW > 0: the band's width known at compile time (the diagonals unrolled; for NW == 2 the larger term is
// e^0 and one exp per state remains)
template <int NW>
__attribute__((target("avx2,fma"))) double banded_log_forward(const double* lb, Index ldb, Index T, Index K,
                                                              const double* log_pi, const double* log_end,
                                                              const double* log_band, Index width_rt, Index blo,
                                                              Index kp, double* work) {
  const double ninf = -std::numeric_limits<double>::infinity();
  const Index width = NW > 0 ? NW : width_rt, bhi = width - 1 - blo;
  const Index mg = padded(blo > bhi ? blo : bhi), row = kp + 2 * mg;
  double* prev = work;
  double* cur = work + row;
  for (Index j = 0; j < 2 * row; ++j) work[j] = ninf;  // margins stay -inf
  // la_0 = log pi + lb_0 (Rabiner (1989) eq. 19)
  for (Index j = 0; j < K; ++j) cur[mg + j] = log_pi[j] + lb[j];
  const __m256d vninf = _mm256_set1_pd(ninf), one = _mm256_set1_pd(1.0);
  const __m256i lane = _mm256_set_epi64x(3, 2, 1, 0);
  const __m256i tail = _mm256_cmpgt_epi64(_mm256_set1_epi64x(K % 4 == 0 ? 4 : K % 4), lane);
  for (Index t = 1; t < T; ++t) {
    double* tmp = prev;
    prev = cur;
    cur = tmp;
    const double* lbt = lb + t * ldb;
    for (Index j = 0; j < kp; j += 4) {
      // log sum_o exp(v_o) with v_o = la_{t-1}(j - o) + log a(j - o, j), by the largest v_o
#define v(w) _mm256_add_pd(_mm256_loadu_pd(prev + mg + j - ((w) - blo)), _mm256_loadu_pd(log_band + (w) * kp + j))
      __m256d mx, s;
      if (NW == 2) {
        const __m256d v0 = v(0), v1 = v(1);
        mx = _mm256_max_pd(v0, v1);
        const __m256d mn = _mm256_min_pd(v0, v1);
        const __m256d live = _mm256_cmp_pd(mx, vninf, _CMP_GT_OQ);
        s = _mm256_add_pd(one, hmmotion::detail::exp_pd4(_mm256_sub_pd(mn, _mm256_and_pd(mx, live))));
      } else {
        mx = vninf;
        for (Index w = 0; w < width; ++w) mx = _mm256_max_pd(mx, v(w));
        const __m256d ms = _mm256_and_pd(mx, _mm256_cmp_pd(mx, vninf, _CMP_GT_OQ));  // 0 where no mass
        s = _mm256_setzero_pd();
        for (Index w = 0; w < width; ++w) s = _mm256_add_pd(s, hmmotion::detail::exp_pd4(_mm256_sub_pd(v(w), ms)));
      }
      // la_t(j) = lb_t(j) + m + log s (Rabiner (1989) eq. 20), s >= 1; -inf where no predecessor has mass
      const __m256d live = _mm256_cmp_pd(mx, vninf, _CMP_GT_OQ);
      const __m256d ls = log_positive(_mm256_blendv_pd(one, s, live));
      const __m256d lbv = j + 4 <= K ? _mm256_loadu_pd(lbt + j) : _mm256_maskload_pd(lbt + j, tail);
      const __m256d r = _mm256_add_pd(lbv, _mm256_add_pd(mx, ls));
      _mm256_storeu_pd(cur + mg + j, _mm256_blendv_pd(vninf, r, live));
#undef v
    }
  }
  // termination over the allowed end states
  double mx = ninf;
  for (Index j = 0; j < K; ++j) mx = cur[mg + j] + log_end[j] > mx ? cur[mg + j] + log_end[j] : mx;
  if (!(mx > ninf)) return mx;
  double s = 0.0;
  for (Index j = 0; j < K; ++j) s += std::exp(cur[mg + j] + log_end[j] - mx);
  return mx + std::log(s);
}
}  // namespace

__attribute__((target("avx2,fma"))) double banded_log_forward_avx2(const double* lb, Index ldb, Index T, Index K,
                                                                   const double* log_pi, const double* log_end,
                                                                   const double* log_band, Index width, Index blo,
                                                                   Index kp, double* work) {
  switch (width) {
    case 2: return banded_log_forward<2>(lb, ldb, T, K, log_pi, log_end, log_band, width, blo, kp, work);
    case 3: return banded_log_forward<3>(lb, ldb, T, K, log_pi, log_end, log_band, width, blo, kp, work);
    default: return banded_log_forward<0>(lb, ldb, T, K, log_pi, log_end, log_band, width, blo, kp, work);
  }
}
namespace {
__attribute__((target("avx2,fma"))) inline double hsum4(__m256d a) {
  const __m128d s = _mm_add_pd(_mm256_castpd256_pd128(a), _mm256_extractf128_pd(a, 1));
  return _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(s, s)));
}
__attribute__((target("avx2,fma"))) inline double hmax4(__m256d a) {
  const __m128d s = _mm_max_pd(_mm256_castpd256_pd128(a), _mm256_extractf128_pd(a, 1));
  return _mm_cvtsd_f64(_mm_max_sd(s, _mm_unpackhi_pd(s, s)));
}
constexpr double kTinyScale = 1e-290;  // as forward_backward.cpp's kTiny

// the end of a forward pass: p(x) = prod_t c_t * sum_i alpha_T(i) e(i) (end-state constraint), with
// prod_t c_t = mantissa 2^exponent and the frames' emission scales summing to offset
// a state with predecessor mass whose scaled emission underflowed to 0 in this frame (lanes of `drop`): the first
// time, keep prod_{s < t} c_s (mantissa 2^exponent before this frame's c_t) for the caller's bound
__attribute__((target("avx2,fma"))) inline void note_drop(BandedPass& p, __m256d drop, double mantissa, long exponent) {
  if (p.dropped || _mm256_movemask_pd(drop) == 0) return;
  p.dropped = true;
  p.drop_mantissa = mantissa;
  p.drop_exponent = exponent;
}

inline bool finish_forward(BandedPass& p, double offset, double mantissa, long exponent) {
  const double log_c = std::log(mantissa) + static_cast<double>(exponent) * 0.69314718055994530942;
  const double* al = p.alpha + (p.T - 1) * p.row + p.mg;
  double c_end = 0.0;
  for (Index j = 0; j < p.K; ++j) c_end += al[j] * p.end[j];
  if (!(c_end > kTinyScale)) return false;
  p.c_end = c_end;
  p.log_c = log_c;
  p.loglik = log_c + std::log(c_end) + offset;
  return std::isfinite(p.loglik);
}
}  // namespace

namespace {
// NC chunks of 4 columns, kept in registers (the chunk loop is unrolled)
template <int NC>
__attribute__((target("avx2,fma"))) inline void full_rows(const double* x, const double* mu, const double* u,
                                                          const double* ln, Index d, Index ld, Index k0, Index k1,
                                                          double* out) {
  for (Index i = k0; i < k1; ++i) {
    const double* m = mu + i * ld;
    const double* ui = u + i * d * ld;
    __m256d z[NC];
    for (int c = 0; c < NC; ++c) z[c] = _mm256_setzero_pd();
    for (Index p = 0; p < d; ++p) {
      const __m256d e = _mm256_set1_pd(x[p] - m[p]);
      const double* row = ui + p * ld;
      for (int c = 0; c < NC; ++c) z[c] = _mm256_fmadd_pd(e, _mm256_loadu_pd(row + 4 * c), z[c]);
    }
    __m256d s = _mm256_mul_pd(z[0], z[0]);
    for (int c = 1; c < NC; ++c) s = _mm256_fmadd_pd(z[c], z[c], s);
    out[i] = ln[i] - 0.5 * hsum4(s);
  }
}
}  // namespace

__attribute__((target("avx2,fma"))) void full_emissions_avx2(const double* x, const double* mu, const double* u,
                                                             const double* ln, Index d, Index ld, Index k0, Index k1,
                                                             double* out) {
  // z = (x - mu)' U: row p of U scaled by (x_p - mu_p), summed (zeros below the diagonal cost a few FMAs)
  switch (ld / 4) {
    case 1: return full_rows<1>(x, mu, u, ln, d, ld, k0, k1, out);
    case 2: return full_rows<2>(x, mu, u, ln, d, ld, k0, k1, out);
    case 3: return full_rows<3>(x, mu, u, ln, d, ld, k0, k1, out);
    default: return full_rows<4>(x, mu, u, ln, d, ld, k0, k1, out);
  }
}

static __attribute__((target("avx2,fma"))) bool banded_forward_generic(BandedPass& p) {
  const Index K = p.K, kp = p.kp, mg = p.mg, row = p.row, width = p.width, blo = p.blo;
  const __m256d zero = _mm256_setzero_pd();
  double offset = 0.0, mantissa = 1.0;
  long exponent = 0;
  p.dropped = false;
  for (Index j = K; j < kp + 4; ++j) p.lb[j] = -std::numeric_limits<double>::infinity();  // never written below
  for (Index t = 0; t < p.T; ++t) {
    double* an = p.alpha + t * row + mg;
    double* bt = p.b + t * row + mg;
    // the margins stay zero (the diagonals of the next frames read across them)
    for (Index j = -mg; j < 0; j += 4) {
      _mm256_storeu_pd(an + j, zero);
      _mm256_storeu_pd(bt + j, zero);
    }
    for (Index j = kp; j < kp + mg; j += 4) {
      _mm256_storeu_pd(an + j, zero);
      _mm256_storeu_pd(bt + j, zero);
    }
    // emissions of every state and their maximum m (the scale of the dense and windowed passes)
    if (p.full)
      full_emissions_states_avx2(p.x + t * p.xs, p.d, p.mu_t, p.cov_t, p.log_norm_t, p.ekp, 0, K, p.lb);
    else
      diag_emissions_states_avx2(p.x + t * p.xs, p.d, p.mu_t, p.cov_t, p.log_norm_t, p.ekp, 0, K, p.lb);
    __m256d mv = _mm256_loadu_pd(p.lb);
    for (Index j = 4; j < kp; j += 4) mv = _mm256_max_pd(mv, _mm256_loadu_pd(p.lb + j));
    const double m = hmax4(mv);
    offset += m;
    const __m256d vm = _mm256_set1_pd(m);
    // pre_j = sum_i alpha_{t-1}(i) a_ij by diagonals (Rabiner (1989) eq. 20), or pi_j (eq. 19); alpha_t = pre .* b_t
    __m256d cs = zero, drop = zero;
    const double* ap = t > 0 ? p.alpha + (t - 1) * row + mg : nullptr;
    for (Index j = 0; j < kp; j += 4) {
      __m256d pre;
      if (t == 0) {
        pre = _mm256_loadu_pd(p.pi + j);
      } else {
        pre = zero;
        for (Index w = 0; w < width; ++w)
          pre = _mm256_fmadd_pd(_mm256_loadu_pd(ap + j - (w - blo)), _mm256_loadu_pd(p.band_in + w * kp + j), pre);
      }
      const __m256d live = _mm256_cmp_pd(pre, zero, _CMP_GT_OQ);
      const __m256d ev = hmmotion::detail::exp_pd4(_mm256_sub_pd(_mm256_loadu_pd(p.lb + j), vm));
      const __m256d bv = _mm256_and_pd(ev, live);
      drop = _mm256_or_pd(drop, _mm256_and_pd(live, _mm256_cmp_pd(ev, zero, _CMP_EQ_OQ)));
      const __m256d av = _mm256_mul_pd(pre, bv);
      _mm256_storeu_pd(bt + j, bv);
      _mm256_storeu_pd(an + j, av);
      cs = _mm256_add_pd(cs, av);
    }
    const double c = hsum4(cs);
    if (!(c > kTinyScale) || !(c <= std::numeric_limits<double>::max())) return false;
    note_drop(p, drop, mantissa, exponent);
    // normalise (the scaling of Rabiner (1989) eq. 91) and find the non-zero hull
    const __m256d inv = _mm256_set1_pd(1.0 / c);
    Index lo = -1, hi = 0;
    for (Index j = 0; j < kp; j += 4) {
      const __m256d av = _mm256_mul_pd(_mm256_loadu_pd(an + j), inv);
      _mm256_storeu_pd(an + j, av);
      const int bits = _mm256_movemask_pd(_mm256_cmp_pd(av, zero, _CMP_NEQ_OQ));
      if (bits) {
        if (lo < 0) lo = j + __builtin_ctz(static_cast<unsigned>(bits));
        hi = j + 32 - __builtin_clz(static_cast<unsigned>(bits));
      }
    }
    p.win_lo[t] = lo < 0 ? 0 : lo;
    p.win_hi[t] = hi;
    p.scale[t] = c;
    int e = 0;
    mantissa = split_exponent(mantissa * c, e);
    exponent += e;
  }
  return finish_forward(p, offset, mantissa, exponent);
}

namespace {
// gamma_t = alpha_t .* beta_t, renormalised, into row t of gamma (K values)
__attribute__((target("avx2,fma"))) inline void gamma_row(const double* at, const double* bc, Index K, Index kp,
                                                          double* g) {
  __m256d s = _mm256_setzero_pd();
  for (Index j = 0; j < kp; j += 4) s = _mm256_fmadd_pd(_mm256_loadu_pd(at + j), _mm256_loadu_pd(bc + j), s);
  const double total = hsum4(s);
  const __m256d inv = _mm256_set1_pd(total > 0.0 ? 1.0 / total : 1.0);
  for (Index j = 0; j < kp; j += 4) {
    const __m256d v = _mm256_mul_pd(_mm256_mul_pd(_mm256_loadu_pd(at + j), _mm256_loadu_pd(bc + j)), inv);
    store_head(g + j, v, K - j);
  }
}
}  // namespace

static __attribute__((target("avx2,fma"))) bool banded_backward_generic(BandedPass& p) {
  const Index K = p.K, kp = p.kp, mg = p.mg, row = p.row, width = p.width, blo = p.blo, T = p.T;
  const __m256d zero = _mm256_setzero_pd();
  double* bl = p.beta + (T - 1) * row + mg;
  const __m256d ic = _mm256_set1_pd(1.0 / p.c_end);
  for (Index j = 0; j < kp; j += 4) _mm256_storeu_pd(bl + j, _mm256_mul_pd(_mm256_loadu_pd(p.end + j), ic));
  gamma_row(p.alpha + (T - 1) * row + mg, bl, K, kp, p.gamma + (T - 1) * K);
  for (Index j = 0; j < width * kp; ++j) p.acc[j] = 0.0;
  const __m256d dmax = _mm256_set1_pd(std::numeric_limits<double>::max());
  __m256d ok = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
  for (Index t = T - 2; t >= 0; --t) {
    // w_{t+1} = b_{t+1} .* beta_{t+1} / c_{t+1} (overwrites b_{t+1}; its margins stay zero)
    double* wn = p.b + (t + 1) * row + mg;
    const double* bn = p.beta + (t + 1) * row + mg;
    const __m256d inv = _mm256_set1_pd(1.0 / p.scale[t + 1]);
    for (Index j = 0; j < kp; j += 4)
      _mm256_storeu_pd(wn + j, _mm256_mul_pd(_mm256_mul_pd(_mm256_loadu_pd(wn + j), _mm256_loadu_pd(bn + j)), inv));
    // beta_t(i) = sum_o a(i, i + o) w_{t+1}(i + o) (Rabiner (1989) eq. 25 with scaling); acc(o, i) += alpha_t(i)
    // w_{t+1}(i + o)
    const double* at = p.alpha + t * row + mg;
    double* bc = p.beta + t * row + mg;
    for (Index j = 0; j < kp; j += 4) {
      const __m256d av = _mm256_loadu_pd(at + j);
      __m256d bs = zero;
      for (Index w = 0; w < width; ++w) {
        const __m256d wv = _mm256_loadu_pd(wn + j + (w - blo));
        bs = _mm256_fmadd_pd(_mm256_loadu_pd(p.band_out + w * kp + j), wv, bs);
        double* ac = p.acc + w * kp + j;
        _mm256_storeu_pd(ac, _mm256_fmadd_pd(av, wv, _mm256_loadu_pd(ac)));
      }
      ok = _mm256_and_pd(ok, _mm256_cmp_pd(bs, dmax, _CMP_LE_OQ));
      _mm256_storeu_pd(bc + j, bs);
    }
    gamma_row(at, bc, K, kp, p.gamma + t * K);
  }
  return _mm256_movemask_pd(ok) == 0xf;
}

namespace {
// [x_{j-o}, ..., x_{j+3-o}] from the chunks prev = x[j-4..j-1] and cur = x[j..j+3], o in 0..3 (in registers: a
// load across two earlier stores would miss store-to-load forwarding)
template <int O>
__attribute__((target("avx2,fma"))) inline __m256d from_below(__m256d prev, __m256d cur) {
  if (O == 0) return cur;
  const __m256d t = _mm256_permute2f128_pd(prev, cur, 0x21);  // p2 p3 c0 c1
  if (O == 1) return _mm256_shuffle_pd(t, cur, 5);            // p3 c0 c1 c2
  if (O == 2) return t;
  return _mm256_shuffle_pd(prev, t, 5);  // p1 p2 p3 c0
}
// [x_{j+o}, ..., x_{j+3+o}] from cur = x[j..j+3] and next = x[j+4..j+7], o in 0..3
template <int O>
__attribute__((target("avx2,fma"))) inline __m256d from_above(__m256d cur, __m256d next) {
  if (O == 0) return cur;
  const __m256d t = _mm256_permute2f128_pd(cur, next, 0x21);  // c2 c3 n0 n1
  if (O == 1) return _mm256_shuffle_pd(cur, t, 5);            // c1 c2 c3 n0
  if (O == 2) return t;
  return _mm256_shuffle_pd(t, next, 5);  // c3 n0 n1 n2
}

constexpr Index kMaxChunks = 16;  // states held in registers: K <= 64

// left-to-right bands (blo == 0, width BH + 1 <= 4) with K <= 64: the recursions on whole rows held in registers
template <int BH>
__attribute__((target("avx2,fma"))) bool forward_ltr(BandedPass& p) {
  // locals, not members of p: the stores below could alias p as far as the compiler knows
  const Index K = p.K, kp = p.kp, mg = p.mg, row = p.row, nc = kp / 4, T = p.T;
  double* const alpha = p.alpha;
  double* const b = p.b;
  double* const lb = p.lb;
  double* const scale = p.scale;
  Index* const win_lo = p.win_lo;
  Index* const win_hi = p.win_hi;
  const __m256d zero = _mm256_setzero_pd();
  double offset = 0.0, mantissa = 1.0;
  long exponent = 0;
  p.dropped = false;
  for (Index j = K; j < kp + 4; ++j) lb[j] = -std::numeric_limits<double>::infinity();
  // sweep 1, no dependence between frames: log b_t - m_t into b, m_t the frame's maximum over every state
  for (Index t = 0; t < T; ++t) {
    if (p.full)
      full_emissions_states_avx2(p.x + t * p.xs, p.d, p.mu_t, p.cov_t, p.log_norm_t, p.ekp, 0, K, lb);
    else
      diag_emissions_states_avx2(p.x + t * p.xs, p.d, p.mu_t, p.cov_t, p.log_norm_t, p.ekp, 0, K, lb);
    __m256d mv = _mm256_loadu_pd(lb);
    for (Index j = 4; j < kp; j += 4) mv = _mm256_max_pd(mv, _mm256_loadu_pd(lb + j));
    const double m = hmax4(mv);
    offset += m;
    const __m256d vm = _mm256_set1_pd(m);
    double* bt = b + t * row + mg;
    for (Index j = 0; j < kp; j += 4) _mm256_storeu_pd(bt + j, _mm256_sub_pd(_mm256_loadu_pd(lb + j), vm));
  }
  // sweep 2: alpha_t = (alpha_{t-1} A) .* b_t / c_t (Rabiner (1989) eqs. 19-20, 91)
  __m256d a[kMaxChunks], bin[BH + 1][kMaxChunks];
  for (Index c = 0; c < nc; ++c) {
    a[c] = _mm256_loadu_pd(p.pi + 4 * c);
    for (int w = 0; w <= BH; ++w) bin[w][c] = _mm256_loadu_pd(p.band_in + w * kp + 4 * c);
  }
  for (Index t = 0; t < T; ++t) {
    double* an = alpha + t * row + mg;
    double* bt = b + t * row + mg;
    for (Index j = -mg; j < 0; j += 4) _mm256_storeu_pd(bt + j, zero);
    for (Index j = kp; j < kp + mg; j += 4) _mm256_storeu_pd(bt + j, zero);
    // the chunks that can hold mass: the previous window widened by the band (b_t = exp(.) there only)
    const Index c0 = t == 0 ? 0 : win_lo[t - 1] / 4;
    const Index c1 = t == 0 ? nc : std::min<Index>(nc, (win_hi[t - 1] + BH + 3) / 4);
    __m256d cs = zero, drop = zero, prev = c0 > 0 ? a[c0 - 1] : zero;
    for (Index c = 0; c < c0; ++c) _mm256_storeu_pd(bt + 4 * c, zero);
    for (Index c = c1; c < nc; ++c) {
      _mm256_storeu_pd(bt + 4 * c, zero);
      a[c] = zero;
    }
    for (Index c = c0; c < c1; ++c) {
      __m256d pre;
      if (t == 0) {
        pre = a[c];
      } else {
        pre = _mm256_mul_pd(a[c], bin[0][c]);
        if (BH >= 1) pre = _mm256_fmadd_pd(from_below<1>(prev, a[c]), bin[1][c], pre);
        if (BH >= 2) pre = _mm256_fmadd_pd(from_below<2>(prev, a[c]), bin[2][c], pre);
        if (BH >= 3) pre = _mm256_fmadd_pd(from_below<3>(prev, a[c]), bin[3][c], pre);
      }
      prev = a[c];
      const __m256d live = _mm256_cmp_pd(pre, zero, _CMP_GT_OQ);
      const __m256d ev = hmmotion::detail::exp_pd4(_mm256_loadu_pd(bt + 4 * c));
      const __m256d bv = _mm256_and_pd(ev, live);
      drop = _mm256_or_pd(drop, _mm256_and_pd(live, _mm256_cmp_pd(ev, zero, _CMP_EQ_OQ)));
      _mm256_storeu_pd(bt + 4 * c, bv);
      a[c] = _mm256_mul_pd(pre, bv);  // becomes alpha_t below
      cs = _mm256_add_pd(cs, a[c]);
    }
    for (Index c = 0; c < c0; ++c) a[c] = zero;
    const double c = hsum4(cs);
    if (!(c > kTinyScale) || !(c <= std::numeric_limits<double>::max())) return false;
    note_drop(p, drop, mantissa, exponent);
    const __m256d inv = _mm256_set1_pd(1.0 / c);
    Index lo = -1, hi = 0;
    for (Index q = 0; q < nc; ++q) {
      a[q] = _mm256_mul_pd(a[q], inv);
      _mm256_storeu_pd(an + 4 * q, a[q]);
      const int bits = _mm256_movemask_pd(_mm256_cmp_pd(a[q], zero, _CMP_NEQ_OQ));
      if (bits) {
        if (lo < 0) lo = 4 * q + __builtin_ctz(static_cast<unsigned>(bits));
        hi = 4 * q + 32 - __builtin_clz(static_cast<unsigned>(bits));
      }
    }
    win_lo[t] = lo < 0 ? 0 : lo;
    win_hi[t] = hi;
    scale[t] = c;
    int e = 0;
    mantissa = split_exponent(mantissa * c, e);
    exponent += e;
  }
  return finish_forward(p, offset, mantissa, exponent);
}

template <int BH>
__attribute__((target("avx2,fma"))) bool backward_ltr(BandedPass& p) {
  const Index K = p.K, kp = p.kp, mg = p.mg, row = p.row, T = p.T, nc = kp / 4;
  const double* const alpha = p.alpha;
  const double* const b = p.b;
  const double* const scale = p.scale;
  double* const gamma = p.gamma;
  const __m256d zero = _mm256_setzero_pd();
  __m256d beta[kMaxChunks], bout[BH + 1][kMaxChunks], acc[BH + 1][kMaxChunks];
  const __m256d ic = _mm256_set1_pd(1.0 / p.c_end);
  for (Index c = 0; c < nc; ++c) {
    beta[c] = _mm256_mul_pd(_mm256_loadu_pd(p.end + 4 * c), ic);
    for (int w = 0; w <= BH; ++w) {
      bout[w][c] = _mm256_loadu_pd(p.band_out + w * kp + 4 * c);
      acc[w][c] = zero;
    }
  }
  const __m256d dmax = _mm256_set1_pd(std::numeric_limits<double>::max());
  __m256d ok = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
  for (Index t = T - 1; t >= 0; --t) {
    const double* at = alpha + t * row + mg;
    // gamma_t = alpha_t .* beta_t, renormalised
    __m256d gs = zero;
    for (Index c = 0; c < nc; ++c) gs = _mm256_fmadd_pd(_mm256_loadu_pd(at + 4 * c), beta[c], gs);
    const double total = hsum4(gs);
    const __m256d ginv = _mm256_set1_pd(total > 0.0 ? 1.0 / total : 1.0);
    double* g = gamma + t * K;
    for (Index c = 0; c < nc; ++c)
      store_head(g + 4 * c, _mm256_mul_pd(_mm256_mul_pd(_mm256_loadu_pd(at + 4 * c), beta[c]), ginv), K - 4 * c);
    if (t == 0) break;
    // w_t = b_t .* beta_t / c_t; beta_{t-1}(i) = sum_o a(i, i + o) w_t(i + o) (Rabiner (1989) eq. 25 with scaling);
    // acc(o, i) += alpha_{t-1}(i) w_t(i + o) (Rabiner (1989) eq. 37)
    const double* bt = b + t * row + mg;
    const __m256d inv = _mm256_set1_pd(1.0 / scale[t]);
    __m256d w[kMaxChunks + 1];
    for (Index c = 0; c < nc; ++c) w[c] = _mm256_mul_pd(_mm256_mul_pd(_mm256_loadu_pd(bt + 4 * c), beta[c]), inv);
    w[nc] = zero;
    const double* ap = alpha + (t - 1) * row + mg;
    for (Index c = 0; c < nc; ++c) {
      const __m256d av = _mm256_loadu_pd(ap + 4 * c);
      __m256d bs = _mm256_mul_pd(bout[0][c], w[c]);
      acc[0][c] = _mm256_fmadd_pd(av, w[c], acc[0][c]);
      if (BH >= 1) {
        const __m256d s1 = from_above<1>(w[c], w[c + 1]);
        bs = _mm256_fmadd_pd(bout[1][c], s1, bs);
        acc[1][c] = _mm256_fmadd_pd(av, s1, acc[1][c]);
      }
      if (BH >= 2) {
        const __m256d s2 = from_above<2>(w[c], w[c + 1]);
        bs = _mm256_fmadd_pd(bout[2][c], s2, bs);
        acc[2][c] = _mm256_fmadd_pd(av, s2, acc[2][c]);
      }
      if (BH >= 3) {
        const __m256d s3 = from_above<3>(w[c], w[c + 1]);
        bs = _mm256_fmadd_pd(bout[3][c], s3, bs);
        acc[3][c] = _mm256_fmadd_pd(av, s3, acc[3][c]);
      }
      ok = _mm256_and_pd(ok, _mm256_cmp_pd(bs, dmax, _CMP_LE_OQ));
      beta[c] = bs;
    }
  }
  for (int w = 0; w <= BH; ++w)
    for (Index c = 0; c < nc; ++c) _mm256_storeu_pd(p.acc + w * kp + 4 * c, acc[w][c]);
  return _mm256_movemask_pd(ok) == 0xf;
}
}  // namespace

__attribute__((target("avx2,fma"))) bool banded_forward_avx2(BandedPass& p) {
  if (p.blo == 0 && p.kp <= 4 * kMaxChunks) {
    switch (p.width) {
      case 2: return forward_ltr<1>(p);
      case 3: return forward_ltr<2>(p);
      case 4: return forward_ltr<3>(p);
      default: break;
    }
  }
  return banded_forward_generic(p);
}

__attribute__((target("avx2,fma"))) bool banded_backward_avx2(BandedPass& p) {
  if (p.blo == 0 && p.kp <= 4 * kMaxChunks) {
    switch (p.width) {
      case 2: return backward_ltr<1>(p);
      case 3: return backward_ltr<2>(p);
      case 4: return backward_ltr<3>(p);
      default: break;
    }
  }
  return banded_backward_generic(p);
}

__attribute__((target("avx2,fma"))) void viterbi_ltr2_avx2(const double* lb, Index ldb, Index T, Index K,
                                                           const double* delta0, const double* log_band, Index kp,
                                                           int* psi, Index psi_ld, double* last) {
  const Index nc = kp / 4;
  const double ninf = -std::numeric_limits<double>::infinity();
  const __m256d vninf = _mm256_set1_pd(ninf), minus1 = _mm256_set1_pd(-1.0);
  const __m256i lane = _mm256_set_epi64x(3, 2, 1, 0);
  const __m256i tail = _mm256_cmpgt_epi64(_mm256_set1_epi64x(K % 4 == 0 ? 4 : K % 4), lane);
  __m256d d[kMaxChunks], stay[kMaxChunks], move[kMaxChunks];
  for (Index c = 0; c < nc; ++c) {
    const Index j = 4 * c;
    d[c] = j + 4 <= K ? _mm256_loadu_pd(delta0 + j)
                      : _mm256_blendv_pd(vninf, _mm256_maskload_pd(delta0 + j, tail), _mm256_castsi256_pd(tail));
    stay[c] = _mm256_loadu_pd(log_band + j);       // log a(j, j)
    move[c] = _mm256_loadu_pd(log_band + kp + j);  // log a(j - 1, j)
  }
  for (Index t = 1; t < T; ++t) {
    const double* lbt = lb + t * ldb;
    int* ps = psi + t * psi_ld;
    __m256d prev = vninf;
    for (Index c = 0; c < nc; ++c) {
      const Index j = 4 * c;
      const __m256d jv = _mm256_add_pd(_mm256_set1_pd(static_cast<double>(j)), _mm256_set_pd(3.0, 2.0, 1.0, 0.0));
      // candidates i = j - 1 (first: ties go to the smaller i) and i = j
      __m256d best = _mm256_add_pd(from_below<1>(prev, d[c]), move[c]);
      __m256d arg = _mm256_sub_pd(jv, _mm256_set1_pd(1.0));
      const __m256d v = _mm256_add_pd(d[c], stay[c]);
      const __m256d better = _mm256_cmp_pd(v, best, _CMP_GT_OQ);
      best = _mm256_blendv_pd(best, v, better);
      arg = _mm256_blendv_pd(arg, jv, better);
      arg = _mm256_blendv_pd(minus1, arg, _mm256_cmp_pd(best, vninf, _CMP_GT_OQ));
      prev = d[c];
      const __m256d lbv = j + 4 <= K ? _mm256_loadu_pd(lbt + j) : _mm256_maskload_pd(lbt + j, tail);
      d[c] = _mm256_add_pd(best, lbv);
      const __m128i ai = _mm256_cvtpd_epi32(arg);
      if (j + 4 <= K) {
        _mm_storeu_si128(reinterpret_cast<__m128i*>(ps + j), ai);
      } else {
        alignas(16) int tmp[4];
        _mm_store_si128(reinterpret_cast<__m128i*>(tmp), ai);
        for (Index l = 0; j + l < K; ++l) ps[j + l] = tmp[l];
      }
    }
  }
  for (Index c = 0; c < nc; ++c) store_head(last + 4 * c, d[c], K - 4 * c);
}

// ---- four sequences in lockstep, one per lane (the states looped as scalars per lane: the K independent chains
// of a frame hide the latency of the exp/log chain that limits the state-vectorised kernels above) ----------

namespace {
// the lanes l of v whose sequences end at frame t go to fin (K x 4, lane-interleaved)
__attribute__((target("avx2,fma"))) inline void keep_ending_lanes(const __m256d* la, Index K, int mask, double* fin) {
  const __m256d sel = _mm256_castsi256_pd(
      _mm256_set_epi64x(mask & 8 ? -1 : 0, mask & 4 ? -1 : 0, mask & 2 ? -1 : 0, mask & 1 ? -1 : 0));
  for (Index j = 0; j < K; ++j)
    _mm256_storeu_pd(fin + 4 * j, _mm256_blendv_pd(_mm256_loadu_pd(fin + 4 * j), la[j], sel));
}
// bit l set where frame t is the last of lane l
inline int ending_at(const Index* T, Index t) {
  return (T[0] - 1 == t ? 1 : 0) | (T[1] - 1 == t ? 2 : 0) | (T[2] - 1 == t ? 4 : 0) | (T[3] - 1 == t ? 8 : 0);
}
}  // namespace

namespace {
template <bool Full, int DN>
__attribute__((target("avx2,fma"))) void emissions_lanes(const double* x4, Index T, Index d, Index K,
                                                         const double* par4, const Index* range, double* lb4,
                                                         const char* states) {
  const Index stride = 4 * (d + (Full ? d * (d + 1) / 2 : d) + 1);
  for (Index t = 0; t < T; ++t) {
    const double* xt = x4 + 4 * t * d;
    double* out = lb4 + 4 * t * K;
    const Index lo = range[2 * t], hi = range[2 * t + 1];
    for (Index i = 0; i < lo; ++i) _mm256_storeu_pd(out + 4 * i, _mm256_setzero_pd());
    for (Index i = hi; i < K; ++i) _mm256_storeu_pd(out + 4 * i, _mm256_setzero_pd());
    FrameLanes<DN> xf;  // the frame in registers
    xf.load(xt, d);
    if (states) {
      for (Index i = lo; i < hi; ++i)
        if (states[i]) _mm256_storeu_pd(out + 4 * i, density_lanes<Full, DN>(xf, par4 + i * stride, d));
      continue;
    }
    for (Index i = lo; i < hi; ++i) _mm256_storeu_pd(out + 4 * i, density_lanes<Full, DN>(xf, par4 + i * stride, d));
  }
}
}  // namespace

__attribute__((target("avx2,fma"))) void emissions_lanes_avx2(const double* x4, Index T, Index d, Index K, bool full,
                                                              const double* par4, const Index* range, double* lb4,
                                                              const char* states) {
  if (full) {
    switch (d) {
      case 2: return emissions_lanes<true, 2>(x4, T, d, K, par4, range, lb4, states);
      case 3: return emissions_lanes<true, 3>(x4, T, d, K, par4, range, lb4, states);
      case 4: return emissions_lanes<true, 4>(x4, T, d, K, par4, range, lb4, states);
      case 6: return emissions_lanes<true, 6>(x4, T, d, K, par4, range, lb4, states);
      default: return emissions_lanes<true, 0>(x4, T, d, K, par4, range, lb4, states);
    }
  }
  switch (d) {
    case 2: return emissions_lanes<false, 2>(x4, T, d, K, par4, range, lb4, states);
    case 6: return emissions_lanes<false, 6>(x4, T, d, K, par4, range, lb4, states);
    default: return emissions_lanes<false, 0>(x4, T, d, K, par4, range, lb4, states);
  }
}

__attribute__((target("avx2,fma"))) void log_forward_ltr2_lanes_avx2(const double* lb4, const Index* T, Index K,
                                                                     const double* log_pi, const double* log_end,
                                                                     const double* log_band, Index kp, double* work,
                                                                     double* out) {
  const double ninf = -std::numeric_limits<double>::infinity();
  const __m256d vninf = _mm256_set1_pd(ninf), one = _mm256_set1_pd(1.0);
  __m256d* la = reinterpret_cast<__m256d*>(work);  // la_t(j) of the four lanes (K)
  double* fin = work + 4 * K;                      // la at each lane's last frame (K x 4)
  const Index tmax = std::max(std::max(T[0], T[1]), std::max(T[2], T[3]));
  // la_0 = log pi + lb_0 (Rabiner (1989) eq. 19), as banded_log_forward's scalar start
  for (Index j = 0; j < K; ++j) la[j] = _mm256_add_pd(_mm256_set1_pd(log_pi[j]), _mm256_loadu_pd(lb4 + 4 * j));
  keep_ending_lanes(la, K, ending_at(T, 0), fin);
  for (Index t = 1; t < tmax; ++t) {
    const double* lbt = lb4 + 4 * t * K;
    // descending j: la[j - 1] still holds frame t - 1 when state j reads it
    for (Index j = K - 1; j >= 0; --j) {
      // the operations of banded_log_forward<2> in the same order, so every lane equals it bit for bit
      const __m256d v0 = _mm256_add_pd(la[j], _mm256_set1_pd(log_band[j]));
      const __m256d v1 = _mm256_add_pd(j > 0 ? la[j - 1] : vninf, _mm256_set1_pd(log_band[kp + j]));
      const __m256d mx = _mm256_max_pd(v0, v1);
      const __m256d mn = _mm256_min_pd(v0, v1);
      const __m256d live = _mm256_cmp_pd(mx, vninf, _CMP_GT_OQ);
      const __m256d s = _mm256_add_pd(one, hmmotion::detail::exp_pd4(_mm256_sub_pd(mn, _mm256_and_pd(mx, live))));
      const __m256d ls = log_positive(_mm256_blendv_pd(one, s, live));
      const __m256d r = _mm256_add_pd(_mm256_loadu_pd(lbt + 4 * j), _mm256_add_pd(mx, ls));
      la[j] = _mm256_blendv_pd(vninf, r, live);
    }
    const int ending = ending_at(T, t);
    if (ending) keep_ending_lanes(la, K, ending, fin);
  }
  // termination over the allowed end states, per lane as banded_log_forward
  for (int l = 0; l < 4; ++l) {
    double mx = ninf;
    for (Index j = 0; j < K; ++j) mx = fin[4 * j + l] + log_end[j] > mx ? fin[4 * j + l] + log_end[j] : mx;
    if (!(mx > ninf)) {
      out[l] = mx;
      continue;
    }
    double s = 0.0;
    for (Index j = 0; j < K; ++j) s += std::exp(fin[4 * j + l] + log_end[j] - mx);
    out[l] = mx + std::log(s);
  }
}

namespace {
constexpr double kNoMass = -1e300;  // the exponent of a state without mass (its mantissa is 0)
// v = m 2^e with m in [1, 2) for v > 0 normal; e added to E; (0, kNoMass) for v == 0
__attribute__((target("avx2,fma"))) inline void renormalise(__m256d v, __m256d& m, __m256d& E) {
  const __m256i bits = _mm256_castpd_si256(v);
  const __m256d two52 = _mm256_set1_pd(4503599627370496.0);
  const __m256d field =
      _mm256_sub_pd(_mm256_castsi256_pd(_mm256_or_si256(_mm256_srli_epi64(bits, 52), _mm256_castpd_si256(two52))),
                    two52);
  const __m256d nz = _mm256_cmp_pd(v, _mm256_setzero_pd(), _CMP_GT_OQ);
  m = _mm256_and_pd(_mm256_castsi256_pd(
                        _mm256_or_si256(_mm256_and_si256(bits, _mm256_set1_epi64x(0x000FFFFFFFFFFFFFLL)),
                                        _mm256_set1_epi64x(0x3FF0000000000000LL))),
                    nz);
  E = _mm256_blendv_pd(_mm256_set1_pd(kNoMass), _mm256_add_pd(E, _mm256_sub_pd(field, _mm256_set1_pd(1023.0))), nz);
}
// the lanes of (m, E) whose sequences end at this frame into fin (m then E, each K x 4)
__attribute__((target("avx2,fma"))) inline void keep_mantissas(const __m256d* m, const __m256d* E, Index K, int mask,
                                                               double* fin) {
  keep_ending_lanes(m, K, mask, fin);
  keep_ending_lanes(E, K, mask, fin + 4 * K);
}
// e^lb = bm 2^be with be = round(lb / ln 2), bm = e^f in [0.70, 1.42], f = lb - be ln 2 (lb finite, |lb| < 2^20 ln 2
// keeps the split exact)
__attribute__((target("avx2,fma"))) inline void split_exp(__m256d lb, __m256d& bm, __m256d& be) {
  be = _mm256_round_pd(_mm256_mul_pd(lb, _mm256_set1_pd(hmmotion::detail::kLog2e)),
                       _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  const __m256d f = _mm256_fnmadd_pd(be, _mm256_set1_pd(hmmotion::detail::kLn2Lo),
                                     _mm256_fnmadd_pd(be, _mm256_set1_pd(hmmotion::detail::kLn2Hi), lb));
  bm = hmmotion::detail::exp_reduced_pd4(f);
}
}  // namespace

__attribute__((target("avx2,fma"))) bool scaled_forward_ltr2_lanes_avx2(const double* lb4, const Index* T, Index K,
                                                                        const double* pi, const double* end,
                                                                        const double* a_stay, const double* a_move,
                                                                        double* work, double* split, double* out) {
  __m256d* m = reinterpret_cast<__m256d*>(work);  // alpha_t(j) = m_j 2^E_j per lane (K each)
  __m256d* E = m + K;
  double* fin = work + 8 * K;  // m then E at each lane's last frame (2 x K x 4)
  const Index tmax = std::max(std::max(T[0], T[1]), std::max(T[2], T[3]));
  const __m256d absmask = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7FFFFFFFFFFFFFFFLL));
  // every emission split first, e^lb = bm 2^be, into split (bm) and split + 4 T K (be): independent work at full
  // throughput, out of the recursion's dependency chain (which the out-of-order window could not cover with it)
  const Index n4 = 4 * tmax * K;
  __m256d lb_abs = _mm256_setzero_pd();  // the largest |log b| seen (the split of e^lb is exact below 7e5)
  for (Index i = 0; i < n4; i += 4) {
    __m256d bm, be;
    const __m256d lb = _mm256_loadu_pd(lb4 + i);
    lb_abs = _mm256_max_pd(lb_abs, _mm256_and_pd(lb, absmask));
    split_exp(lb, bm, be);
    _mm256_storeu_pd(split + i, bm);
    _mm256_storeu_pd(split + n4 + i, be);
  }
  // (false also for NaN densities: the caller's log-domain pass then reports them)
  if (_mm256_movemask_pd(_mm256_cmp_pd(lb_abs, _mm256_set1_pd(7e5), _CMP_LT_OQ)) != 15) return false;
  // alpha_0 = pi .* b_0 (Rabiner (1989) eq. 19)
  for (Index j = 0; j < K; ++j) {
    E[j] = _mm256_loadu_pd(split + n4 + 4 * j);
    renormalise(_mm256_mul_pd(_mm256_set1_pd(pi[j]), _mm256_loadu_pd(split + 4 * j)), m[j], E[j]);
  }
  keep_mantissas(m, E, K, ending_at(T, 0), fin);
  const __m256d zero = _mm256_setzero_pd(), nomass = _mm256_set1_pd(kNoMass), lim = _mm256_set1_pd(1022.0);
  const __m256i bias = _mm256_set1_epi64x(1023);
  const __m256d magic = _mm256_set1_pd(hmmotion::detail::kMagic);
  for (Index t = 1; t < tmax; ++t) {
    const double* bmt = split + 4 * t * K;
    const double* bet = split + n4 + 4 * t * K;
    // descending j: state j - 1 still holds frame t - 1 when state j reads it
    for (Index j = K - 1; j >= 0; --j) {
      // the two terms alpha_{t-1}(j) a(j, j) and alpha_{t-1}(j - 1) a(j - 1, j) (Rabiner (1989) eq. 20) on a common
      // exponent
      const __m256d A = _mm256_mul_pd(m[j], _mm256_set1_pd(a_stay[j]));
      const __m256d B = j > 0 ? _mm256_mul_pd(m[j - 1], _mm256_set1_pd(a_move[j])) : zero;
      const __m256d EA = _mm256_blendv_pd(nomass, E[j], _mm256_cmp_pd(A, zero, _CMP_GT_OQ));
      const __m256d EB = j > 0 ? _mm256_blendv_pd(nomass, E[j - 1], _mm256_cmp_pd(B, zero, _CMP_GT_OQ)) : nomass;
      const __m256d d = _mm256_sub_pd(EA, EB);
      const __m256d ad = _mm256_and_pd(d, absmask);
      // 2^-|d| from its exponent bits, 0 below 2^-1022
      const __m256i k = _mm256_sub_epi64(_mm256_castpd_si256(_mm256_sub_pd(magic, ad)), _mm256_castpd_si256(magic));
      const __m256d small = _mm256_and_pd(_mm256_castsi256_pd(_mm256_slli_epi64(_mm256_add_epi64(k, bias), 52)),
                                          _mm256_cmp_pd(ad, lim, _CMP_LE_OQ));
      const __m256d ge = _mm256_cmp_pd(d, zero, _CMP_GE_OQ);
      const __m256d v = _mm256_fmadd_pd(_mm256_blendv_pd(A, B, ge), small, _mm256_blendv_pd(B, A, ge));
      E[j] = _mm256_add_pd(_mm256_max_pd(EA, EB), _mm256_loadu_pd(bet + 4 * j));
      renormalise(_mm256_mul_pd(v, _mm256_loadu_pd(bmt + 4 * j)), m[j], E[j]);
    }
    const int ending = ending_at(T, t);
    if (ending) keep_mantissas(m, E, K, ending, fin);
  }
  // p(x) = sum_i alpha_T(i) e(i), per lane, on the largest exponent among the end states with mass
  for (int l = 0; l < 4; ++l) {
    double emax = kNoMass;
    for (Index j = 0; j < K; ++j)
      if (end[j] > 0.0 && fin[4 * j + l] > 0.0) emax = std::max(emax, fin[4 * (K + j) + l]);
    double s = 0.0;
    if (emax > kNoMass)
      for (Index j = 0; j < K; ++j)
        if (end[j] > 0.0 && fin[4 * j + l] > 0.0) s += fin[4 * j + l] * end[j] * std::exp2(fin[4 * (K + j) + l] - emax);
    out[l] = s > 0.0 ? std::log(s) + emax * 0.69314718055994530942 : -std::numeric_limits<double>::infinity();
  }
  return true;
}

__attribute__((target("avx2,fma"))) void viterbi_ltr2_lanes_avx2(const double* lb4, const Index* T, Index K,
                                                                 const double* log_pi, const double* log_band, Index kp,
                                                                 double* work, unsigned char* moves, double* last4) {
  const __m256d vninf = _mm256_set1_pd(-std::numeric_limits<double>::infinity());
  __m256d* d = reinterpret_cast<__m256d*>(work);  // delta_t(j) of the four lanes (K)
  const Index tmax = std::max(std::max(T[0], T[1]), std::max(T[2], T[3]));
  // delta_0 = log pi + log b_0 (Rabiner (1989) eq. 32a)
  for (Index j = 0; j < K; ++j) d[j] = _mm256_add_pd(_mm256_set1_pd(log_pi[j]), _mm256_loadu_pd(lb4 + 4 * j));
  keep_ending_lanes(d, K, ending_at(T, 0), last4);
  for (Index t = 1; t < tmax; ++t) {
    const double* lbt = lb4 + 4 * t * K;
    unsigned char* mv = moves + t * K;
    for (Index j = K - 1; j >= 0; --j) {
      // viterbi_ltr2_avx2's rule: the candidate i = j - 1 first, i = j only if strictly better
      const __m256d move = _mm256_add_pd(j > 0 ? d[j - 1] : vninf, _mm256_set1_pd(log_band[kp + j]));
      const __m256d stay = _mm256_add_pd(d[j], _mm256_set1_pd(log_band[j]));
      const __m256d better = _mm256_cmp_pd(stay, move, _CMP_GT_OQ);
      mv[j] = static_cast<unsigned char>(~_mm256_movemask_pd(better) & 15);
      d[j] = _mm256_add_pd(_mm256_blendv_pd(move, stay, better), _mm256_loadu_pd(lbt + 4 * j));
    }
    const int ending = ending_at(T, t);
    if (ending) keep_ending_lanes(d, K, ending, last4);
  }
}

}  // namespace hmmotion::hmm::kernels

#else
#include <stdexcept>
namespace hmmotion::hmm::kernels {
// never called: cpu_has_avx2_fma() is false off x86-64
void diag_emissions_states_avx2(const double*, Index, const double*, const double*, const double*, Index, Index, Index,
                                double*) {
  throw std::logic_error("AVX2 kernel called on a non-x86 build");
}
void full_emissions_states_avx2(const double*, Index, const double*, const double*, const double*, Index, Index, Index,
                                double*) {
  throw std::logic_error("AVX2 kernel called on a non-x86 build");
}
void moments_avx2(const double*, Index, Index, Index, const double*, double, double*, double*) {
  throw std::logic_error("AVX2 kernel called on a non-x86 build");
}
double banded_log_forward_avx2(const double*, Index, Index, Index, const double*, const double*, const double*, Index,
                               Index, Index, double*) {
  throw std::logic_error("AVX2 kernel called on a non-x86 build");
}
void viterbi_ltr2_avx2(const double*, Index, Index, Index, const double*, const double*, Index, int*, Index, double*) {
  throw std::logic_error("AVX2 kernel called on a non-x86 build");
}
void emissions_lanes_avx2(const double*, Index, Index, Index, bool, const double*, const Index*, double*, const char*) {
  throw std::logic_error("AVX2 kernel called on a non-x86 build");
}
void log_forward_ltr2_lanes_avx2(const double*, const Index*, Index, const double*, const double*, const double*, Index,
                                 double*, double*) {
  throw std::logic_error("AVX2 kernel called on a non-x86 build");
}
bool scaled_forward_ltr2_lanes_avx2(const double*, const Index*, Index, const double*, const double*, const double*,
                                    const double*, double*, double*, double*) {
  throw std::logic_error("AVX2 kernel called on a non-x86 build");
}
void viterbi_ltr2_lanes_avx2(const double*, const Index*, Index, const double*, const double*, Index, double*,
                             unsigned char*, double*) {
  throw std::logic_error("AVX2 kernel called on a non-x86 build");
}
void full_emissions_avx2(const double*, const double*, const double*, const double*, Index, Index, Index, Index,
                         double*) {
  throw std::logic_error("AVX2 kernel called on a non-x86 build");
}
bool banded_forward_avx2(BandedPass&) { throw std::logic_error("AVX2 kernel called on a non-x86 build"); }
bool banded_backward_avx2(BandedPass&) { throw std::logic_error("AVX2 kernel called on a non-x86 build"); }
}  // namespace hmmotion::hmm::kernels
#endif
