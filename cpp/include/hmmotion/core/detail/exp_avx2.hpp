// The AVX2+FMA exp kernel shared by cpp/src/core/fast_exp.cpp and the hmm area's SIMD kernels (cpp/src/hmm/simd/).
// Public-internal (namespace hmmotion::detail, not part of the API): inline functions with a target attribute,
// callable only from AVX2 code after a CPU check (detail::cpu_has_avx2_fma).
#pragma once

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>

#include "hmmotion/core/fast_exp.hpp"

namespace hmmotion::detail {

__attribute__((target("avx2,fma"))) inline __m256d exp_pair_pd4(int c, __m256d r) {
  return _mm256_fmadd_pd(_mm256_set1_pd(kExpC[c + 1]), r, _mm256_set1_pd(kExpC[c]));
}

/// e^r for |r| <= ln 2 / 2 (the reduced argument of exp_pd4), its polynomial alone
__attribute__((target("avx2,fma"))) inline __m256d exp_reduced_pd4(__m256d r) {
  const __m256d r2 = _mm256_mul_pd(r, r), r4 = _mm256_mul_pd(r2, r2), r8 = _mm256_mul_pd(r4, r4);
  const __m256d q0 = _mm256_fmadd_pd(exp_pair_pd4(2, r), r2, exp_pair_pd4(0, r));
  const __m256d q1 = _mm256_fmadd_pd(exp_pair_pd4(6, r), r2, exp_pair_pd4(4, r));
  const __m256d q2 = _mm256_fmadd_pd(exp_pair_pd4(10, r), r2, exp_pair_pd4(8, r));
  const __m256d s0 = _mm256_fmadd_pd(q1, r4, q0), s1 = _mm256_fmadd_pd(exp_pair_pd4(12, r), r4, q2);
  return _mm256_fmadd_pd(s1, r8, s0);
}

/// e^x for four lanes (the accuracy of fast_exp.hpp); 0 below -708 and for -inf, clamped at 709 (callers fix
/// larger inputs and NaN themselves where they can occur).
__attribute__((target("avx2,fma"))) inline __m256d exp_pd4(__m256d x0) {
  const __m256d lo = _mm256_set1_pd(-708.0), hi = _mm256_set1_pd(709.0);
  const __m256d magic = _mm256_set1_pd(kMagic);
  const __m256d keep = _mm256_cmp_pd(x0, lo, _CMP_GT_OQ);  // false for NaN and tiny inputs
  const __m256d xc = _mm256_min_pd(_mm256_max_pd(x0, lo), hi);
  const __m256d t = _mm256_fmadd_pd(xc, _mm256_set1_pd(kLog2e), magic);
  const __m256d nn = _mm256_sub_pd(t, magic);
  const __m256d r = _mm256_fnmadd_pd(nn, _mm256_set1_pd(kLn2Lo), _mm256_fnmadd_pd(nn, _mm256_set1_pd(kLn2Hi), xc));
  const __m256d p = exp_reduced_pd4(r);
  const __m256i ni = _mm256_sub_epi64(_mm256_castpd_si256(t), _mm256_castpd_si256(magic));
  const __m256d scale = _mm256_castsi256_pd(_mm256_slli_epi64(_mm256_add_epi64(ni, _mm256_set1_epi64x(1023)), 52));
  return _mm256_and_pd(_mm256_mul_pd(p, scale), keep);
}

}  // namespace hmmotion::detail
#endif
