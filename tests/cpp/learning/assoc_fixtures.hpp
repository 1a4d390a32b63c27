// Shared fixtures of the seed 003 learning tests: small left-to-right full-covariance models.
#pragma once

#include "hmmotion/core/rng.hpp"
#include "hmmotion/hmm/model.hpp"

namespace hmmotion::test {

/// A left-to-right model with K states over D dims, a_ii = stay, random means and SPD covariances.
inline hmm::GaussianHMM ltr_full_model(Index K, Index D, std::uint64_t seed, double stay = 0.8, double spread = 1.0) {
  Rng rng(seed);
  hmm::GaussianHMM m = hmm::GaussianHMM::make(hmm::Topology::left_to_right(K), D, hmm::CovarianceType::Full);
  for (Index k = 0; k < K; ++k) {
    if (k + 1 < K) {
      m.transmat(k, k) = stay;
      m.transmat(k, k + 1) = 1.0 - stay;
    } else {
      m.transmat(k, k) = 1.0;
    }
    for (Index d = 0; d < D; ++d) m.means(k, d) = spread * (static_cast<double>(k) + rng.normal());
    Matrix A(D, D);
    for (Index a = 0; a < D; ++a)
      for (Index b = 0; b < D; ++b) A(a, b) = rng.normal();
    m.covariances[static_cast<size_t>(k)] =
        0.1 * (A * A.transpose()) / static_cast<double>(D) + 0.05 * Matrix::Identity(D, D);
  }
  m.validate();
  return m;
}

}  // namespace hmmotion::test
