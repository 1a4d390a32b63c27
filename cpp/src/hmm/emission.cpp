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
        if (!(v > 0.0) || !std::isfinite(v) || !std::isfinite(1.0 / v))
          throw NumericalError(detail::concat("state ", i, " has variance ", v, " in dimension ", j,
                                              "; expected a positive finite variance (raise var_floor)"));
        precision_diag(i, j) = 1.0 / v;
        log_det += std::log(v);
      }
      log_norm(i) = -0.5 * (static_cast<double>(d) * kLog2Pi + log_det);
    }
    // expanded quadratic around c (the mean of the means) so the GEMM form loses no precision far from 0:
    // log N = log_norm - 0.5 sum_d (x'_d^2 - 2 x'_d mu'_d + mu'_d^2) / sigma_d^2 with x' = x - c, mu' = mu - c
    center = model.means.colwise().mean();
    neg_half_precision_t = (-0.5 * precision_diag).transpose();
    mean_precision_t.resize(d, k);
    offset.resize(k);
    for (Index i = 0; i < k; ++i) {
      const RowVector mu = model.means.row(i) - center;
      mean_precision_t.col(i) = mu.cwiseProduct(precision_diag.row(i)).transpose();
      offset(i) = log_norm(i) - 0.5 * mu.cwiseProduct(mu).dot(precision_diag.row(i));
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
    // all states' whitening in one D x KD matrix, so emissions are one GEMM
    center = model.means.colwise().mean();
    whiten.resize(d, k * d);
    whiten_offset.resize(k * d);
    for (Index i = 0; i < k; ++i) {
      whiten.middleCols(i * d, d) = chol_inv_t[static_cast<size_t>(i)];
      whiten_offset.segment(i * d, d) = (model.means.row(i) - center) * chol_inv_t[static_cast<size_t>(i)];
    }
  }
}

void log_emissions(const GaussianHMM& model, EmissionCache& cache, const Eigen::Ref<const MatrixR>& x,
                   MatrixR& log_b) {
  const Index t = x.rows(), k = model.n_states(), d = model.n_dims();
  ensure(log_b, t, k);
  ensure(cache.diff, t, d);
  auto xc = cache.diff.topRows(t);
  xc = x.rowwise() - cache.center;
  auto out = log_b.topRows(t);
  if (model.covariance_type == CovarianceType::Diagonal) {
    // two GEMMs: -0.5 x'^2 P' + x' (mu' P)' + offset
    ensure(cache.z, t, d);
    auto sq = cache.z.topRows(t);
    sq = xc.array().square().matrix();
    out.noalias() = sq * cache.neg_half_precision_t;
    out.noalias() += xc * cache.mean_precision_t;
    out.rowwise() += cache.offset;
  } else {
    // one GEMM: Z = x' [L_k^{-T}] - [(mu_k - c) L_k^{-T}], then log N = log_norm - 0.5 |Z_k|^2
    ensure(cache.z, t, k * d);
    auto z = cache.z.topRows(t);
    z.noalias() = xc * cache.whiten;
    z.rowwise() -= cache.whiten_offset;
    for (Index r = 0; r < t; ++r) {
      const double* zr = z.row(r).data();
      for (Index i = 0; i < k; ++i) {
        double s = 0.0;
        for (Index j = 0; j < d; ++j) s += zr[i * d + j] * zr[i * d + j];
        out(r, i) = cache.log_norm(i) - 0.5 * s;
      }
    }
  }
}

}  // namespace hmmotion::hmm
