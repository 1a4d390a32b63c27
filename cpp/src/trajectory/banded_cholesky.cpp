#include "hmmotion/trajectory/banded_cholesky.hpp"

#include <algorithm>
#include <cmath>

#include "hmmotion/core/error.hpp"

namespace hmmotion::trajectory {

void BandedCholesky::reset(Index n, Index b) {
  HMMOTION_CHECK_ARG(n >= 1, "n", "expected a matrix size of at least 1, got ", n);
  HMMOTION_CHECK_ARG(b >= 0, "b", "expected a non-negative bandwidth, got ", b);
  n_ = n;
  b_ = std::min(b, n - 1);
  // assign() keeps the capacity when shrinking: repeated solves of the same size do not allocate
  band_.assign(static_cast<size_t>(n_ * (b_ + 1)), 0.0);
}

void BandedCholesky::fix(Index i, double value, double* rhs) {
  // move column i to the right-hand side, rows above i then rows below
  for (Index j = std::max<Index>(0, i - b_); j < i; ++j) {
    rhs[j] -= lower(i, j) * value;
    lower(i, j) = 0.0;
  }
  for (Index j = i + 1; j <= std::min(n_ - 1, i + b_); ++j) {
    rhs[j] -= lower(j, i) * value;
    lower(j, i) = 0.0;
  }
  lower(i, i) = 1.0;
  rhs[i] = value;
}

Index BandedCholesky::factorize(double relative_pivot_tolerance) {
  const Index w = b_ + 1;
  double* a = band_.data();
  for (Index i = 0; i < n_; ++i) {
    double* ri = a + i * w;  // ri[j - i + b] = L(i, j)
    const Index j0 = std::max<Index>(0, i - b_);
    for (Index j = j0; j <= i; ++j) {
      const double* rj = a + j * w;  // rj[k - j + b] = L(j, k)
      // dot of L(i, k) and L(j, k) over the shared band k = j0 .. j-1
      double s = ri[j - i + b_];
      for (Index k = j0; k < j; ++k) s -= ri[k - i + b_] * rj[k - j + b_];
      if (j < i) {
        ri[j - i + b_] = s / rj[b_];
      } else {
        const double diag = ri[b_];
        if (!(s > relative_pivot_tolerance * std::abs(diag)) || !std::isfinite(s)) return i;
        ri[b_] = std::sqrt(s);
      }
    }
  }
  return -1;
}

void BandedCholesky::solve(double* x) const {
  const Index w = b_ + 1;
  const double* a = band_.data();
  // forward: L y = rhs
  for (Index i = 0; i < n_; ++i) {
    const double* ri = a + i * w;
    double s = x[i];
    for (Index k = std::max<Index>(0, i - b_); k < i; ++k) s -= ri[k - i + b_] * x[k];
    x[i] = s / ri[b_];
  }
  // backward: L' x = y
  for (Index i = n_ - 1; i >= 0; --i) {
    x[i] /= a[i * w + b_];
    const double xi = x[i];
    const double* ri = a + i * w;
    for (Index k = std::max<Index>(0, i - b_); k < i; ++k) x[k] -= ri[k - i + b_] * xi;
  }
}

}  // namespace hmmotion::trajectory
