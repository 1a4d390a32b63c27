#include "hmmotion/hmm/sampling.hpp"

#include <Eigen/Cholesky>

#include "hmmotion/core/error.hpp"
#include "hmmotion/core/limits.hpp"

namespace hmmotion::hmm {

void sample(const GaussianHMM& model, Index n, Rng& rng, VectorI& states, MatrixR& observations) {
  HMMOTION_CHECK_ARG(n >= 1, "n_samples", "expected at least one frame, got ", n);
  const Index k = model.n_states(), d = model.n_dims();
  check_allocation("n_samples", static_cast<double>(n), 8.0 * (static_cast<double>(d) + 1.0),
                   "samples (a state and D observations each)");
  std::vector<Matrix> factors(static_cast<size_t>(k));
  for (Index i = 0; i < k; ++i) {
    if (model.covariance_type == CovarianceType::Diagonal) {
      factors[static_cast<size_t>(i)] = model.variances.row(i).array().sqrt().matrix().transpose().asDiagonal();
    } else {
      Eigen::LLT<Matrix> llt(model.covariances[static_cast<size_t>(i)]);
      if (llt.info() != Eigen::Success)
        throw NumericalError(detail::concat("state ", i, " has a covariance that is not positive definite"));
      factors[static_cast<size_t>(i)] = llt.matrixL();
    }
  }
  states.resize(n);
  observations.resize(n, d);
  Vector z(d);
  Index s = rng.categorical(model.startprob);
  for (Index t = 0; t < n; ++t) {
    if (t > 0) s = rng.categorical(model.transmat.row(s));
    states(t) = s;
    for (Index j = 0; j < d; ++j) z(j) = rng.normal();
    observations.row(t) = (model.means.row(s).transpose() + factors[static_cast<size_t>(s)] * z).transpose();
  }
}

}  // namespace hmmotion::hmm
