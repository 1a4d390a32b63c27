// AVX2+FMA lockstep E-step (kernels.hpp, LockstepPass): the scaled forward-backward pass of four sequences at
// once, one per lane, and the posterior-weighted moment sums. Callers check detail::cpu_has_avx2_fma() first.
// Compiled for AVX2 by target attributes only (no Eigen types), as kernels_avx2.cpp.
#include "kernels.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "hmmotion/core/detail/exp_avx2.hpp"
#include "lanes_avx2.hpp"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>

#define HMMOTION_AVX2 __attribute__((target("avx2,fma")))

namespace hmmotion::hmm::kernels {

namespace {
constexpr double kTiny = 1e-290;  // as forward_backward.cpp's smallest scaling factor
// |sum_j alpha_t(j) beta_t(j) - 1| above this flags a lane: rounding keeps it below ~1e-11 even at 10^5 frames
constexpr double kIdentityTol = 1e-8;
// b_t(j) is taken as 0 where log b_t(j) - m_t < -kSkip in all four lanes (no exp: most states of a left-to-right
// model at most frames); that drops at most e^-kSkip beta_t(j) / c_t of the frame's unit mass, so a lane fails
// when beta_t(j) / c_t exceeds kDropBound = 1e-12 e^kSkip at such a state (the dropped mass could matter)
constexpr double kSkip = 60.0;
constexpr double kDropBound = 1.1420073898156842e14;  // 1e-12 e^60

HMMOTION_AVX2 inline double lane(__m256d v, int l) {
  alignas(32) double a[4];
  _mm256_store_pd(a, v);
  return a[l];
}
HMMOTION_AVX2 inline double hsum4(__m256d a) {
  const __m128d s = _mm_add_pd(_mm256_castpd256_pd128(a), _mm256_extractf128_pd(a, 1));
  return _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(s, s)));
}

// Per-state parameters of each lane's model (the same model in every lane for one model's E-step, four models
// for several trained at once) interleaved by lane, so that the per-state loops take them as memory operands:
// for state j, rows of 4 at rep + j * stride: mu (D), then 0.5 / sigma^2 (D, diagonal) or the pairs U(p, q),
// p <= q, in the order q = 0..D-1, p = 0..q (full), then log_norm; after the K states the band's a(j - o, j) and
// a(i, i + o) (width x K each), then pi (K) and the end states (K).
inline Index rep_stride(const LockstepPass& p) { return 4 * (p.D + (p.full ? p.D * (p.D + 1) / 2 : p.D) + 1); }
inline const double* rep_pi(const LockstepPass& p, const double* rep) {
  return rep + p.K * rep_stride(p) + 8 * p.width * p.K;
}
inline const double* rep_end(const LockstepPass& p, const double* rep) { return rep_pi(p, rep) + 4 * p.K; }

// every lane's value v at r[0..3] (`all`: the four lanes share one model, one vector store) or lane l's alone
template <bool All>
HMMOTION_AVX2 inline void put(double* r, double v) {
  if constexpr (All)
    _mm256_storeu_pd(r, _mm256_set1_pd(v));
  else
    *r = v;
}

template <bool All>
HMMOTION_AVX2 void replicate_lanes(const LockstepPass& p, double* rep) {
  const Index K = p.K, D = p.D, sj = rep_stride(p), ld = p.ld;
  for (int l = 0; l < (All ? 1 : 4); ++l) {
    const LockstepParams& m = p.params[l];
    for (Index j = 0; j < K; ++j) {
      double* r = rep + j * sj + l;
      const double* mu = m.mean + j * ld;
      for (Index d = 0; d < D; ++d) put<All>(r + 4 * d, mu[d]);
      r += 4 * D;
      if (p.full) {
        const double* u = m.whiten + j * D * ld;
        for (Index q = 0; q < D; ++q)
          for (Index pp = 0; pp <= q; ++pp, r += 4) put<All>(r, u[pp * ld + q]);
      } else {
        for (Index d = 0; d < D; ++d, r += 4) put<All>(r, m.half_precision[j * ld + d]);
      }
      put<All>(r, m.log_norm[j]);
    }
    double* band = rep + K * sj + l;
    for (Index i = 0; i < p.width * K; ++i) {
      put<All>(band + 4 * i, m.band_in[i]);
      put<All>(band + 4 * (p.width * K + i), m.band_out[i]);
    }
    double* pe = rep + K * sj + 8 * p.width * K + l;
    for (Index j = 0; j < K; ++j) {
      put<All>(pe + 4 * j, m.pi[j]);
      put<All>(pe + 4 * (K + j), m.end[j]);
    }
  }
}

