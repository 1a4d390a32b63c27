#include "hmmotion/hmm/emission.hpp"

#include <cmath>

#include "hmmotion/core/error.hpp"

namespace hmmotion::hmm {

namespace {
constexpr double kLog2Pi = 1.8378770664093454836;

void ensure(MatrixR& m, Index rows, Index cols) {
  if (m.rows() < rows || m.cols() != cols) m.resize(std::max(rows, m.rows()), cols);
}
}  // namespace

void EmissionCache::prepare(const GaussianHMM& model) {
  const Index k = model.n_states(), d = model.n_dims();
  log_norm.resize(k);
  if (model.covariance_type == CovarianceType::Diagonal) {
    precision_diag.resize(k, d);
    for (Index i = 0; i < k; ++i) {
      double log_det = 0.0;
      for (Index j = 0; j < d; ++j) {
        const double v = model.variances(i, j);
        if (!(v > 0.0) || !std::isfinite(v))
          throw NumericalError(detail::concat("state ", i, " has variance ", v, " in dimension ", j,
                                              "; expected a positive finite variance (raise var_floor)"));
        precision_diag(i, j) = 1.0 / v;
        log_det += std::log(v);
      }
      log_norm(i) = -0.5 * (static_cast<double>(d) * kLog2Pi + log_det);
    }
  } else {
    chol_inv_t.resize(static_cast<size_t>(k));
    llt.resize(static_cast<size_t>(k));
    for (Index i = 0; i < k; ++i) {
      const size_t s = static_cast<size_t>(i);
      const Matrix& c = model.covariances[s];
      if (!c.allFinite() || llt[s].compute(c).info() != Eigen::Success)
        throw NumericalError(detail::concat("state ", i,
                                            " has a covariance that is not positive definite (raise var_floor)"));
      // L^{-T}: solve L Y = I in place, then transpose in place (no temporaries)
      Matrix& inv = chol_inv_t[s];
      if (inv.rows() != d || inv.cols() != d) inv.resize(d, d);
      inv.setIdentity();
      llt[s].matrixL().solveInPlace(inv);
      inv.transposeInPlace();
      double log_det_half = 0.0;
      for (Index j = 0; j < d; ++j) log_det_half += std::log(llt[s].matrixLLT()(j, j));
      log_norm(i) = -0.5 * static_cast<double>(d) * kLog2Pi - log_det_half;
    }
  }
}

void log_emissions(const GaussianHMM& model, EmissionCache& cache, const Eigen::Ref<const MatrixR>& x,
                   MatrixR& log_b) {
  const Index t = x.rows(), k = model.n_states(), d = model.n_dims();
  ensure(log_b, t, k);
  ensure(cache.diff, t, d);
  auto diff = cache.diff.topRows(t);
  if (model.covariance_type == CovarianceType::Diagonal) {
    // log N = log_norm - 0.5 sum_d (x_d - mu_d)^2 / sigma_d^2, computed directly (no expanded quadratic,
    // which would cancel badly far from the mean)
    for (Index i = 0; i < k; ++i) {
      diff = (x.rowwise() - model.means.row(i)).array().square().matrix();
      log_b.col(i).head(t).noalias() = diff * cache.precision_diag.row(i).transpose();
      log_b.col(i).head(t).array() = cache.log_norm(i) - 0.5 * log_b.col(i).head(t).array();
    }
  } else {
    ensure(cache.z, t, d);
    auto z = cache.z.topRows(t);
    for (Index i = 0; i < k; ++i) {
      diff = x.rowwise() - model.means.row(i);
      z.noalias() = diff * cache.chol_inv_t[static_cast<size_t>(i)];
      log_b.col(i).head(t) = (cache.log_norm(i) - 0.5 * z.rowwise().squaredNorm().array()).matrix();
    }
  }
}

}  // namespace hmmotion::hmm
