// Gaussian log-densities of every frame under every state: log N(x_t; mu_k, Sigma_k).
#pragma once

#include <Eigen/Cholesky>
#include <vector>

#include "hmmotion/core/types.hpp"
#include "hmmotion/hmm/model.hpp"

namespace hmmotion::hmm {

/// Per-state factors derived from a model's covariances (recomputed by `prepare`, cheap: O(K D^3)).
struct EmissionCache {
  MatrixR precision_diag;      ///< 1 / sigma^2 (K x D), diagonal models
  Matrix neg_half_precision_t; ///< -0.5 / sigma^2, transposed (D x K), diagonal models
  Matrix mean_precision_t;     ///< (mu - c) / sigma^2, transposed (D x K), diagonal models
  RowVector offset;            ///< per-state constant of the expanded quadratic (K)
  RowVector center;            ///< c: mean of the state means, subtracted from data and means (D)
  Matrix whiten;               ///< [L_1^{-T} ... L_K^{-T}] (D x K D), full models
  RowVector whiten_offset;     ///< [(mu_1 - c) L_1^{-T} ... ] (K D), full models
  Vector log_norm;             ///< -0.5 (D log 2 pi + log det Sigma_k) (K)
  std::vector<Matrix> chol_inv_t;  ///< L_k^{-T} with Sigma_k = L_k L_k^T (K of D x D), full models
  MatrixR diff, z;             ///< scratch (T x D) and (T x K D)
  std::vector<Eigen::LLT<Matrix>> llt;  ///< Cholesky factorisations, kept to reuse their storage

  /// Throws NumericalError if a covariance is not positive definite.
  void prepare(const GaussianHMM& model);
};

/// log_b(t, k) = log N(x_t; mu_k, Sigma_k) for a sequence x (T x D). Writes the top T rows of `log_b`
/// (resized to at least T x K). Allocation-free once `log_b` and `cache.diff` are large enough.
void log_emissions(const GaussianHMM& model, EmissionCache& cache, const Eigen::Ref<const MatrixR>& x,
                   MatrixR& log_b);

}  // namespace hmmotion::hmm
