// Cholesky factorisation A = L L' of a symmetric positive definite band matrix, in O(n b^2) time and
// O(n b) memory: the solver behind MLPG (seed 000, section 3.2: (W' U^-1 W) c = W' U^-1 M).
#pragma once

#include <vector>

#include "hmmotion/core/types.hpp"

namespace hmmotion::trajectory {

/// A symmetric n x n matrix with half bandwidth b (A(i, j) = 0 when |i - j| > b), its lower band stored row by
/// row, factorised in place. Reusable: reset() keeps the storage, so a solver that calls it again with the same
/// or a smaller size does not allocate.
class BandedCholesky {
 public:
  /// Make A the n x n zero matrix with half bandwidth b (n >= 1, b >= 0).
  void reset(Index n, Index b);
  Index size() const { return n_; }
  Index bandwidth() const { return b_; }

  /// Entry A(i, j) of the lower band: requires 0 <= j <= i < n and i - j <= b (not checked: hot path).
  double& lower(Index i, Index j) { return band_[static_cast<size_t>(i * (b_ + 1) + (j - i + b_))]; }
  double lower(Index i, Index j) const { return band_[static_cast<size_t>(i * (b_ + 1) + (j - i + b_))]; }

  /// Impose x_i = value exactly on the system A x = rhs before factorising: move column i to the right-hand
  /// side and replace row and column i by the unit vector. The system stays symmetric positive definite.
  /// `rhs`: n entries.
  void fix(Index i, double value, double* rhs);

  /// Factorise A = L L' in place. Returns -1, or the first row whose pivot is not positive relative to its
  /// diagonal entry (A singular or indefinite there); after a failure the storage holds no usable factor.
  Index factorize(double relative_pivot_tolerance = 1e-13);

  /// Solve A x = rhs with the factor, overwriting `rhs` (n entries) with x.
  void solve(double* rhs) const;

 private:
  std::vector<double> band_;
  Index n_ = 0;
  Index b_ = 0;
};

}  // namespace hmmotion::trajectory
