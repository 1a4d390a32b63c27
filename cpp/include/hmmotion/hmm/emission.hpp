// Gaussian log-densities of every frame under every state: log N(x_t; mu_k, Sigma_k).
#pragma once

#include <Eigen/Cholesky>
#include <vector>

#include "hmmotion/core/types.hpp"
#include "hmmotion/hmm/kernels.hpp"
#include "hmmotion/hmm/model.hpp"

namespace hmmotion::hmm {

/// Per-state factors derived from a model's covariances (recomputed by `prepare`, cheap: O(K D^3)), one
/// contiguous row per state for the per-frame kernel (which the banded forward-backward runs over the few
/// states a frame can be in).
struct EmissionCache {
  bool full = false;       ///< full covariances (else diagonal)
  Index n_dims = 0;        ///< D
  Index ld = 0;            ///< row stride: D rounded up to a multiple of 4 (rows are zero-padded)
  MatrixR mean;            ///< state means (K x ld)
  MatrixR half_precision;  ///< 0.5 / sigma^2 (K x ld), diagonal models
  MatrixR whiten;          ///< U_k = L_k^{-T} (upper triangular, Sigma_k = L_k L_k^T) as D rows of stride ld,
                           ///< one row of this matrix per state (K x D ld), full models
  Vector log_norm;         ///< -0.5 (D log 2 pi + log det Sigma_k) (K)
  // the same parameters state-major for the kernels vectorised over states (stride kp = K + 3 rounded up to a
  // multiple of 4, zero-padded): row j of mean_t holds mu(:, j); rows of half_precision_t 0.5 / sigma^2(:, j);
  // row r of whiten_t the r-th pair p <= q (q = 0..D-1, p = 0..q) of every U_k; log_norm_t is log_norm padded
  Index kp = 0;
  MatrixR mean_t;                       ///< (D x kp)
  MatrixR half_precision_t;             ///< (D x kp), diagonal models
  MatrixR whiten_t;                     ///< (D (D + 1) / 2 x kp), full models
  Vector log_norm_t;                    ///< (kp)
  std::vector<Eigen::LLT<Matrix>> llt;  ///< Cholesky factorisations, kept to reuse their storage
  Matrix inv;                           ///< scratch of prepare (D x D)

  /// Throws NumericalError if a covariance is not positive definite.
  void prepare(const GaussianHMM& model);
};

/// out[k] = log N(x; mu_k, Sigma_k) for one frame x (D values) and the states k in [k0, k1) (direct form:
/// differences to the means, then the diagonal precision or the whitening triangle). `cache` must be
/// prepared; allocation-free; `cache` is only read (shareable between threads). `kernels`: Reference and Scalar take
/// the baseline kernel, Auto and Avx2 the AVX2 one (where the CPU has it; Avx2 throws InvalidArgument otherwise).
void log_emissions_frame(const EmissionCache& cache, const double* x, Index k0, Index k1, double* out,
                         Kernels kernels = Kernels::Auto);

/// log N(x; mu_k, Sigma_k) of one state k of a full-covariance cache (cache.full), for one frame x (D values);
/// z: D doubles of scratch. The particle controller's per-particle density (seed 001 eq. 5). Allocation-free.
double full_state_log_density(const EmissionCache& cache, Index k, const double* x, double* z,
                              Kernels kernels = Kernels::Auto);

/// log_b(t, k) = log N(x_t; mu_k, Sigma_k) for a sequence x (T x D). Writes the top T rows of `log_b`
/// (resized to at least T x K). Allocation-free once `log_b` is large enough.
void log_emissions(const GaussianHMM& model, const EmissionCache& cache, const Eigen::Ref<const MatrixR>& x,
                   MatrixR& log_b, Kernels kernels = Kernels::Auto);

}  // namespace hmmotion::hmm
