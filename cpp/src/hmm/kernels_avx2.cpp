// AVX2+FMA builds of the kernels in kernels.hpp; callers check detail::cpu_has_avx2_fma() first.
#include "kernels.hpp"

#include <cmath>
#include <limits>

#include "hmmotion/core/fast_exp.hpp"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>

namespace hmmotion::hmm::kernels {


namespace {
// lanes [0, n) of v into out (n in 1..4)
__attribute__((target("avx2,fma"))) inline void store_head(double* out, __m256d v, Index n) {
  if (n >= 4) {
    _mm256_storeu_pd(out, v);
    return;
  }
  const __m256i lane = _mm256_set_epi64x(3, 2, 1, 0);
  const __m256i mask = _mm256_cmpgt_epi64(_mm256_set1_epi64x(n), lane);
  _mm256_maskstore_pd(out, mask, v);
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
__attribute__((target("avx2,fma"))) inline __m256d exp_pair(int c, __m256d r) {
  return _mm256_fmadd_pd(_mm256_set1_pd(hmmotion::detail::kExpC[c + 1]), r, _mm256_set1_pd(hmmotion::detail::kExpC[c]));
}
// e^x for x <= 0 (the kernel of core/fast_exp.cpp): 0 below -708 and for -inf
__attribute__((target("avx2,fma"))) inline __m256d exp_nonpositive(__m256d x0) {
  using namespace hmmotion::detail;
  const __m256d lo = _mm256_set1_pd(-708.0);
  const __m256d magic = _mm256_set1_pd(kMagic);
  const __m256d keep = _mm256_cmp_pd(x0, lo, _CMP_GT_OQ);
  const __m256d xc = _mm256_max_pd(x0, lo);
  const __m256d t = _mm256_fmadd_pd(xc, _mm256_set1_pd(kLog2e), magic);
  const __m256d nn = _mm256_sub_pd(t, magic);
  const __m256d r = _mm256_fnmadd_pd(nn, _mm256_set1_pd(kLn2Lo), _mm256_fnmadd_pd(nn, _mm256_set1_pd(kLn2Hi), xc));
  const __m256d r2 = _mm256_mul_pd(r, r), r4 = _mm256_mul_pd(r2, r2), r8 = _mm256_mul_pd(r4, r4);
  const __m256d q0 = _mm256_fmadd_pd(exp_pair(2, r), r2, exp_pair(0, r));
  const __m256d q1 = _mm256_fmadd_pd(exp_pair(6, r), r2, exp_pair(4, r));
  const __m256d q2 = _mm256_fmadd_pd(exp_pair(10, r), r2, exp_pair(8, r));
  const __m256d s0 = _mm256_fmadd_pd(q1, r4, q0), s1 = _mm256_fmadd_pd(exp_pair(12, r), r4, q2);
  const __m256d p = _mm256_fmadd_pd(s1, r8, s0);
  const __m256i ni = _mm256_sub_epi64(_mm256_castpd_si256(t), _mm256_castpd_si256(magic));
  const __m256d scale = _mm256_castsi256_pd(_mm256_slli_epi64(_mm256_add_epi64(ni, _mm256_set1_epi64x(1023)), 52));
  return _mm256_and_pd(_mm256_mul_pd(p, scale), keep);
}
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
  const __m256d p01 = _mm256_fmadd_pd(HMMOTION_C(1), z2, HMMOTION_C(0)), p23 = _mm256_fmadd_pd(HMMOTION_C(3), z2, HMMOTION_C(2));
  const __m256d p45 = _mm256_fmadd_pd(HMMOTION_C(5), z2, HMMOTION_C(4)), p67 = _mm256_fmadd_pd(HMMOTION_C(7), z2, HMMOTION_C(6));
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
  // la_0 = log pi + lb_0 (eq. A.1)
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
        s = _mm256_add_pd(one, exp_nonpositive(_mm256_sub_pd(mn, _mm256_and_pd(mx, live))));
      } else {
        mx = vninf;
        for (Index w = 0; w < width; ++w) mx = _mm256_max_pd(mx, v(w));
        const __m256d ms = _mm256_and_pd(mx, _mm256_cmp_pd(mx, vninf, _CMP_GT_OQ));  // 0 where no mass
        s = _mm256_setzero_pd();
        for (Index w = 0; w < width; ++w) s = _mm256_add_pd(s, exp_nonpositive(_mm256_sub_pd(v(w), ms)));
      }
      // la_t(j) = lb_t(j) + m + log s (eq. A.2), s >= 1; -inf where no predecessor has mass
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
}  // namespace hmmotion::hmm::kernels
#endif
