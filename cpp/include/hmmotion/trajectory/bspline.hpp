// Uniform cubic B-splines on [0, 1] and their least-squares fit to time-normalised samples (seed 002 eq. 4.10).
//
// N >= 4 basis functions B_1..B_N over N - 3 equal segments of [0, 1] (knots spaced h = 1 / (N - 3), extending
// three knots beyond each end, so the spline is uniform and not clamped: M(0) = (b_1 + 4 b_2 + b_3) / 6).
// A trajectory M(t) = sum_k b_k B_k(t) (seed 002 eq. 4.10) is stored as its N x D coefficient matrix (row k = b_k).
// Sample s of a T-sample sequence sits at t_s = s / (T - 1) (time normalised to [0, 1]).
#pragma once

#include <vector>

#include "hmmotion/core/types.hpp"

namespace hmmotion::trajectory {

/// The basis of seed 002 eq. 4.10 for a given N.
class UniformCubicBSpline {
 public:
  /// Throws InvalidArgument("n_basis") unless n_basis >= 4.
  explicit UniformCubicBSpline(Index n_basis);
  Index n_basis() const { return n_; }
  /// The four non-zero basis values at t (t in [0, 1], clamped to it) and the index of the first one:
  /// B_{first + j}(t) = values[j], j = 0..3 (0-based k). Allocation-free.
  Index local_basis(double t, double values[4]) const;
  /// Row vector [B_1(t) .. B_N(t)] (length N); t outside [0, 1] throws InvalidArgument("t").
  RowVector basis(double t) const;
  /// The n x N design matrix of times t (each in [0, 1]).
  Matrix design(const Vector& t) const;
  /// M(t_s) for the N x D coefficients `coef` at times t (n x D). Throws InvalidArgument("coef") on a row count
  /// other than N.
  MatrixR evaluate(const MatrixR& coef, const Vector& t) const;
  /// M at n >= 2 equally spaced times 0, 1/(n-1), .., 1 (n x D).
  MatrixR sample(const MatrixR& coef, Index n) const;

 private:
  Index n_;
};

/// The normalised sample times 0, 1/(T-1), .., 1 of a T-sample sequence (T >= 2).
Vector normalised_times(Index T);

struct BSplineFitSettings {
  /// Number of basis functions N (>= 4); 0 chooses it by cross-validation over `candidates`.
  Index n_basis = 20;
  /// Candidate N for the cross-validation; empty means 4, 5, .., min(40, the largest N every fold can fit).
  std::vector<Index> candidates;
  /// Folds of the cross-validation: sample s of every sequence is held out in fold s mod cv_folds (>= 2).
  int cv_folds = 5;
  /// false (seed 002 literal): plain linear least squares. true: least squares subject to M(0) = first sample
  /// and M(1) = last sample (an equality-constrained fit, exact to rounding).
  bool through_ends = false;
};

struct BSplineFitResult {
  std::vector<MatrixR> coef;      ///< per sequence, its N x D coefficients
  Index n_basis = 0;              ///< the N used
  double rms = 0.0;               ///< root mean squared fit residual over all samples and dimensions
  std::vector<Index> candidates;  ///< the N tried by the cross-validation (empty when N was given)
  std::vector<double> cv_error;   ///< their held-out root mean squared errors
};

/// Fits every sequence (T_i x D, all the same D, T_i >= N samples) with the same N (seed 002 eq. 4.10: "linear
/// least squares approximation ... all trajectories with the same number of splines"). Throws InvalidArgument
/// naming "sequences" (empty, mixed D, non-finite, too short) or the settings field.
BSplineFitResult fit_bsplines(const SeqList& sequences, const BSplineFitSettings& settings);

/// min ||A x - y||^2 subject to C x = e (A m x n, C p x n, y m x D, e p x D), by the KKT system
/// [A'A C'; C 0] [x; lambda] = [A'y; e] (LU with full pivoting); n x D. C may have zero rows.
Matrix constrained_least_squares(const Matrix& A, const Matrix& y, const Matrix& C, const Matrix& e);

}  // namespace hmmotion::trajectory
