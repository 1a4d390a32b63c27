// Movement library by locally weighted regression over B-spline coefficients
// (cpp/include/hmmotion/learning/movement_library.hpp; derivation in docs/notes/movement.md).
#include "hmmotion/learning/movement_library.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

#include "hmmotion/core/check.hpp"
#include "hmmotion/core/error.hpp"

namespace hmmotion::learning {

using trajectory::UniformCubicBSpline;

double MovementLibrary::tricube(double d) {
  const double a = std::abs(d);
  if (!(a < 1.0)) return 0.0;
  const double u = 1.0 - a * a * a;
  return u * u * u;
}

MovementLibrary::MovementLibrary(const SeqList& examples, const Vector& durations, const MatrixR& features,
                                 const MovementLibrarySettings& settings)
    : MovementLibrary(
          [&] {
            HMMOTION_CHECK_ARG(!examples.empty(), "examples", "expected at least one example (the library is empty)");
            return std::vector<MatrixR>{};
          }(),
          MatrixR(), settings, trajectory::BSplineFitResult{}) {
  const Index n = static_cast<Index>(examples.size());
  HMMOTION_CHECK_ARG(durations.size() == n, "durations", "expected ", n, " durations (one per example), got ",
                     durations.size());
  for (Index i = 0; i < n; ++i)
    HMMOTION_CHECK_ARG(std::isfinite(durations(i)) && durations(i) > 0.0, "durations",
                       "expected finite durations T_i > 0, got ", durations(i), " for example ", i);
  HMMOTION_CHECK_ARG(features.rows() == 0 || features.rows() == n, "features", "expected ", n,
                     " rows (one per example) or none, got ", features.rows());
  check_finite(features, "features");
  for (Index i = 0; i < n; ++i)
    HMMOTION_CHECK_ARG(examples[i].rows() >= 2, "examples", "expected at least 2 samples in example ", i, ", got ",
                       examples[i].rows());
  trajectory::BSplineFitResult fit;
  try {
    fit = trajectory::fit_bsplines(examples, settings.fit);
  } catch (const InvalidArgument& e) {
    if (e.argument() == "sequences") throw InvalidArgument("examples", e.what() + e.argument().size() + 2);
    throw;
  }
  const Index D = examples[0].cols();
  const Index F = features.rows() == 0 ? 0 : features.cols();
  const UniformCubicBSpline bs(fit.n_basis);
  const RowVector B0 = bs.basis(0.0), B1 = bs.basis(1.0);
  MatrixR Q(n, 2 * D + 1 + F);
  for (Index i = 0; i < n; ++i) {
    if (settings.ends_from_samples) {
      Q.row(i).segment(0, D) = examples[i].row(0);
      Q.row(i).segment(D, D) = examples[i].row(examples[i].rows() - 1);
    } else {
      Q.row(i).segment(0, D) = B0 * fit.coef[i];
      Q.row(i).segment(D, D) = B1 * fit.coef[i];
    }
    Q(i, 2 * D) = durations(i);
    if (F > 0) Q.row(i).tail(F) = features.row(i);
  }
  std::vector<MatrixR> coef = fit.coef;
  *this = MovementLibrary(std::move(coef), std::move(Q), settings, std::move(fit));
}

MovementLibrary MovementLibrary::from_coefficients(const std::vector<MatrixR>& coef, const MatrixR& queries,
                                                   const MovementLibrarySettings& settings) {
  return MovementLibrary(coef, queries, settings, trajectory::BSplineFitResult{});
}

MovementLibrary::MovementLibrary(std::vector<MatrixR> coef, MatrixR queries, const MovementLibrarySettings& settings,
                                 trajectory::BSplineFitResult fit)
    : settings_(settings),
      basis_(coef.empty() ? 4 : coef[0].rows()),
      fit_(std::move(fit)),
      coef_(std::move(coef)),
      queries_(std::move(queries)) {
  HMMOTION_CHECK_ARG(settings.support_widening == 0.0 || settings.support_widening > 1.0, "support_widening",
                     "expected 0 (off, the literal seed 002) or a factor > 1, got ", settings.support_widening);
  if (coef_.empty()) {  // the delegating constructor fills the library in afterwards
    return;
  }
  const Index n = n_examples(), N = coef_[0].rows();
  dim_ = coef_[0].cols();
  HMMOTION_CHECK_ARG(dim_ > 0, "coef", "expected at least one dimension");
  for (Index i = 0; i < n; ++i) {
    HMMOTION_CHECK_ARG(coef_[i].rows() == N && coef_[i].cols() == dim_, "coef", "expected every example ", N, " x ",
                       dim_, ", got ", coef_[i].rows(), " x ", coef_[i].cols(), " for example ", i);
    check_finite(coef_[i], "coef");
  }
  HMMOTION_CHECK_ARG(queries_.rows() == n && queries_.cols() >= 2 * dim_ + 1, "queries", "expected ", n,
                     " rows and at least ", 2 * dim_ + 1, " columns, got ", queries_.rows(), " x ", queries_.cols());
  check_finite(queries_, "queries");
  const Index Q = queries_.cols();
  for (Index i = 0; i < n; ++i)
    HMMOTION_CHECK_ARG(queries_(i, 2 * dim_) > 0.0, "durations", "expected T_i > 0, got ", queries_(i, 2 * dim_),
                       " for example ", i);
  if (settings.query_scale.size() == 0) {
    scale_ = Vector::Ones(Q);
  } else {
    HMMOTION_CHECK_ARG(settings.query_scale.size() == Q, "query_scale", "expected ", Q, " weights (2 D + 1 + F), got ",
                       settings.query_scale.size());
    for (Index k = 0; k < Q; ++k)
      HMMOTION_CHECK_ARG(std::isfinite(settings.query_scale(k)) && settings.query_scale(k) > 0.0, "query_scale",
                         "expected finite weights > 0, got ", settings.query_scale(k), " at ", k);
    scale_ = settings.query_scale;
  }
  HMMOTION_CHECK_ARG(settings.bandwidth_neighbours >= 0, "bandwidth_neighbours",
                     "expected 1 (seed 002 eq. 4.18), k > 1, or 0 (leave-one-out), got ",
                     settings.bandwidth_neighbours);
  HMMOTION_CHECK_ARG(settings.end_correction == EndCorrection::Projection ||
                         settings.end_correction == EndCorrection::LinearBlend,
                     "end_correction", "expected Projection or LinearBlend, got ",
                     static_cast<int>(settings.end_correction));
  HMMOTION_CHECK_ARG(settings.residual_correction == ResidualCorrection::None ||
                         settings.residual_correction == ResidualCorrection::Exact,
                     "residual_correction", "expected None or Exact, got ",
                     static_cast<int>(settings.residual_correction));
  for (Index c : settings.bandwidth_candidates)
    HMMOTION_CHECK_ARG(c >= 1, "bandwidth_candidates", "expected candidates >= 1, got ", c);
  dist_.resize(n, n);
  for (Index i = 0; i < n; ++i)
    for (Index j = 0; j < n; ++j) {
      const double dij = (scale_.array() * (queries_.row(i) - queries_.row(j)).transpose().array()).matrix().norm();
      dist_(i, j) = dij;
      if (j == i) continue;
      HMMOTION_CHECK_ARG(dij > 0.0, "examples",
                         detail::concat("examples ", i, " and ", j,
                                        " have the same query point, so a_i = 0 (seed 002 eq. 4.18); seed 002 "
                                        "eq. 4.16 needs a_i > 0: remove one or add a query feature"));
    }
  order_.assign(n, {});
  for (Index i = 0; i < n; ++i) {
    for (Index j = 0; j < n; ++j)
      if (j != i) order_[i].push_back(j);
    std::stable_sort(order_[i].begin(), order_[i].end(), [&](Index x, Index y) { return dist_(i, x) < dist_(i, y); });
  }
  ends_.resize(2, N);
  ends_.row(0) = basis_.basis(0.0);
  ends_.row(1) = basis_.basis(1.0);
  ends_gram_inv_ = (ends_ * ends_.transpose()).inverse();
  // the coefficients of f(t) = t: the uniform cubic B-spline's Greville abscissae, b_k centred on knot (k - 1) h
  greville_.resize(N);
  for (Index k = 0; k < N; ++k) greville_(k) = (static_cast<double>(k) - 1.0) / static_cast<double>(N - 3);
  k_ = settings.bandwidth_neighbours;
  if (k_ == 0) {
    k_candidates_ = settings.bandwidth_candidates;
    if (k_candidates_.empty())
      for (Index c = 1; c <= std::min<Index>(n - 1, 10); ++c) k_candidates_.push_back(c);
    if (k_candidates_.empty()) k_candidates_.push_back(1);  // one example: nothing to hold out
    const Index S = 50;
    const Matrix design = basis_.design(trajectory::normalised_times(S));
    MovementQueryResult r;
    double best = std::numeric_limits<double>::infinity();
    k_ = k_candidates_.front();
    for (Index c : k_candidates_) {
      double err = n > 1 ? 0.0 : std::numeric_limits<double>::infinity();
      for (Index i = 0; i < n && n > 1; ++i) {
        if (!answer(queries_.row(i).transpose(), bandwidths_for(c, i), i, r)) {
          err = std::numeric_limits<double>::infinity();
          break;
        }
        err += (design * (r.coef - coef_[i])).rowwise().norm().mean() / static_cast<double>(n);
      }
      k_error_.push_back(err);
      if (err < best) {
        best = err;
        k_ = c;
      }
    }
  }
  a_ = bandwidths_for(k_, -1);
  if (settings.residual_correction == ResidualCorrection::Exact) {
    // r_i = b_i - bbar_k(q_i), the same computation query() does at q_i (the widening is 1 there: min_i d_i = 0)
    a1_ = bandwidths_for(1, -1);
    MovementQueryResult r;
    std::vector<MatrixR> res(n);
    for (Index i = 0; i < n; ++i) {
      answer(queries_.row(i).transpose(), a_, -1, r, false);  // example i has weight K(0) = 1: always an answer
      res[i] = coef_[i] - r.coef;
    }
    residuals_ = std::move(res);  // non-empty from here on: answer() applies the correction
  }
}

Vector MovementLibrary::bandwidths_for(Index k, Index exclude) const {
  const Index n = n_examples();
  Vector a = Vector::Constant(n, std::numeric_limits<double>::infinity());
  for (Index j = 0; j < n; ++j) {
    if (j == exclude) continue;
    Index seen = 0;
    for (Index l : order_[j]) {
      if (l == exclude) continue;
      a(j) = dist_(j, l);  // capped at the farthest other example when fewer than k remain
      if (++seen == k) break;
    }
  }
  return a;
}

void MovementLibrary::check_query(const Eigen::Ref<const Vector>& q) const {
  HMMOTION_CHECK_ARG(n_examples() > 0, "library", "the library is empty");
  HMMOTION_CHECK_ARG(q.size() == query_size(), "query",
                     detail::concat("expected ", query_size(), " entries [x_start (", dim_, "), x_end (", dim_,
                                    "), T, ", n_features(), " features], got ", q.size()));
  for (Index k = 0; k < q.size(); ++k)
    HMMOTION_CHECK_ARG(std::isfinite(q(k)), "query", "expected finite values, found ", q(k), " at ", k);
  HMMOTION_CHECK_ARG(q(2 * dim_) > 0.0, "query", "expected a duration T > 0 at index ", 2 * dim_, ", got ",
                     q(2 * dim_));
}

double MovementLibrary::raw_distance(const Eigen::Ref<const Vector>& q, Index i) const {
  double s2 = 0.0;
  for (Index k = 0; k < q.size(); ++k) {
    const double v = scale_(k) * (q(k) - queries_(i, k));
    s2 += v * v;
  }
  return std::sqrt(s2);
}

double MovementLibrary::distance(Index i, const Vector& q) const {
  check_query(q);
  HMMOTION_CHECK_ARG(i >= 0 && i < n_examples(), "i", "expected an example index in [0, ", n_examples(), "), got ", i);
  const double r = (scale_.array() * (q - queries_.row(i).transpose()).array()).matrix().norm();
  return std::isinf(a_(i)) ? 0.0 : r / a_(i);
}

void MovementLibrary::query(const Eigen::Ref<const Vector>& q, MovementQueryResult& out,
                            MovementQueryWorkspace& ws) const {
  check_query(q);
  ws.dq.resize(query_size());
  if (!answer(q, a_, -1, out))
    throw InvalidArgument("query",
                          detail::concat("outside the support of every example (the nearest has d_i = ", out.scale,
                                         " >= 1, seed 002 eqs. 4.16-4.17); set "
                                         "support_widening > 1 to widen the kernels"));
}

bool MovementLibrary::answer(const Eigen::Ref<const Vector>& q, const Vector& a, Index exclude,
                             MovementQueryResult& out, bool finish) const {
  const Index n = n_examples(), N = n_basis(), D = dim_;
  out.weights.resize(n);
  double dmin = std::numeric_limits<double>::infinity();
  for (Index i = 0; i < n; ++i) {
    if (i == exclude) {
      out.weights(i) = std::numeric_limits<double>::infinity();
      continue;
    }
    const double d = std::isinf(a(i)) ? 0.0 : raw_distance(q, i) / a(i);  // seed 002 eq. 4.16
    out.weights(i) = d;
    dmin = std::min(dmin, d);
  }
  out.scale = settings_.support_widening > 0.0 ? std::max(1.0, settings_.support_widening * dmin) : 1.0;
  double W = 0.0;
  for (Index i = 0; i < n; ++i) {
    out.weights(i) = tricube(out.weights(i) / out.scale);  // seed 002 eq. 4.17 (0 for the excluded example)
    W += out.weights(i);
  }
  if (!(W > 0.0)) {
    out.scale = dmin;  // reported by query()'s error
    return false;
  }
  // unconstrained minimiser of seed 002 eqs. 4.13 + 4.15: the weighted mean of the coefficients
  out.coef.resize(N, D);
  out.coef.setZero();
  for (Index i = 0; i < n; ++i)
    if (out.weights(i) > 0.0) out.coef.noalias() += (out.weights(i) / W) * coef_[i];
  out.duration = q(2 * D);
  if (!finish) return true;
  if (!residuals_.empty() && exclude < 0) {
    // + sum_i w_i(q) r_i / max(1, sum_i w_i(q)), w_i the literal k = 1 tricube weights (no widening)
    double W1 = 0.0;
    for (Index i = 0; i < n; ++i) W1 += tricube(std::isinf(a1_(i)) ? 0.0 : raw_distance(q, i) / a1_(i));
    const double denom = std::max(1.0, W1);
    for (Index i = 0; i < n; ++i) {
      const double w = tricube(std::isinf(a1_(i)) ? 0.0 : raw_distance(q, i) / a1_(i));
      if (w > 0.0) out.coef.noalias() += (w / denom) * residuals_[i];
    }
  }
  if (!settings_.constrain_ends) return true;
  // seed 002 eq. 4.14: C b = E, C = [B(0); B(1)]; residuals r = C bbar - E per dimension
  for (Index d = 0; d < D; ++d) {
    double r0 = -q(d), r1 = -q(D + d);
    for (Index k = 0; k < N; ++k) {
      r0 += ends_(0, k) * out.coef(k, d);
      r1 += ends_(1, k) * out.coef(k, d);
    }
    if (settings_.end_correction == EndCorrection::LinearBlend) {
      // B(t) (1 - g) = 1 - t and B(t) g = t: the straight-line blend of the residuals, exact at both ends
      for (Index k = 0; k < N; ++k) out.coef(k, d) -= (1.0 - greville_(k)) * r0 + greville_(k) * r1;
      continue;
    }
    // the cost is W ||b - bbar||^2 + const, so the constrained minimiser is the Euclidean projection
    // b = bbar - C' (C C')^-1 (C bbar - E)
    const double l0 = ends_gram_inv_(0, 0) * r0 + ends_gram_inv_(0, 1) * r1;
    const double l1 = ends_gram_inv_(1, 0) * r0 + ends_gram_inv_(1, 1) * r1;
    for (Index k = 0; k < N; ++k) out.coef(k, d) -= ends_(0, k) * l0 + ends_(1, k) * l1;
  }
  return true;
}

MovementQueryResult MovementLibrary::query(const Vector& q) const {
  MovementQueryResult out;
  MovementQueryWorkspace ws;
  query(q, out, ws);
  return out;
}

MatrixR MovementLibrary::generate(const Vector& q, Index n) const {
  const MovementQueryResult r = query(q);
  return basis_.sample(r.coef, n);
}

}  // namespace hmmotion::learning
