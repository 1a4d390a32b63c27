#include "hmmotion/trajectory/banded_cholesky.hpp"

#include <algorithm>
#include <cmath>

#include "hmmotion/core/error.hpp"

namespace hmmotion::trajectory {

void BandedCholesky::reset(Index n, Index b, Index m) {
  HMMOTION_CHECK_ARG(n >= 1, "n", "expected a matrix size of at least 1, got ", n);
  HMMOTION_CHECK_ARG(b >= 0, "b", "expected a non-negative bandwidth, got ", b);
  HMMOTION_CHECK_ARG(m >= 1, "m", "expected at least one system, got ", m);
  n_ = n;
  b_ = std::min(b, n - 1);
  m_ = m;
  // assign() keeps the capacity when shrinking: repeated solves of the same size do not allocate
  band_.assign(static_cast<size_t>(n_ * (b_ + 1) * m_), 0.0);
  inv_diag_.resize(static_cast<size_t>(n_ * m_));
  diag_.resize(static_cast<size_t>(m_));
}

void BandedCholesky::fix(Index i, double value, double* rhs, Index s) {
  // move column i to the right-hand side: row i left of the diagonal, then column i below it
  for (Index j = std::max<Index>(0, i - b_); j < i; ++j) {
    rhs[j * m_ + s] -= lower(i, j, s) * value;
    lower(i, j, s) = 0.0;
  }
  for (Index j = i + 1; j <= std::min(n_ - 1, i + b_); ++j) {
    rhs[j * m_ + s] -= lower(j, i, s) * value;
    lower(j, i, s) = 0.0;
  }
  lower(i, i, s) = 1.0;
  rhs[i * m_ + s] = value;
}

Index BandedCholesky::factorize(double relative_pivot_tolerance, Index* system) {
  const Index m = m_;
  double* a = band_.data();
  double* inv = inv_diag_.data();
  for (Index i = 0; i < n_; ++i) {
    const Index j0 = std::max<Index>(0, i - b_);
    for (Index j = j0; j <= i; ++j) {
      double* lij = a + offset(i, j);
      if (j == i) std::copy(lij, lij + m, diag_.begin());
      // A(i, j) - sum_k L(i, k) L(j, k) over the shared band k = j0 .. j-1
      for (Index k = j0; k < j; ++k) {
        const double* lik = a + offset(i, k);
        const double* ljk = a + offset(j, k);
        for (Index s = 0; s < m; ++s) lij[s] -= lik[s] * ljk[s];
      }
      if (j < i) {
        const double* invj = inv + j * m;
        for (Index s = 0; s < m; ++s) lij[s] *= invj[s];
      } else {
        for (Index s = 0; s < m; ++s) {
          const double p = lij[s];
          if (!(p > relative_pivot_tolerance * std::abs(diag_[s])) || !std::isfinite(p)) {
            if (system) *system = s;
            return i;
          }
          lij[s] = std::sqrt(p);
          inv[i * m + s] = 1.0 / lij[s];
        }
      }
    }
  }
  return -1;
}

void BandedCholesky::solve(double* x) const {
  const Index m = m_;
  const double* a = band_.data();
  const double* inv = inv_diag_.data();
  // forward: L y = rhs
  for (Index i = 0; i < n_; ++i) {
    double* xi = x + i * m;
    for (Index k = std::max<Index>(0, i - b_); k < i; ++k) {
      const double* lik = a + offset(i, k);
      const double* xk = x + k * m;
      for (Index s = 0; s < m; ++s) xi[s] -= lik[s] * xk[s];
    }
    for (Index s = 0; s < m; ++s) xi[s] *= inv[i * m + s];
  }
  // backward: L' x = y
  for (Index i = n_ - 1; i >= 0; --i) {
    double* xi = x + i * m;
    for (Index s = 0; s < m; ++s) xi[s] *= inv[i * m + s];
    for (Index k = std::max<Index>(0, i - b_); k < i; ++k) {
      const double* lik = a + offset(i, k);
      double* xk = x + k * m;
      for (Index s = 0; s < m; ++s) xk[s] -= lik[s] * xi[s];
    }
  }
}

}  // namespace hmmotion::trajectory
