// AVX2+FMA builds of the kernels in kernels.hpp; callers check detail::cpu_has_avx2_fma() first.
#include "kernels.hpp"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>

namespace hmmotion::hmm::kernels {

namespace {
__attribute__((target("avx2,fma"))) inline double hsum(__m256d a) {
  const __m128d s = _mm_add_pd(_mm256_castpd256_pd128(a), _mm256_extractf128_pd(a, 1));
  return _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(s, s)));
}
}  // namespace

__attribute__((target("avx2,fma"))) void diag_emissions_avx2(const double* x, const double* mu, const double* hp,
                                                             const double* ln, Index ld, Index k0, Index k1,
                                                             double* out) {
  for (Index i = k0; i < k1; ++i) {
    const double* m = mu + i * ld;
    const double* h = hp + i * ld;
    __m256d acc = _mm256_setzero_pd();
    for (Index j = 0; j < ld; j += 4) {
      const __m256d e = _mm256_sub_pd(_mm256_loadu_pd(x + j), _mm256_loadu_pd(m + j));
      acc = _mm256_fmadd_pd(_mm256_mul_pd(e, e), _mm256_loadu_pd(h + j), acc);
    }
    out[i] = ln[i] - hsum(acc);
  }
}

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
    out[i] = ln[i] - 0.5 * hsum(s);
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

}  // namespace hmmotion::hmm::kernels

#else
#include <stdexcept>
namespace hmmotion::hmm::kernels {
// never called: cpu_has_avx2_fma() is false off x86-64
void diag_emissions_avx2(const double*, const double*, const double*, const double*, Index, Index, Index, double*) {
  throw std::logic_error("AVX2 kernel called on a non-x86 build");
}
void full_emissions_avx2(const double*, const double*, const double*, const double*, Index, Index, Index, Index,
                         double*) {
  throw std::logic_error("AVX2 kernel called on a non-x86 build");
}
void moments_avx2(const double*, Index, Index, Index, const double*, double, double*, double*) {
  throw std::logic_error("AVX2 kernel called on a non-x86 build");
}
}  // namespace hmmotion::hmm::kernels
#endif
