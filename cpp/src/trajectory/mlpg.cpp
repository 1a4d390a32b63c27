#include "hmmotion/trajectory/mlpg.hpp"

#include <algorithm>
#include <cmath>

#include "hmmotion/core/check.hpp"
#include "hmmotion/core/error.hpp"

namespace hmmotion::trajectory {

namespace {

/// Static dimension D of J-window features with `cols` columns.
Index static_dim(const DeltaWindows& windows, const Eigen::Ref<const MatrixR>& means) {
  const Index J = windows.size();
  HMMOTION_CHECK_ARG(means.rows() >= 1, "means", "expected at least one frame, got ", means.rows());
  HMMOTION_CHECK_ARG(means.cols() >= J && means.cols() % J == 0, "means", "expected D x ", J,
                     " columns (one block of D per window), got ", means.cols());
  check_finite(means, "means");
  return means.cols() / J;
}

/// Constraints with frames resolved to 0..T-1, checked: sizes, finite values, one per frame.
std::vector<std::pair<Index, const Vector*>> resolve(const std::vector<PointConstraint>& constraints, Index T, Index D) {
  std::vector<std::pair<Index, const Vector*>> out;
  out.reserve(constraints.size());
  for (size_t k = 0; k < constraints.size(); ++k) {
    const auto& c = constraints[k];
    const Index f = c.frame < 0 ? T + c.frame : c.frame;
    HMMOTION_CHECK_ARG(f >= 0 && f < T, "constraints", "constraint ", k, " is at frame ", c.frame,
                       ", outside a trajectory of ", T, " frames");
    HMMOTION_CHECK_ARG(c.value.size() == D, "constraints", "constraint ", k, " has ", c.value.size(),
                       " values; expected the static dimension ", D);
    HMMOTION_CHECK_ARG(c.value.allFinite(), "constraints", "constraint ", k, " has a non-finite value");
    for (const auto& o : out)
      HMMOTION_CHECK_ARG(o.first != f, "constraints", "two constraints at frame ", f, "; expected at most one per frame");
    out.emplace_back(f, &c.value);
  }
  return out;
}

/// Frames lo..hi read by the windows at frame t (clamped), and coef[j m + a], the coefficient of window j on
/// frame lo + a after merging the offsets that clamp to the same frame (m = hi - lo + 1).
Index window_rows(const DeltaWindows& windows, Index t, Index T, std::vector<double>& coef, Index& lo) {
  const Index H = windows.max_half_width();
  lo = clamp_frame(t - H, T);
  const Index m = clamp_frame(t + H, T) - lo + 1;
  coef.assign(static_cast<size_t>(windows.size() * m), 0.0);
  for (Index j = 0; j < windows.size(); ++j) {
    const auto& w = windows.scaled(j);
    const Index h = windows.half_width(j);
    for (Index i = -h; i <= h; ++i) coef[static_cast<size_t>(j * m + clamp_frame(t + i, T) - lo)] += w[i + h];
  }
  return m;
}

[[noreturn]] void singular(Index t, const char* what) {
  throw NumericalError(detail::concat(
      "mlpg: the normal equations (W' U^-1 W) c = W' U^-1 M are singular at frame ", t, what,
      ": the means and precisions there do not determine the trajectory. Give positive static-feature "
      "precisions (finite static variances) or a start constraint."));
}

}  // namespace

const MatrixR& mlpg(const DeltaWindows& windows, MlpgWorkspace& ws, const Eigen::Ref<const MatrixR>& means,
                    const Eigen::Ref<const MatrixR>& precisions, const std::vector<PointConstraint>& constraints) {
  const Index D = static_dim(windows, means), T = means.rows(), J = windows.size();
  check_shape(precisions, T, D * J, "precisions");
  check_finite(precisions, "precisions");
  HMMOTION_CHECK_ARG((precisions.array() >= 0.0).all(), "precisions", "expected non-negative precisions, found ",
                     precisions.minCoeff());
  const auto fixed = resolve(constraints, T, D);
  const Index H = windows.max_half_width();
  // interior frames (every offset inside the trajectory) share one table of the non-zero products w_a w_b of
  // each window; only the 2 H boundary frames need the clamped, merged coefficients of window_rows()
  ws.terms_.clear();
  ws.term_start_.assign(static_cast<size_t>(J + 1), 0);
  for (Index j = 0; j < J; ++j) {
    const auto& w = windows.scaled(j);
    const Index h = windows.half_width(j);
    for (Index a = -h; a <= h; ++a) {
      if (w[a + h] == 0.0) continue;
      ws.terms_.push_back({a, a, w[a + h], true});  // right-hand side term
      for (Index b = -h; b <= a; ++b)
        if (w[b + h] != 0.0) ws.terms_.push_back({a, b, w[a + h] * w[b + h], false});
    }
    ws.term_start_[static_cast<size_t>(j + 1)] = static_cast<Index>(ws.terms_.size());
  }
  // the D static dimensions are D independent systems (diagonal U), solved side by side: the right-hand
  // side is the T x D trajectory itself, row-major, as BandedCholesky interleaves its systems
  BandedCholesky& A = ws.chol_;
  A.reset(T, 2 * H, D);
  ws.trajectory_.setZero(T, D);
  double* rhs = ws.trajectory_.data();
  const Index ps = precisions.outerStride(), ms = means.outerStride();
  for (Index t = 0; t < T; ++t) {
    const double* prow = precisions.data() + t * ps;
    const double* mrow = means.data() + t * ms;
    if (t >= H && t + H < T) {
      for (Index j = 0; j < J; ++j) {
        const double* p = prow + j * D;
        const double* mu = mrow + j * D;
        for (Index k = ws.term_start_[static_cast<size_t>(j)]; k < ws.term_start_[static_cast<size_t>(j + 1)]; ++k) {
          const auto& term = ws.terms_[static_cast<size_t>(k)];
          if (term.rhs) {
            double* r = rhs + (t + term.a) * D;
            for (Index d = 0; d < D; ++d) r[d] += term.w * p[d] * mu[d];
          } else {
            double* l = &A.lower(t + term.a, t + term.b);
            for (Index d = 0; d < D; ++d) l[d] += term.w * p[d];
          }
        }
      }
      continue;
    }
    Index lo;
    const Index m = window_rows(windows, t, T, ws.coef_, lo);
    for (Index j = 0; j < J; ++j) {
      const double* p = prow + j * D;
      const double* mu = mrow + j * D;
      const double* c = ws.coef_.data() + j * m;
      for (Index a = 0; a < m; ++a) {
        if (c[a] == 0.0) continue;
        double* r = rhs + (lo + a) * D;
        for (Index d = 0; d < D; ++d) r[d] += c[a] * p[d] * mu[d];
        for (Index b = 0; b <= a; ++b) {
          double* l = &A.lower(lo + a, lo + b);
          for (Index d = 0; d < D; ++d) l[d] += c[a] * c[b] * p[d];
        }
      }
    }
  }
  // hard constraints, then solve
  for (const auto& f : fixed)
    for (Index d = 0; d < D; ++d) A.fix(f.first, (*f.second)(d), rhs, d);
  Index bad_dim = 0;
  const Index bad = A.factorize(1e-13, &bad_dim);
  if (bad >= 0) singular(bad, detail::concat(", static dimension ", bad_dim).c_str());
  A.solve(rhs);
  return ws.trajectory_;
}

const MatrixR& mlpg_full(const DeltaWindows& windows, MlpgWorkspace& ws, const Eigen::Ref<const MatrixR>& means,
                         const Eigen::Ref<const MatrixR>& precisions, const std::vector<PointConstraint>& constraints) {
  const Index D = static_dim(windows, means), T = means.rows(), J = windows.size(), DJ = D * J;
  check_shape(precisions, T, DJ * DJ, "precisions");
  check_finite(precisions, "precisions");
  const auto fixed = resolve(constraints, T, D);
  const Index H = windows.max_half_width();
  // variables interleaved by frame: c(s, d) is unknown s D + d
  ws.chol_.reset(T * D, 2 * H * D + D - 1);
  ws.pmu_.resize(DJ);
  BandedCholesky& A = ws.chol_;
  ws.trajectory_.setZero(T, D);  // the right-hand side, then the solution: unknown t D + d is row t, column d
  double* rhs = ws.trajectory_.data();
  for (Index t = 0; t < T; ++t) {
    const Eigen::Map<const MatrixR> P(precisions.data() + t * precisions.outerStride(), DJ, DJ);
    const double scale = P.cwiseAbs().maxCoeff();
    HMMOTION_CHECK_ARG((P - P.transpose()).cwiseAbs().maxCoeff() <= 1e-10 * scale, "precisions",
                       "frame ", t, ": expected a symmetric (D J) x (D J) matrix");
    ws.pmu_.noalias() = P * means.row(t).transpose();
    Index lo;
    const Index m = window_rows(windows, t, T, ws.coef_, lo);
    const double* coef = ws.coef_.data();
    for (Index a = 0; a < m; ++a) {
      // right-hand side: sum_j c_j(a) (P mu)_j
      for (Index j = 0; j < J; ++j) {
        const double ca = coef[j * m + a];
        if (ca == 0.0) continue;
        for (Index d = 0; d < D; ++d) rhs[(lo + a) * D + d] += ca * ws.pmu_(j * D + d);
      }
      // block (a, b) of W' P W: sum_{j, j'} c_j(a) c_j'(b) P_{j j'}
      for (Index b = 0; b <= a; ++b)
        for (Index j = 0; j < J; ++j) {
          const double ca = coef[j * m + a];
          if (ca == 0.0) continue;
          for (Index k = 0; k < J; ++k) {
            const double g = ca * coef[k * m + b];
            if (g == 0.0) continue;
            for (Index d = 0; d < D; ++d)
              for (Index e = 0; e < (a == b ? d + 1 : D); ++e)
                A.lower((lo + a) * D + d, (lo + b) * D + e) += g * P(j * D + d, k * D + e);
          }
        }
    }
  }
  for (const auto& f : fixed)
    for (Index d = 0; d < D; ++d) A.fix(f.first * D + d, (*f.second)(d), rhs);
  const Index bad = A.factorize();
  if (bad >= 0) singular(bad / D, detail::concat(", static dimension ", bad % D).c_str());
  A.solve(rhs);
  return ws.trajectory_;
}

}  // namespace hmmotion::trajectory