HMMOTION_AVX2 void replicate(const LockstepPass& p, double* rep) {
  const LockstepParams& a = p.params[0];
  bool all = true;
  for (int l = 1; l < 4; ++l) {
    const LockstepParams& b = p.params[l];
    all = all && b.mean == a.mean && b.half_precision == a.half_precision && b.whiten == a.whiten &&
          b.log_norm == a.log_norm && b.pi == a.pi && b.end == a.end && b.band_in == a.band_in &&
          b.band_out == a.band_out;
  }
  if (all)
    replicate_lanes<true>(p, rep);
  else
    replicate_lanes<false>(p, rep);
}

// forward pass: alpha holds the unnormalised alpha~_t = (alpha^_{t-1} A) .* b_t, whose sum is c_t, and
// alpha^_t = alpha~_t / c_t (the scaling of Rabiner (1989) eq. 91, applied by the next frame and by the backward pass);
// lanes past their end get c_t = 1 and alpha~_t = alpha^_{t-1}. Returns the lanes' ok mask, c_end in `c_end`.
template <bool Full, int DN>
HMMOTION_AVX2 __m256d forward(LockstepPass& p, const double* rep, __m256d& c_end) {
  const Index K = p.K, F = p.F, T = p.T, D = p.D, width = p.width, blo = p.blo, bhi = p.width - 1 - p.blo;
  const Index sj = rep_stride(p);
  const double* band_in = rep + K * sj;
  const double* const pi = rep_pi(p, rep);
  const double* const end = rep_end(p, rep);
  double* const alpha = p.alpha;
  double* const b = p.b;
  double* const inv_c = p.inv_c;
  Index* const hull = p.hull;
  const double* const v = p.v;
  const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0);
  const __m256d all = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
  const __m256d lenv = _mm256_set_pd(static_cast<double>(p.len[3]), static_cast<double>(p.len[2]),
                                     static_cast<double>(p.len[1]), static_cast<double>(p.len[0]));
  const __m256d floor = _mm256_set1_pd(-kSkip);
  const __m256d tiny = _mm256_set1_pd(kTiny), dmax = _mm256_set1_pd(std::numeric_limits<double>::max());
  const __m256i exp_mask = _mm256_set1_epi64x(0x7ffLL << 52), e1022 = _mm256_set1_epi64x(1022);
  const __m256i half_bits = _mm256_set1_epi64x(1022LL << 52);
  __m256d offset = zero, mantissa = one, ok = all, ic_prev = one;
  __m256i exponent = _mm256_setzero_si256();
  // states that can still finish: dist[j] = fewest transitions from j to an end state (over the edges and end
  // states of any lane's model), and for r remaining transitions the hull [lo_r[r], hi_r[r]) of the states with
  // dist <= r (r >= K - 1: every state that can finish at all). A state outside it at frame t has beta_t = 0 in
  // exact arithmetic, so leaving its alpha out changes no complete path (the last K frames of a left-to-right
  // model skip up to half their states).
  Index* const dist = p.reach;
  Index* const lo_r = p.reach + K;
  Index* const hi_r = p.reach + 2 * K + 1;
  {
    const double* band_out = rep + K * sj + lane_at(width, 0, K);
    const double* end = rep_end(p, rep);
    const Index unreachable = std::numeric_limits<Index>::max() / 2;
    for (Index j = 0; j < K; ++j) {
      const double* e = end + 4 * j;
      dist[j] = (e[0] > 0.0 || e[1] > 0.0 || e[2] > 0.0 || e[3] > 0.0) ? 0 : unreachable;
    }
    for (bool changed = true; changed;) {  // Bellman-Ford over the band (at most K rounds)
      changed = false;
      for (Index i = 0; i < K; ++i)
        for (Index w = 0; w < width; ++w) {
          const Index j = i + (w - blo);
          if (j < 0 || j >= K || dist[j] + 1 >= dist[i]) continue;
          const double* a = band_out + lane_at(w, i, K);
          if (a[0] > 0.0 || a[1] > 0.0 || a[2] > 0.0 || a[3] > 0.0) {
            dist[i] = dist[j] + 1;
            changed = true;
          }
        }
    }
    for (Index r = 0; r <= K; ++r) {
      lo_r[r] = K;
      hi_r[r] = 0;
      for (Index j = 0; j < K; ++j)
        if (dist[j] <= r) {
          lo_r[r] = std::min(lo_r[r], j);
          hi_r[r] = j + 1;
        }
    }
  }
  const bool ltr1 = blo == 0 && width == 2;  // left-to-right without skips
  Index* const span_lo = p.span;
  Index* const span_hi = p.span + K;
  for (Index j = 0; j < K; ++j) {
    span_lo[j] = T;
    span_hi[j] = 0;
  }
  Index rlo = p.start_lo, rhi = p.start_hi;
  for (Index t = 0; t < T; ++t) {
    // the states reachable from a start state at t and able to finish in the T - 1 - t transitions left
    const Index rem = std::min<Index>(T - 1 - t, K);
    const Index lo = std::max(rlo, lo_r[rem]), hi = std::max(lo, std::min(rhi, hi_r[rem]));
    const __m256d act = _mm256_cmp_pd(_mm256_set1_pd(static_cast<double>(t)), lenv, _CMP_LT_OQ);
    const bool every = _mm256_movemask_pd(act) == 0xf;  // no lane has ended (the common case)
    const double* vt = v + lane_at(t, 0, F);
    double* bt = b + lane_at(t, 0, K);
    double* at = alpha + lane_at(t, 0, K);
    const double* ap = t > 0 ? alpha + lane_at(t - 1, 0, K) : nullptr;
    if (t + 4 < T) {  // the frame four ahead, all its features (for the moment sums after this pass too): the
      // group's features come from L3 or memory, and waiting for them was a fifth of this pass
      const char* ahead = reinterpret_cast<const char*>(v + lane_at(t + 4, 0, F));
      for (Index q = 0; q < 4 * F; q += 8) _mm_prefetch(ahead + 8 * q, _MM_HINT_T0);
    }
    hull[2 * t] = lo;
    hull[2 * t + 1] = hi;
    // log densities of the reachable states and the frame's maximum m_t over them (the frame in registers)
    __m256d mx = _mm256_set1_pd(-std::numeric_limits<double>::infinity());
    FrameLanes<DN> xf;
    xf.load(vt, D);
    for (Index j = lo; j < hi; ++j) {
      const __m256d lb = density_lanes<Full, DN>(xf, rep + j * sj, D);
      _mm256_storeu_pd(bt + 4 * j, lb);
      mx = _mm256_max_pd(mx, lb);
    }
    for (Index j = 0; j < lo; ++j) {
      _mm256_storeu_pd(bt + 4 * j, zero);
      _mm256_storeu_pd(at + 4 * j, zero);
    }
    for (Index j = hi; j < K; ++j) {
      _mm256_storeu_pd(bt + 4 * j, zero);
      _mm256_storeu_pd(at + 4 * j, zero);
    }
    // b_t = exp(log b_t - m_t); alpha~_t = (alpha^_{t-1} A) .* b_t (Rabiner (1989) eqs. 19-20), by diagonals of the
    // band
    __m256d s0 = zero, s1 = zero;
    for (Index j = lo; j < hi; ++j) {
      const __m256d dl = _mm256_sub_pd(_mm256_loadu_pd(bt + 4 * j), mx);
      if (every && _mm256_movemask_pd(_mm256_cmp_pd(dl, floor, _CMP_GT_OQ)) == 0) {
        // below e^-kSkip in every lane: b_t(j) = 0 (checked by the backward pass against beta_t(j) / c_t)
        _mm256_storeu_pd(bt + 4 * j, zero);
        _mm256_storeu_pd(at + 4 * j, zero);
        continue;
      }
      const __m256d bv = hmmotion::detail::exp_pd4(dl);
      _mm256_storeu_pd(bt + 4 * j, bv);
      span_lo[j] = std::min(span_lo[j], t);
      span_hi[j] = t + 1;
      __m256d pre;
      if (t == 0) {
        pre = _mm256_loadu_pd(pi + 4 * j);
      } else if (ltr1) {  // (the same operations as the loop below for width 2, blo 0)
        pre = _mm256_mul_pd(_mm256_loadu_pd(band_in + lane_at(0, j, K)), _mm256_loadu_pd(ap + 4 * j));
        if (j > 0)
          pre = _mm256_fmadd_pd(_mm256_loadu_pd(band_in + lane_at(1, j, K)), _mm256_loadu_pd(ap + 4 * (j - 1)), pre);
        pre = _mm256_mul_pd(pre, ic_prev);
      } else {
        pre = zero;
        for (Index w = 0; w < width; ++w) {
          const Index src = j - (w - blo);
          if (src >= 0 && src < K)
            pre = _mm256_fmadd_pd(_mm256_loadu_pd(band_in + lane_at(w, j, K)), _mm256_loadu_pd(ap + 4 * src), pre);
        }
        pre = _mm256_mul_pd(pre, ic_prev);
      }
      __m256d av = _mm256_mul_pd(pre, bv);
      if (!every && t > 0) av = _mm256_blendv_pd(_mm256_mul_pd(_mm256_loadu_pd(ap + 4 * j), ic_prev), av, act);
      _mm256_storeu_pd(at + 4 * j, av);
      if (j & 1)
        s1 = _mm256_add_pd(s1, av);
      else
        s0 = _mm256_add_pd(s0, av);
    }
    // c_t (1 for lanes past their end)
    const __m256d c = _mm256_blendv_pd(one, _mm256_add_pd(s0, s1), act);
    const __m256d good = _mm256_and_pd(_mm256_cmp_pd(c, tiny, _CMP_GT_OQ), _mm256_cmp_pd(c, dmax, _CMP_LE_OQ));
    ok = _mm256_and_pd(ok, good);
    ic_prev = _mm256_div_pd(one, c);
    _mm256_storeu_pd(inv_c + 4 * t, ic_prev);
    offset = _mm256_add_pd(offset, _mm256_and_pd(mx, act));
    // prod_t c_t as mantissa 2^exponent (no log per frame)
    const __m256i bits = _mm256_castpd_si256(_mm256_mul_pd(mantissa, c));
    exponent = _mm256_add_epi64(exponent, _mm256_sub_epi64(_mm256_srli_epi64(bits, 52), e1022));
    mantissa = _mm256_castsi256_pd(_mm256_or_si256(_mm256_andnot_si256(exp_mask, bits), half_bits));
    rlo = std::max<Index>(0, rlo - blo);
    rhi = std::min<Index>(K, rhi + bhi);
  }
  // the end factor c_end = sum_j alpha^_T(j) e(j) of each lane (its frozen last frame)
  const double* al = alpha + lane_at(T - 1, 0, K);
  __m256d ce = zero;
  for (Index j = 0; j < K; ++j) ce = _mm256_fmadd_pd(_mm256_loadu_pd(al + 4 * j), _mm256_loadu_pd(end + 4 * j), ce);
  ce = _mm256_mul_pd(ce, ic_prev);
  ok = _mm256_and_pd(ok, _mm256_and_pd(_mm256_cmp_pd(ce, tiny, _CMP_GT_OQ), _mm256_cmp_pd(ce, dmax, _CMP_LE_OQ)));
  c_end = _mm256_blendv_pd(one, ce, ok);
  alignas(32) long long ex[4];
  _mm256_store_si256(reinterpret_cast<__m256i*>(ex), exponent);
  for (int l = 0; l < 4; ++l)
    p.loglik[l] = lane(offset, l) + std::log(lane(mantissa, l)) + static_cast<double>(ex[l]) * 0.69314718055994530942 +
                  std::log(lane(c_end, l));
  return ok;
}

