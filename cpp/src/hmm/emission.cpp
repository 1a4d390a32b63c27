#include "hmmotion/hmm/emission.hpp"

#include <algorithm>
#include <cmath>

#include "hmmotion/core/error.hpp"
#include "hmmotion/core/fast_exp.hpp"
#include "simd/kernels.hpp"
#include "small_llt.hpp"

namespace hmmotion::hmm {

namespace {
constexpr double kLog2Pi = 1.8378770664093454836;

void ensure(MatrixR& m, Index rows, Index cols) {
  if (m.rows() < rows || m.cols() != cols) m.resize(std::max(rows, m.rows()), cols);
}
void ensure_exact(MatrixR& m, Index rows, Index cols) {
  if (m.rows() != rows || m.cols() != cols) m.resize(rows, cols);
}
// sum_j log v[j] for positive finite v: one log of the product while it stays well inside the double range (the
// same sum to rounding; one log per dimension and state was ~10% of a diagonal prepare, which runs every pass),
// else the logs
double sum_logs(const double* v, Index n) {
  double prod = 1.0;
  for (Index j = 0; j < n; ++j) prod *= v[j];
  if (prod > 1e-280 && prod < 1e280) return std::log(prod);
  double s = 0.0;
  for (Index j = 0; j < n; ++j) s += std::log(v[j]);
  return s;
}
}  // namespace

namespace {
// U = L^{-T} of one covariance (Sigma = L L') into u (rows of stride ld, upper triangle) and sum log L_jj, for
// a dimension known at compile time; false when Sigma is not finite and positive definite (the caller then
// takes the dynamic-size path, which reports it)
template <int N>
bool whiten_fixed(const Matrix& c, double* u, Index ld, double& log_det_half) {
  using M = Eigen::Matrix<double, N, N>;
  const M cf = c;
  if (!cf.allFinite()) return false;
  // Sigma = L L' by the unrolled fixed-size Cholesky (one reciprocal per column, reused below)
  M l;
  Eigen::Matrix<double, N, 1> r;
  if (!llt_fixed<N>(cf, l, r)) return false;
  // L^{-1} by forward substitution column by column, unrolled (Eigen's solveInPlace on a matrix right-hand side
  // takes its blocked general path even at fixed size: 2% of a full-covariance training run)
  M inv;
  for (Index c = 0; c < N; ++c) {
    inv(c, c) = r(c);
    for (Index r2 = c + 1; r2 < N; ++r2) {
      double s = 0.0;
      for (Index m = c; m < r2; ++m) s += l(r2, m) * inv(m, c);
      inv(r2, c) = -s * r(r2);
    }
  }
  // whole rows: zero below the diagonal and in the padding (the caller does not clear the array)
  for (Index p = 0; p < N; ++p) {
    for (Index q = 0; q < p; ++q) u[p * ld + q] = 0.0;
    for (Index q = p; q < N; ++q) u[p * ld + q] = inv(q, p);
    for (Index q = N; q < ld; ++q) u[p * ld + q] = 0.0;
  }
  double prod = 1.0;  // sum log L_jj as one log where the product stays in range (as sum_logs)
  for (Index j = 0; j < N; ++j) prod *= l(j, j);
  if (prod > 1e-280 && prod < 1e280) {
    log_det_half = std::log(prod);
  } else {
    log_det_half = 0.0;
    for (Index j = 0; j < N; ++j) log_det_half += std::log(l(j, j));
  }
  return true;
}
}  // namespace

void EmissionCache::prepare(const GaussianHMM& model) {
  const Index k = model.n_states(), d = model.n_dims();
  full = model.covariance_type == CovarianceType::Full;
  n_dims = d;
  ld = kernels::padded(d);
  if (log_norm.size() != k) log_norm.resize(k);
  ensure_exact(mean, k, ld);
  mean.leftCols(d) = model.means;
  mean.rightCols(ld - d).setZero();
  if (!full) {
    ensure_exact(half_precision, k, ld);
    half_precision.setZero();
    for (Index i = 0; i < k; ++i) {
      for (Index j = 0; j < d; ++j) {
        const double v = model.variances(i, j);
        if (!(v > 0.0) || !std::isfinite(v) || !std::isfinite(1.0 / v))
          throw NumericalError(detail::concat("state ", i, " has variance ", v, " in dimension ", j,
                                              "; expected a positive finite variance (raise var_floor)"));
        half_precision(i, j) = 0.5 / v;
      }
      const double log_det = sum_logs(model.variances.data() + i * model.variances.outerStride(), d);
      log_norm(i) = -0.5 * (static_cast<double>(d) * kLog2Pi + log_det);
    }
  } else {
    llt.resize(static_cast<size_t>(k));
    ensure_exact(whiten, k, d * ld);  // each state's rows are written whole below
    for (Index i = 0; i < k; ++i) {
      const size_t s = static_cast<size_t>(i);
      const Matrix& c = model.covariances[s];
      double* u = whiten.data() + i * d * ld;
      double log_det_half = 0.0;
      bool done = false;
      switch (d) {  // fixed-size factorisations for the common dimensions (unrolled; the same values)
        case 2: done = whiten_fixed<2>(c, u, ld, log_det_half); break;
        case 3: done = whiten_fixed<3>(c, u, ld, log_det_half); break;
        case 4: done = whiten_fixed<4>(c, u, ld, log_det_half); break;
        case 6: done = whiten_fixed<6>(c, u, ld, log_det_half); break;
        default: break;
      }
      if (done) {
        log_norm(i) = -0.5 * static_cast<double>(d) * kLog2Pi - log_det_half;
        continue;
      }
      std::fill(u, u + d * ld, 0.0);
      if (!c.allFinite() || llt[s].compute(c).info() != Eigen::Success)
        throw NumericalError(
            detail::concat("state ", i, " has a covariance that is not positive definite (raise var_floor)"));
      // L^{-1}: solve L Y = I in place (no temporaries); U(p, q) = (L^{-T})(p, q) = (L^{-1})(q, p), q >= p
      if (inv.rows() != d || inv.cols() != d) inv.resize(d, d);
      inv.setIdentity();
      llt[s].matrixL().solveInPlace(inv);
      for (Index p = 0; p < d; ++p)
        for (Index q = p; q < d; ++q) u[p * ld + q] = inv(q, p);
      for (Index j = 0; j < d; ++j) log_det_half += std::log(llt[s].matrixLLT()(j, j));
      log_norm(i) = -0.5 * static_cast<double>(d) * kLog2Pi - log_det_half;
    }
  }
  // state-major copies for the kernels vectorised over states
  kp = (k + 3 + 3) / 4 * 4;
  ensure_exact(mean_t, d, kp);
  mean_t.leftCols(k) = model.means.transpose();
  mean_t.rightCols(kp - k).setZero();
  if (log_norm_t.size() != kp) log_norm_t.resize(kp);
  log_norm_t.head(k) = log_norm;
  log_norm_t.tail(kp - k).setZero();
  if (!full) {
    ensure_exact(half_precision_t, d, kp);
    half_precision_t.setZero();
    for (Index i = 0; i < k; ++i)
      for (Index j = 0; j < d; ++j) half_precision_t(j, i) = half_precision(i, j);
  } else {
    ensure_exact(whiten_t, d * (d + 1) / 2, kp);
    whiten_t.rightCols(kp - k).setZero();
    for (Index i = 0; i < k; ++i) {
      const double* u = whiten.data() + i * d * ld;
      Index r = 0;
      for (Index q = 0; q < d; ++q)
        for (Index p = 0; p <= q; ++p) whiten_t(r++, i) = u[p * ld + q];
    }
  }
}

// the scalar kernels: tiny trip counts (a window of a few states, D dimensions), where the vectoriser's
// prologues and epilogues cost more than they save (measured with callgrind)
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC push_options
#pragma GCC optimize("no-tree-vectorize", "no-tree-loop-distribute-patterns")
#endif
namespace {
// D known at compile time (D > 0: loops unrolled) or not (D == 0)
template <int D>
void diag_kernel(const EmissionCache& c, Index d_rt, const double* x, Index k0, Index k1, double* out) {
  const Index d = D > 0 ? D : d_rt, ld = c.ld;
  const double* mu = c.mean.data();
  const double* hp = c.half_precision.data();
  for (Index i = k0; i < k1; ++i) {
    // log N = log_norm - sum_d (x_d - mu_d)^2 / (2 sigma_d^2), two partial sums
    const double* m = mu + i * ld;
    const double* h = hp + i * ld;
    double s0 = 0.0, s1 = 0.0;
    Index j = 0;
    for (; j + 1 < d; j += 2) {
      const double e0 = x[j] - m[j], e1 = x[j + 1] - m[j + 1];
      s0 += e0 * e0 * h[j];
      s1 += e1 * e1 * h[j + 1];
    }
    if (j < d) {
      const double e = x[j] - m[j];
      s0 += e * e * h[j];
    }
    out[i] = c.log_norm(i) - (s0 + s1);
  }
}

template <int D>
void full_kernel(const EmissionCache& c, Index d_rt, const double* x, Index k0, Index k1, double* out) {
  const Index d = D > 0 ? D : d_rt, ld = c.ld;
  const double* mu = c.mean.data();
  // the differences x - mu on the stack (the cache is shared between threads: no scratch in it); above
  // kStack dimensions they are recomputed where used (the same values)
  constexpr Index kStack = D > 0 ? D : 64;
  double local[kStack];
  const bool kept = d <= kStack;
  for (Index i = k0; i < k1; ++i) {
    // z = (x - mu)' U, z_q = sum_{p <= q} (x_p - mu_p) U(p, q); log N = log_norm - |z|^2 / 2
    const double* m = mu + i * ld;
    const double* u = c.whiten.data() + i * d * ld;
    double s = 0.0;
    if (kept) {
      for (Index j = 0; j < d; ++j) local[j] = x[j] - m[j];
      for (Index q = 0; q < d; ++q) {
        double z = 0.0;
        for (Index p = 0; p <= q; ++p) z += local[p] * u[p * ld + q];
        s += z * z;
      }
    } else {
      for (Index q = 0; q < d; ++q) {
        double z = 0.0;
        for (Index p = 0; p <= q; ++p) z += (x[p] - m[p]) * u[p * ld + q];
        s += z * z;
      }
    }
    out[i] = c.log_norm(i) - 0.5 * s;
  }
}

template <int D>
void kernel(const EmissionCache& c, Index d, const double* x, Index k0, Index k1, double* out) {
  if (c.full)
    full_kernel<D>(c, d, x, k0, k1, out);
  else
    diag_kernel<D>(c, d, x, k0, k1, out);
}
}  // namespace
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC pop_options
#endif

void log_emissions_frame(const EmissionCache& cache, const double* x, Index k0, Index k1, double* out,
                         Kernels kernels) {
  if (k1 <= k0) return;
  const Index d = cache.n_dims;
  if (use_avx2(kernels) && (!cache.full || d <= 16)) {
    // four states per vector from the state-major layouts
    if (cache.full)
      kernels::full_emissions_states_avx2(x, d, cache.mean_t.data(), cache.whiten_t.data(), cache.log_norm_t.data(),
                                          cache.kp, k0, k1, out);
    else
      kernels::diag_emissions_states_avx2(x, d, cache.mean_t.data(), cache.half_precision_t.data(),
                                          cache.log_norm_t.data(), cache.kp, k0, k1, out);
    return;
  }
  switch (d) {
    case 1: return kernel<1>(cache, d, x, k0, k1, out);
    case 2: return kernel<2>(cache, d, x, k0, k1, out);
    case 3: return kernel<3>(cache, d, x, k0, k1, out);
    case 4: return kernel<4>(cache, d, x, k0, k1, out);
    case 5: return kernel<5>(cache, d, x, k0, k1, out);
    case 6: return kernel<6>(cache, d, x, k0, k1, out);
    case 7: return kernel<7>(cache, d, x, k0, k1, out);
    case 8: return kernel<8>(cache, d, x, k0, k1, out);
    default: return kernel<0>(cache, d, x, k0, k1, out);
  }
}

void log_emissions(const GaussianHMM& model, const EmissionCache& cache, const Eigen::Ref<const MatrixR>& x,
                   MatrixR& log_b, Kernels kernels) {
  const Index t = x.rows(), k = model.n_states();
  ensure(log_b, t, k);
  const Index stride = x.outerStride();
  const Kernels resolved = use_avx2(kernels) ? Kernels::Avx2 : Kernels::Scalar;  // (checked once, not per frame)
  for (Index r = 0; r < t; ++r) log_emissions_frame(cache, x.data() + r * stride, 0, k, log_b.data() + r * k, resolved);
}

double full_state_log_density(const EmissionCache& cache, Index k, const double* x, double* z, Kernels kernels) {
  // y = L_k^{-1} (x - mu_k) by rows of U_k = L_k^{-T} (no division chain), then log N = log_norm - 0.5 |y|^2
  const Index d = cache.n_dims, ld = cache.ld;
  const double* mu = cache.mean.data() + k * ld;
  const double* u = cache.whiten.data() + k * d * ld;
  if (use_avx2(kernels) && ld <= 16) {
    double out;
    kernels::full_emissions_avx2(x, mu, u, cache.log_norm.data() + k, d, ld, 0, 1, &out);
    return out;
  }
  for (Index q = 0; q < d; ++q) z[q] = 0.0;
  for (Index p = 0; p < d; ++p) {
    const double r = x[p] - mu[p];
    const double* up = u + p * ld;
    for (Index q = p; q < d; ++q) z[q] += r * up[q];
  }
  double sq = 0.0;
  for (Index q = 0; q < d; ++q) sq += z[q] * z[q];
  return cache.log_norm[k] - 0.5 * sq;
}

}  // namespace hmmotion::hmm
