// The Gaussian log-density of one state for four frames, one per AVX2 lane, from the state's parameters
// replicated in four lanes (memory operands, no broadcast per use): the per-state step of the lockstep kernels
// (private to cpp/src/hmm/: inline functions with a target attribute, callable only from AVX2 code after a CPU
// check, like hmmotion/core/detail/exp_avx2.hpp). It repeats the operations of diag_emissions_states_avx2 / full_states
// in kernels_avx2.cpp lane by lane, so the densities equal theirs bit for bit. Used by batch.cpp (scoring, Viterbi) and
// lockstep_avx2.cpp (training).
#pragma once

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>

#include "hmmotion/core/types.hpp"

namespace hmmotion::hmm::kernels {

/// The four lanes' frame xt (d lane vectors), held in registers by the callers that evaluate many states at it:
/// the states' loops then load only the parameters (the frame's loads are not repeated per state, which the
/// compiler cannot do by itself where the loop stores densities through a pointer that might alias xt).
template <int DN>
struct FrameLanes {
  __m256d x[DN > 0 ? DN : 16];
  const double* xt;
  __attribute__((target("avx2,fma"))) inline void load(const double* p, Index d) {
    xt = p;
    if constexpr (DN > 0)
      for (int q = 0; q < DN; ++q) x[q] = _mm256_loadu_pd(p + 4 * q);
    (void)d;
  }
  __attribute__((target("avx2,fma"))) inline __m256d at(Index q) const {
    if constexpr (DN > 0) return x[q];
    return _mm256_loadu_pd(xt + 4 * q);
  }
};

/// log N(x; mu, Sigma) of the four lanes' frames (FrameLanes) from the state's replicated row p: 4-lane rows of
/// mu (d), then 0.5 / sigma^2 (d, diagonal) or the pairs U(p, q), p <= q, in the order q = 0..d-1, p = 0..q (U =
/// L^{-T}, full), then log_norm. DN > 0: d known at compile time.
template <bool Full, int DN>
__attribute__((target("avx2,fma"))) inline __m256d density_lanes(const FrameLanes<DN>& xf, const double* p,
                                                                 Index d_rt) {
  const Index d = DN > 0 ? DN : d_rt;
  if (!Full) {
    __m256d a0 = _mm256_setzero_pd(), a1 = _mm256_setzero_pd();
    Index j = 0;
    for (; j + 1 < d; j += 2) {
      const __m256d e0 = _mm256_sub_pd(xf.at(j), _mm256_loadu_pd(p + 4 * j));
      const __m256d e1 = _mm256_sub_pd(xf.at(j + 1), _mm256_loadu_pd(p + 4 * (j + 1)));
      a0 = _mm256_fmadd_pd(_mm256_mul_pd(e0, e0), _mm256_loadu_pd(p + 4 * (d + j)), a0);
      a1 = _mm256_fmadd_pd(_mm256_mul_pd(e1, e1), _mm256_loadu_pd(p + 4 * (d + j + 1)), a1);
    }
    if (j < d) {
      const __m256d e0 = _mm256_sub_pd(xf.at(j), _mm256_loadu_pd(p + 4 * j));
      a0 = _mm256_fmadd_pd(_mm256_mul_pd(e0, e0), _mm256_loadu_pd(p + 4 * (d + j)), a0);
    }
    return _mm256_sub_pd(_mm256_loadu_pd(p + 8 * d), _mm256_add_pd(a0, a1));
  }
  __m256d e[DN > 0 ? DN : 16];
  for (Index q = 0; q < d; ++q) e[q] = _mm256_sub_pd(xf.at(q), _mm256_loadu_pd(p + 4 * q));
  const double* u = p + 4 * d;
  __m256d s0 = _mm256_setzero_pd(), s1 = _mm256_setzero_pd();
  for (Index q = 0; q < d; ++q) {
    __m256d z0 = _mm256_mul_pd(e[0], _mm256_loadu_pd(u)), z1 = _mm256_setzero_pd();
    u += 4;
    Index r = 1;
    for (; r + 1 <= q; r += 2) {
      z0 = _mm256_fmadd_pd(e[r], _mm256_loadu_pd(u), z0);
      z1 = _mm256_fmadd_pd(e[r + 1], _mm256_loadu_pd(u + 4), z1);
      u += 8;
    }
    if (r <= q) {
      z0 = _mm256_fmadd_pd(e[r], _mm256_loadu_pd(u), z0);
      u += 4;
    }
    const __m256d z = _mm256_add_pd(z0, z1);
    if (q & 1)
      s1 = _mm256_fmadd_pd(z, z, s1);
    else
      s0 = _mm256_fmadd_pd(z, z, s0);
  }
  return _mm256_fnmadd_pd(_mm256_set1_pd(0.5), _mm256_add_pd(s0, s1), _mm256_loadu_pd(u));
}

}  // namespace hmmotion::hmm::kernels
#endif
