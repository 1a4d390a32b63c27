// Small random models and data shared by the HMM tests.
#pragma once

#include <Eigen/Cholesky>
#include <vector>

#include "hmmotion/core/rng.hpp"
#include "hmmotion/hmm/model.hpp"

namespace hmmotion::test {

inline hmm::GaussianHMM random_model(const hmm::Topology& topo, Index d, hmm::CovarianceType cov, std::uint64_t seed) {
  Rng rng(seed);
  auto m = hmm::GaussianHMM::make(topo, d, cov);
  const Index k = topo.n_states();
  for (Index i = 0; i < k; ++i) {
    double s = 0;
    for (Index j = 0; j < k; ++j) {
      m.transmat(i, j) = topo.transitions(i, j) > 0 ? 0.2 + rng.uniform() : 0.0;
      s += m.transmat(i, j);
    }
    m.transmat.row(i) /= s;
    for (Index j = 0; j < d; ++j) m.means(i, j) = 3.0 * rng.normal();
    Matrix a(d, d);
    for (Index p = 0; p < d; ++p)
      for (Index q = 0; q < d; ++q) a(p, q) = 0.3 * rng.normal();
    Matrix c = a * a.transpose() + 0.5 * Matrix::Identity(d, d);
    m.set_covariance(i, c);
  }
  double s = 0;
  for (Index i = 0; i < k; ++i) {
    m.startprob(i) = topo.start(i) > 0 ? 0.2 + rng.uniform() : 0.0;
    s += m.startprob(i);
  }
  m.startprob /= s;
  m.touch();  // the fields were written directly
  return m;
}

inline MatrixR random_data(Index t, Index d, std::uint64_t seed, double scale = 3.0) {
  Rng rng(seed);
  MatrixR x(t, d);
  for (Index i = 0; i < t; ++i)
    for (Index j = 0; j < d; ++j) x(i, j) = scale * rng.normal();
  return x;
}

/// Views of many sequences, for the functions taking a SeqList.
inline SeqList views(const std::vector<MatrixR>& xs) {
  SeqList v;
  for (const auto& x : xs) v.push_back(as_seq(x));
  return v;
}

/// log N(x; mu, Sigma) computed directly.
inline double log_gauss(const RowVector& x, const RowVector& mu, const Matrix& cov) {
  const Index d = x.size();
  Eigen::LLT<Matrix> llt(cov);
  const Vector z = llt.matrixL().solve((x - mu).transpose());
  return -0.5 * d * std::log(2 * M_PI) - Matrix(llt.matrixL()).diagonal().array().log().sum() - 0.5 * z.squaredNorm();
}

}  // namespace hmmotion::test