// backward pass: gamma into alpha (alpha^_t .* beta_t, zero past a lane's end), transition sums into acc;
// returns the lanes' ok mask
HMMOTION_AVX2 __m256d backward(LockstepPass& p, const double* rep, __m256d c_end, __m256d ok) {
  const Index K = p.K, T = p.T, width = p.width, blo = p.blo;
  const double* const pi = rep_pi(p, rep);
  const double* const end = rep_end(p, rep);
  const double* band_out = rep + K * rep_stride(p) + lane_at(width, 0, K);
  double* const alpha = p.alpha;
  double* const b = p.b;
  double* const acc = p.acc;
  const double* const inv_c = p.inv_c;
  const Index* const hull = p.hull;
  const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0);
  const __m256d lenv = _mm256_set_pd(static_cast<double>(p.len[3]), static_cast<double>(p.len[2]),
                                     static_cast<double>(p.len[1]), static_cast<double>(p.len[0]));
  const __m256d tol = _mm256_set1_pd(kIdentityTol), big = _mm256_set1_pd(kDropBound);
  const __m256d dmax = _mm256_set1_pd(std::numeric_limits<double>::max());
  const __m256d sign = _mm256_set1_pd(-0.0);
  const __m256d inv_end = _mm256_div_pd(one, c_end);
  __m256d bad = zero;
  double* cur = p.beta;           // beta_t
  double* next = p.beta + 4 * K;  // beta_{t+1}
  for (Index j = 0; j < width * K; ++j) _mm256_storeu_pd(acc + 4 * j, zero);
  for (Index j = 0; j < 2 * K; ++j) _mm256_storeu_pd(p.beta + 4 * j, zero);  // finite outside the swept states
  const bool ltr1 = blo == 0 && width == 2;
  for (Index t = T - 1; t >= 0; --t) {
    const __m256d act = _mm256_cmp_pd(_mm256_set1_pd(static_cast<double>(t)), lenv, _CMP_LT_OQ);
    const __m256d ic = _mm256_loadu_pd(inv_c + 4 * t);
    double* at = alpha + lane_at(t, 0, K);
    if (t < T - 1 && t > 0 && ltr1 && _mm256_movemask_pd(act) == 0xf &&
        _mm256_movemask_pd(_mm256_cmp_pd(_mm256_set1_pd(static_cast<double>(t + 1)), lenv, _CMP_LT_OQ)) == 0xf) {
      // the common case in one sweep per frame: a left-to-right band without skips, every lane live at t and
      // t + 1 (so no blends), t > 0 (no start check): w, beta, the transition sums and gamma state by state,
      // from the last state down (w_{t+1}(i + 1) is the previous state's w), over frame t's reachable states
      // [g0, g1) and the one above (its w): outside them alpha_t = b_t = 0, so their beta_t is never used (it
      // only meets b_t = 0 at frame t - 1; the buffer keeps finite values there), and frame t + 1's reachable
      // states lie inside [g0, g1 + 1) (the hull's bounds grow by at most one state per frame)
      const double* b1 = b + lane_at(t + 1, 0, K);
      const __m256d ic1 = _mm256_loadu_pd(inv_c + 4 * (t + 1));
      const Index h0 = hull[2 * (t + 1)], h1 = hull[2 * (t + 1) + 1];
      const Index g0 = hull[2 * t], g1 = hull[2 * t + 1];
      __m256d w_up = zero, s0 = zero, s1 = zero;
      for (Index i = std::min(K, g1 + 1) - 1; i >= g0; --i) {
        const __m256d r = _mm256_mul_pd(_mm256_loadu_pd(next + 4 * i), ic1);
        const __m256d bv = _mm256_loadu_pd(b1 + 4 * i);
        if (i >= h0 && i < h1)
          bad =
              _mm256_or_pd(bad, _mm256_and_pd(_mm256_cmp_pd(bv, zero, _CMP_EQ_OQ), _mm256_cmp_pd(r, big, _CMP_GT_OQ)));
        const __m256d wi = _mm256_mul_pd(bv, r);
        if (i >= g1) {
          w_up = wi;
          continue;
        }
        const __m256d araw = _mm256_loadu_pd(at + 4 * i);
        const __m256d av = _mm256_mul_pd(araw, ic);
        const __m256d bs = _mm256_fmadd_pd(_mm256_loadu_pd(band_out + lane_at(0, i, K)), wi,
                                           _mm256_mul_pd(_mm256_loadu_pd(band_out + lane_at(1, i, K)), w_up));
        double* a0 = acc + lane_at(0, i, K);
        double* a1 = acc + lane_at(1, i, K);
        _mm256_storeu_pd(a0, _mm256_fmadd_pd(av, wi, _mm256_loadu_pd(a0)));
        _mm256_storeu_pd(a1, _mm256_fmadd_pd(av, w_up, _mm256_loadu_pd(a1)));
        bad = _mm256_or_pd(bad, _mm256_cmp_pd(bs, dmax, _CMP_GT_OQ));
        _mm256_storeu_pd(cur + 4 * i, bs);
        const __m256d g = _mm256_and_pd(_mm256_mul_pd(av, bs), _mm256_cmp_pd(araw, zero, _CMP_GT_OQ));
        _mm256_storeu_pd(at + 4 * i, g);
        if (i & 1)
          s1 = _mm256_add_pd(s1, g);
        else
          s0 = _mm256_add_pd(s0, g);
        w_up = wi;
      }
      const __m256d total = _mm256_add_pd(s0, s1);
      const __m256d near1 = _mm256_cmp_pd(_mm256_andnot_pd(sign, _mm256_sub_pd(total, one)), tol, _CMP_LE_OQ);
      bad = _mm256_or_pd(bad, _mm256_andnot_pd(near1, act));
      std::swap(cur, next);
      continue;
    }
    if (t == T - 1) {
      for (Index j = 0; j < K; ++j) _mm256_storeu_pd(cur + 4 * j, _mm256_mul_pd(_mm256_loadu_pd(end + 4 * j), inv_end));
    } else {
      // w_{t+1}(j) = b_{t+1}(j) beta_{t+1}(j) / c_{t+1} into b_{t+1}, zero for lanes past their end; a dropped
      // b_{t+1}(j) (zero inside the reachable hull) must not carry a beta / c that could matter
      const __m256d act1 = _mm256_cmp_pd(_mm256_set1_pd(static_cast<double>(t + 1)), lenv, _CMP_LT_OQ);
      const bool every = _mm256_movemask_pd(act1) == 0xf;
      double* b1 = b + lane_at(t + 1, 0, K);
      const __m256d ic1 = _mm256_loadu_pd(inv_c + 4 * (t + 1));
      const Index h0 = hull[2 * (t + 1)], h1 = hull[2 * (t + 1) + 1];
      for (Index j = 0; j < K; ++j) {
        const __m256d r = _mm256_mul_pd(_mm256_loadu_pd(next + 4 * j), ic1);
        const __m256d bv = _mm256_loadu_pd(b1 + 4 * j);
        if (j >= h0 && j < h1)
          bad = _mm256_or_pd(bad, _mm256_and_pd(act1, _mm256_and_pd(_mm256_cmp_pd(bv, zero, _CMP_EQ_OQ),
                                                                    _mm256_cmp_pd(r, big, _CMP_GT_OQ))));
        _mm256_storeu_pd(b1 + 4 * j, _mm256_and_pd(_mm256_mul_pd(bv, r), act1));
      }
      // beta_t(i) = sum_o a(i, i + o) w_{t+1}(i + o) (Rabiner (1989) eq. 25 scaled); acc(o, i) += alpha^_t(i) w_{t+1}(i
      // + o)
      for (Index i = 0; i < K; ++i) {
        const __m256d av = _mm256_mul_pd(_mm256_loadu_pd(at + 4 * i), ic);
        __m256d bs = zero;
        for (Index w = 0; w < width; ++w) {
          const Index dst = i + (w - blo);
          if (dst < 0 || dst >= K) continue;
          const __m256d wv = _mm256_loadu_pd(b1 + 4 * dst);
          bs = _mm256_fmadd_pd(_mm256_loadu_pd(band_out + lane_at(w, i, K)), wv, bs);
          double* ac = acc + lane_at(w, i, K);
          _mm256_storeu_pd(ac, _mm256_fmadd_pd(av, wv, _mm256_loadu_pd(ac)));
        }
        if (!every) bs = _mm256_blendv_pd(_mm256_mul_pd(_mm256_loadu_pd(end + 4 * i), inv_end), bs, act1);
        bad = _mm256_or_pd(bad, _mm256_and_pd(act, _mm256_cmp_pd(bs, dmax, _CMP_GT_OQ)));
        _mm256_storeu_pd(cur + 4 * i, bs);
      }
    }
    if (t == 0) {
      // a start state whose alpha_0 was dropped must not carry a beta_0 / c_0 that could matter either
      const __m256d ic0 = _mm256_max_pd(ic, one);
      for (Index j = 0; j < K; ++j) {
        const __m256d start = _mm256_and_pd(act, _mm256_cmp_pd(_mm256_loadu_pd(pi + 4 * j), zero, _CMP_GT_OQ));
        const __m256d r = _mm256_mul_pd(_mm256_loadu_pd(cur + 4 * j), ic0);
        bad =
            _mm256_or_pd(bad, _mm256_and_pd(start,
                                            _mm256_and_pd(_mm256_cmp_pd(_mm256_loadu_pd(at + 4 * j), zero, _CMP_EQ_OQ),
                                                          _mm256_cmp_pd(r, big, _CMP_GT_OQ))));
      }
    }
    // gamma_t = alpha^_t .* beta_t (0 * inf = 0 where alpha is zero), whose sum is 1 in exact arithmetic: checked,
    // and not divided by (it is 1 to within 1e-8, in practice 1e-13)
    const __m256d keep = act;
    __m256d s0 = zero, s1 = zero;
    for (Index j = 0; j < K; ++j) {
      const __m256d av = _mm256_loadu_pd(at + 4 * j);
      const __m256d g = _mm256_and_pd(_mm256_mul_pd(_mm256_mul_pd(av, ic), _mm256_loadu_pd(cur + 4 * j)),
                                      _mm256_and_pd(_mm256_cmp_pd(av, zero, _CMP_GT_OQ), keep));
      _mm256_storeu_pd(at + 4 * j, g);
      if (j & 1)
        s1 = _mm256_add_pd(s1, g);
      else
        s0 = _mm256_add_pd(s0, g);
    }
    const __m256d total = _mm256_add_pd(s0, s1);
    const __m256d near1 = _mm256_cmp_pd(_mm256_andnot_pd(sign, _mm256_sub_pd(total, one)), tol, _CMP_LE_OQ);
    bad = _mm256_or_pd(bad, _mm256_andnot_pd(near1, act));
    std::swap(cur, next);
  }
  return _mm256_andnot_pd(bad, ok);
}

