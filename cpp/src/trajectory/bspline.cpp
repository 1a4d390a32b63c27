// Uniform cubic B-spline basis and least-squares fit (cpp/include/hmmotion/trajectory/bspline.hpp).
#include "hmmotion/trajectory/bspline.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

#include "hmmotion/core/check.hpp"
#include "hmmotion/core/error.hpp"

namespace hmmotion::trajectory {

UniformCubicBSpline::UniformCubicBSpline(Index n_basis) : n_(n_basis) {
  HMMOTION_CHECK_ARG(n_basis >= 4, "n_basis", "expected at least 4 cubic B-spline basis functions, got ", n_basis);
}

Index UniformCubicBSpline::local_basis(double t, double v[4]) const {
  const Index segments = n_ - 3;
  const double s = std::clamp(t, 0.0, 1.0) * static_cast<double>(segments);
  Index i = static_cast<Index>(std::floor(s));
  if (i > segments - 1) i = segments - 1;
  const double u = s - static_cast<double>(i), u2 = u * u, u3 = u2 * u, w = 1.0 - u;
  v[0] = w * w * w / 6.0;
  v[1] = (3.0 * u3 - 6.0 * u2 + 4.0) / 6.0;
  v[2] = (-3.0 * u3 + 3.0 * u2 + 3.0 * u + 1.0) / 6.0;
  v[3] = u3 / 6.0;
  return i;
}

RowVector UniformCubicBSpline::basis(double t) const {
  HMMOTION_CHECK_ARG(t >= 0.0 && t <= 1.0, "t", "expected a normalised time in [0, 1], got ", t);
  RowVector row = RowVector::Zero(n_);
  double v[4];
  const Index i = local_basis(t, v);
  for (int j = 0; j < 4; ++j) row(i + j) = v[j];
  return row;
}

Matrix UniformCubicBSpline::design(const Vector& t) const {
  Matrix A = Matrix::Zero(t.size(), n_);
  for (Index s = 0; s < t.size(); ++s) A.row(s) = basis(t(s));
  return A;
}

MatrixR UniformCubicBSpline::evaluate(const MatrixR& coef, const Vector& t) const {
  HMMOTION_CHECK_ARG(coef.rows() == n_, "coef", "expected ", n_, " rows (one per basis function), got ", coef.rows());
  MatrixR out(t.size(), coef.cols());
  double v[4];
  for (Index s = 0; s < t.size(); ++s) {
    HMMOTION_CHECK_ARG(t(s) >= 0.0 && t(s) <= 1.0, "t", "expected normalised times in [0, 1], got ", t(s));
    const Index i = local_basis(t(s), v);
    out.row(s) = v[0] * coef.row(i) + v[1] * coef.row(i + 1) + v[2] * coef.row(i + 2) + v[3] * coef.row(i + 3);
  }
  return out;
}

MatrixR UniformCubicBSpline::sample(const MatrixR& coef, Index n) const { return evaluate(coef, normalised_times(n)); }

Vector normalised_times(Index T) {
  HMMOTION_CHECK_ARG(T >= 2, "T", "expected at least 2 samples, got ", T);
  Vector t = Vector::LinSpaced(T, 0.0, 1.0);
  t(T - 1) = 1.0;
  return t;
}

Matrix constrained_least_squares(const Matrix& A, const Matrix& y, const Matrix& C, const Matrix& e) {
  const Index n = A.cols(), p = C.rows();
  HMMOTION_CHECK_ARG(y.rows() == A.rows(), "y", "expected ", A.rows(), " rows like A, got ", y.rows());
  HMMOTION_CHECK_ARG(p == 0 || C.cols() == n, "C", "expected ", n, " columns like A, got ", C.cols());
  HMMOTION_CHECK_ARG(e.rows() == p && (p == 0 || e.cols() == y.cols()), "e", "expected shape (", p, ", ", y.cols(),
                     "), got (", e.rows(), ", ", e.cols(), ")");
  Matrix K = Matrix::Zero(n + p, n + p), rhs(n + p, y.cols());
  K.topLeftCorner(n, n) = A.transpose() * A;
  rhs.topRows(n) = A.transpose() * y;
  if (p > 0) {
    K.topRightCorner(n, p) = C.transpose();
    K.bottomLeftCorner(p, n) = C;
    rhs.bottomRows(p) = e;
  }
  Eigen::FullPivLU<Matrix> lu(K);
  if (!lu.isInvertible())
    throw NumericalError(
        "constrained_least_squares: the KKT matrix is singular (fewer independent samples than basis functions, or "
        "dependent constraints); use fewer basis functions");
  const Matrix x = lu.solve(rhs);
  return x.topRows(n);
}

namespace {

/// The fit of one sequence's rows `rows` (sample indices) with N basis functions.
MatrixR fit_one(const UniformCubicBSpline& bs, const SeqView& y, const std::vector<Index>& rows, bool through_ends) {
  const Index T = y.rows();
  const double scale = 1.0 / static_cast<double>(T - 1);
  Vector t(static_cast<Index>(rows.size()));
  Matrix Y(t.size(), y.cols());
  for (Index r = 0; r < t.size(); ++r) {
    t(r) = rows[r] == T - 1 ? 1.0 : static_cast<double>(rows[r]) * scale;
    Y.row(r) = y.row(rows[r]);
  }
  const Matrix A = bs.design(t);
  Matrix C(0, bs.n_basis()), e(0, y.cols());
  if (through_ends) {
    C.resize(2, bs.n_basis());
    C.row(0) = bs.basis(0.0);
    C.row(1) = bs.basis(1.0);
    e.resize(2, y.cols());
    e.row(0) = y.row(0);
    e.row(1) = y.row(T - 1);
  }
  return constrained_least_squares(A, Y, C, e);
}

}  // namespace

BSplineFitResult fit_bsplines(const SeqList& sequences, const BSplineFitSettings& settings) {
  HMMOTION_CHECK_ARG(!sequences.empty(), "sequences", "expected at least one sequence");
  const Index D = sequences[0].cols();
  Index T_min = std::numeric_limits<Index>::max();
  for (size_t i = 0; i < sequences.size(); ++i) {
    HMMOTION_CHECK_ARG(sequences[i].cols() == D && D > 0, "sequences",
                       detail::concat("expected ", D, " columns in every sequence, got ", sequences[i].cols(),
                                      " in sequence ", i));
    check_finite(sequences[i], "sequences");
    T_min = std::min(T_min, sequences[i].rows());
  }
  HMMOTION_CHECK_ARG(settings.n_basis == 0 || settings.n_basis >= 4, "n_basis",
                     "expected 0 (cross-validation) or at least 4, got ", settings.n_basis);
  HMMOTION_CHECK_ARG(settings.cv_folds >= 2, "cv_folds", "expected at least 2 folds, got ", settings.cv_folds);
  BSplineFitResult out;
  Index N = settings.n_basis;
  if (N == 0) {
    const int k = settings.cv_folds;
    // a fold's training set keeps the end samples and loses about 1/k of the rest
    const Index train_min = T_min - (T_min - 2 + k - 1) / k;
    std::vector<Index> cand = settings.candidates;
    if (cand.empty())
      for (Index n = 4; n <= std::min<Index>(40, train_min - 1); ++n) cand.push_back(n);
    HMMOTION_CHECK_ARG(!cand.empty(), "sequences", "expected sequences long enough for cross-validation (got ", T_min,
                       " samples in the shortest)");
    for (Index n : cand)
      HMMOTION_CHECK_ARG(n >= 4 && n < train_min, "candidates",
                         detail::concat("expected each candidate in [4, ", train_min - 1, "], got ", n));
    double best = std::numeric_limits<double>::infinity();
    for (Index n : cand) {
      const UniformCubicBSpline bs(n);
      double sse = 0.0;
      Index count = 0;
      for (const SeqView& y : sequences) {
        const Index T = y.rows();
        for (int f = 0; f < k; ++f) {
          std::vector<Index> train, test;
          for (Index s = 0; s < T; ++s) (s != 0 && s != T - 1 && s % k == f ? test : train).push_back(s);
          if (test.empty()) continue;
          const MatrixR c = fit_one(bs, y, train, settings.through_ends);
          Vector t(static_cast<Index>(test.size()));
          for (Index r = 0; r < t.size(); ++r) t(r) = static_cast<double>(test[r]) / static_cast<double>(T - 1);
          const MatrixR pred = bs.evaluate(c, t);
          for (Index r = 0; r < t.size(); ++r) sse += (pred.row(r) - y.row(test[r])).squaredNorm();
          count += t.size() * D;
        }
      }
      const double err = std::sqrt(sse / static_cast<double>(std::max<Index>(count, 1)));
      out.candidates.push_back(n);
      out.cv_error.push_back(err);
      if (err < best) {
        best = err;
        N = n;
      }
    }
  }
  HMMOTION_CHECK_ARG(T_min >= N, "sequences",
                     detail::concat("expected at least N = ", N, " samples per sequence, got ", T_min));
  const UniformCubicBSpline bs(N);
  out.n_basis = N;
  double sse = 0.0;
  Index count = 0;
  for (const SeqView& y : sequences) {
    std::vector<Index> all(static_cast<size_t>(y.rows()));
    for (Index s = 0; s < y.rows(); ++s) all[s] = s;
    out.coef.push_back(fit_one(bs, y, all, settings.through_ends));
    sse += (bs.evaluate(out.coef.back(), normalised_times(y.rows())) - y).squaredNorm();
    count += y.size();
  }
  out.rms = std::sqrt(sse / static_cast<double>(count));
  return out;
}

}  // namespace hmmotion::trajectory
