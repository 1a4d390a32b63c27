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
  Vector log_norm;             ///< -0.5 (D log 2 pi + log det Sigma_k) (K)
  std::vector<Matrix> chol_inv_t;  ///< L_k^{-T} with Sigma_k = L_k L_k^T (K of D x D), full models
  MatrixR diff, z;             ///< scratch (T x D)
  std::vector<Eigen::LLT<Matrix>> llt;  ///< Cholesky factorisations, kept to reuse their storage

  /// Throws NumericalError if a covariance is not positive definite.
  void prepare(const GaussianHMM& model);
};

/// log_b(t, k) = log N(x_t; mu_k, Sigma_k) for a sequence x (T x D). Writes the top T rows of `log_b`
/// (resized to at least T x K). Allocation-free once `log_b` and `cache.diff` are large enough.
void log_emissions(const GaussianHMM& model, EmissionCache& cache, const Eigen::Ref<const MatrixR>& x,
                   MatrixR& log_b);

}  // namespace hmmotion::hmm