template <bool Full, int DN>
HMMOTION_AVX2 bool run(LockstepPass& p) {
  replicate(p, p.rep);
  __m256d c_end = _mm256_setzero_pd();
  const __m256d fwd_ok = forward<Full, DN>(p, p.rep, c_end);
  const __m256d ok = backward(p, p.rep, c_end, fwd_ok);
  const int bits = _mm256_movemask_pd(ok);
  bool all = true;
  for (int l = 0; l < 4; ++l) {
    p.ok[l] = p.len[l] > 0 && ((bits >> l) & 1) && std::isfinite(p.loglik[l]);
    if (p.len[l] > 0 && !p.ok[l]) all = false;
  }
  return all;
}
}  // namespace

HMMOTION_AVX2 bool lockstep_pass_avx2(LockstepPass& p) {
  if (p.full) {
    switch (p.D) {
      case 2: return run<true, 2>(p);
      case 3: return run<true, 3>(p);
      case 6: return run<true, 6>(p);
      default: return run<true, 0>(p);
    }
  }
  switch (p.D) {
    case 2: return run<false, 2>(p);
    case 3: return run<false, 3>(p);
    case 6: return run<false, 6>(p);
    default: return run<false, 0>(p);
  }
}

namespace {
// features [f0, f0 + NB) of every state's moments (the accumulators stay in registers over the frames)
// (over each state's span of frames, without a test per frame: within it, 0 * v_t adds nothing, v_t being finite)
template <int NB>
HMMOTION_AVX2 void moments_block(const double* g, const double* v, Index K, Index F, const Index* span, Index f0,
                                 __m256d wv, __m256d keep, double* occ, double* m, Index ldm, Index n_out) {
  const __m256d zero = _mm256_setzero_pd();
  for (Index j = 0; j < K; ++j) {
    __m256d a[NB], oc = zero;
    for (int q = 0; q < NB; ++q) a[q] = zero;
    for (Index t = span[j]; t < span[K + j]; ++t) {
      __m256d gv = _mm256_and_pd(_mm256_loadu_pd(g + lane_at(t, j, K)), keep);
      gv = _mm256_mul_pd(gv, wv);
      oc = _mm256_add_pd(oc, gv);
      const double* vt = v + lane_at(t, f0, F);
      for (int q = 0; q < NB; ++q) a[q] = _mm256_fmadd_pd(gv, _mm256_loadu_pd(vt + 4 * q), a[q]);
    }
    double* mj = m + j * ldm;
    for (Index q = 0; q < NB && f0 + q < n_out; ++q) mj[f0 + q] += hsum4(a[q]);
    if (f0 == 0) occ[j] += hsum4(oc);
  }
}
}  // namespace

