// Runtime dispatch of exp_inplace to an AVX2+FMA kernel on CPUs that have it. Only this function is compiled
// for AVX2 (a target attribute, no -mavx2 for the build): it touches raw double arrays, no Eigen types, so
// the Eigen alignment ABI shared with Pinocchio's wheel is unaffected (CONTRIBUTING.md, "Build flags": no
// -mavx2 builds).
#include "hmmotion/core/fast_exp.hpp"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>

#include "hmmotion/core/detail/exp_avx2.hpp"

namespace hmmotion::detail {

__attribute__((target("avx2,fma"))) void exp_inplace_avx2(double* x, Index n) {
  Index i = 0;
  const __m256d hi = _mm256_set1_pd(709.0);
  for (; i + 4 <= n; i += 4) {
    const __m256d a = _mm256_loadu_pd(x + i);
    _mm256_storeu_pd(x + i, exp_pd4(a));
    const int special =
        _mm256_movemask_pd(_mm256_or_pd(_mm256_cmp_pd(a, hi, _CMP_GT_OQ), _mm256_cmp_pd(a, a, _CMP_UNORD_Q)));
    if (special) {
      alignas(32) double v[4];
      _mm256_store_pd(v, a);
      for (int l = 0; l < 4; ++l)
        if (special & (1 << l)) x[i + l] = exp_scalar(v[l]);
    }
  }
  if (i < n) {
    // the 1-3 remaining values through one padded vector (short runs are common: the banded
    // forward-backward exponentiates a few states per frame), the padding lanes give e^0
    alignas(32) double v[4] = {0.0, 0.0, 0.0, 0.0};
    const Index r = n - i;
    for (Index l = 0; l < r; ++l) v[l] = x[i + l];
    const __m256d a = _mm256_load_pd(v);
    const int special =
        _mm256_movemask_pd(_mm256_or_pd(_mm256_cmp_pd(a, hi, _CMP_GT_OQ), _mm256_cmp_pd(a, a, _CMP_UNORD_Q)));
    _mm256_store_pd(v, exp_pd4(a));
    for (Index l = 0; l < r; ++l) x[i + l] = (special & (1 << l)) ? exp_scalar(x[i + l]) : v[l];
  }
}

bool cpu_has_avx2_fma() {
  static const bool has = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  }();
  return has;
}

}  // namespace hmmotion::detail

#else
namespace hmmotion::detail {
void exp_inplace_avx2(double* x, Index n) { exp_inplace_sse2(x, n); }
bool cpu_has_avx2_fma() { return false; }
}  // namespace hmmotion::detail
#endif