HMMOTION_AVX2 void lockstep_moments_avx2(const double* g, const double* v, Index T, Index K, Index F, const Index* span,
                                         const double w[4], double* occ, double* m, Index ldm, Index n_out) {
  (void)T;
  const __m256d wv = _mm256_set_pd(w[3], w[2], w[1], w[0]);
  const __m256d keep =
      _mm256_cmp_pd(wv, _mm256_setzero_pd(), _CMP_NEQ_OQ);  // bitwise: a dropped lane's NaN cannot leak
  Index f0 = 0;
  for (; F - f0 >= 12; f0 += 12) moments_block<12>(g, v, K, F, span, f0, wv, keep, occ, m, ldm, n_out);
  for (; F - f0 >= 8; f0 += 8) moments_block<8>(g, v, K, F, span, f0, wv, keep, occ, m, ldm, n_out);
  for (; F - f0 >= 4; f0 += 4) moments_block<4>(g, v, K, F, span, f0, wv, keep, occ, m, ldm, n_out);
}

}  // namespace hmmotion::hmm::kernels

#else
#include <stdexcept>
namespace hmmotion::hmm::kernels {
// never called: cpu_has_avx2_fma() is false off x86-64
bool lockstep_pass_avx2(LockstepPass&) { throw std::logic_error("AVX2 kernel called on a non-x86 build"); }
void lockstep_moments_avx2(const double*, const double*, Index, Index, Index, const Index*, const double*, double*,
                           double*, Index, Index) {
  throw std::logic_error("AVX2 kernel called on a non-x86 build");
}
}  // namespace hmmotion::hmm::kernels
#endif
