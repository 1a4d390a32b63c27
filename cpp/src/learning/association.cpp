#include "hmmotion/learning/association.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "hmm_calls.hpp"
#include "hmmotion/core/check.hpp"
#include "hmmotion/core/error.hpp"
#include "hmmotion/trajectory/mlpg.hpp"

namespace hmmotion::learning {

namespace {

/// Throws InvalidArgument(arg) unless dims is non-empty with distinct entries in [0, n); returns the membership mask.
std::vector<bool> check_distinct(const std::vector<Index>& dims, Index n, const char* arg) {
  HMMOTION_CHECK_ARG(!dims.empty(), arg, "expected at least one dimension");
  std::vector<bool> seen(static_cast<size_t>(n), false);
  for (Index d : dims) {
    HMMOTION_CHECK_ARG(d >= 0 && d < n, arg, "expected dimensions in [0, ", n, "), got ", d);
    HMMOTION_CHECK_ARG(!seen[static_cast<size_t>(d)], arg, "dimension ", d, " appears twice");
    seen[static_cast<size_t>(d)] = true;
  }
  return seen;
}

}  // namespace

void StateConditionals::conditional_mean(Index k, const Eigen::Ref<const Vector>& x_o, Eigen::Ref<Vector> out) const {
  out = mean_u.row(k).transpose() + gain[static_cast<size_t>(k)] * (x_o - mean_o.row(k).transpose());
}

StateConditionals condition_states(const hmm::GaussianHMM& model, const std::vector<Index>& observed) {
  HMMOTION_CHECK_ARG(model.covariance_type == hmm::CovarianceType::Full, "model",
                     "association needs full covariances (the cross-covariances Sigma_uo), got a \"",
                     hmm::to_string(model.covariance_type), "\" model: train it with covariance_type=\"full\"");
  const Index D = model.n_dims(), K = model.n_states();
  const std::vector<bool> seen = check_distinct(observed, D, "observed");
  StateConditionals sc;
  sc.observed = observed;
  for (Index d = 0; d < D; ++d)
    if (!seen[static_cast<size_t>(d)]) sc.unobserved.push_back(d);
  const Index Do = static_cast<Index>(observed.size()), Du = static_cast<Index>(sc.unobserved.size());
  sc.mean_o.resize(K, Do);
  sc.mean_u.resize(K, Du);
  sc.gain.resize(static_cast<size_t>(K));
  sc.cov.resize(static_cast<size_t>(K));
  for (Index k = 0; k < K; ++k) {
    const Matrix& S = model.covariances[static_cast<size_t>(k)];
    Matrix Soo(Do, Do), Sou(Do, Du), Suu(Du, Du);
    for (Index a = 0; a < Do; ++a) {
      sc.mean_o(k, a) = model.means(k, observed[a]);
      for (Index b = 0; b < Do; ++b) Soo(a, b) = S(observed[a], observed[b]);
      for (Index b = 0; b < Du; ++b) Sou(a, b) = S(observed[a], sc.unobserved[b]);
    }
    for (Index a = 0; a < Du; ++a) {
      sc.mean_u(k, a) = model.means(k, sc.unobserved[a]);
      for (Index b = 0; b < Du; ++b) Suu(a, b) = S(sc.unobserved[a], sc.unobserved[b]);
    }
    Eigen::LLT<Matrix> llt(Soo);
    if (llt.info() != Eigen::Success)
      throw NumericalError(detail::concat("condition_states: the observed block of state ", k,
                                          "'s covariance is not positive definite; raise the variance floor"));
    if (Du == 0) {  // every dimension observed: nothing to condition (and no zero-column solve, which Eigen
      sc.gain[static_cast<size_t>(k)] = Matrix(0, Do);  // does not define)
      sc.cov[static_cast<size_t>(k)] = Matrix(0, 0);
      continue;
    }
    const Matrix V = llt.matrixL().solve(Sou);  // L^-1 Sigma_ou
    // gain = Sigma_uo Sigma_oo^-1 = (L^-T V)'
    sc.gain[static_cast<size_t>(k)] = llt.matrixU().solve(V).transpose();
    Matrix C = Suu - V.transpose() * V;  // Schur complement
    sc.cov[static_cast<size_t>(k)] = 0.5 * (C + C.transpose());
  }
  return sc;
}

std::vector<Index> observed_feature_dims(const std::vector<Index>& observed_static, Index n_static, Index n_windows) {
  std::vector<Index> out;
  out.reserve(observed_static.size() * static_cast<size_t>(n_windows));
  for (Index j = 0; j < n_windows; ++j)
    for (Index d : observed_static) out.push_back(j * n_static + d);
  return out;
}

namespace {

Index static_dims(const hmm::GaussianHMM& model, const trajectory::DeltaWindows& windows) {
  const Index J = windows.size(), D = model.n_dims();
  HMMOTION_CHECK_ARG(D % J == 0, "windows", "the model's ", D, " dimensions are not a multiple of the ", J, " windows");
  return D / J;
}

void check_static(const std::vector<Index>& obs, Index Ds) { check_distinct(obs, Ds, "observed_static"); }

}  // namespace

AssociationResult associate(const hmm::GaussianHMM& model, const trajectory::DeltaWindows& windows,
                            const std::vector<Index>& observed_static, const Eigen::Ref<const MatrixR>& x_observed,
                            const AssociationSettings& settings) {
  const Index Ds = static_dims(model, windows);
  check_static(observed_static, Ds);
  const StateConditionals sc = condition_states(model, observed_feature_dims(observed_static, Ds, windows.size()));
  return associate(model, sc, windows, observed_static, x_observed, settings);
}

AssociationResult associate(const hmm::GaussianHMM& model, const StateConditionals& sc,
                            const trajectory::DeltaWindows& windows, const std::vector<Index>& observed_static,
                            const Eigen::Ref<const MatrixR>& x_observed, const AssociationSettings& settings) {
  HMMOTION_CHECK_ARG(model.covariance_type == hmm::CovarianceType::Full, "model",
                     "association needs full covariances (the cross-covariances Sigma_uo)");
  const Index Ds = static_dims(model, windows), J = windows.size(), K = model.n_states();
  check_static(observed_static, Ds);
  const Index Dos = static_cast<Index>(observed_static.size());
  HMMOTION_CHECK_ARG(sc.observed == observed_feature_dims(observed_static, Ds, J) && sc.n_states() == K, "sc",
                     "the conditionals were made for other observed dimensions or another model");
  check_shape(x_observed, -1, Dos, "x_observed");
  check_finite(x_observed, "x_observed");
  const hmm::GaussianHMM marg = model.marginal(sc.observed);
  const Index min_len = marg.topology.min_length();
  HMMOTION_CHECK_ARG(x_observed.rows() >= std::max<Index>(min_len, 1), "x_observed", "expected at least ",
                     std::max<Index>(min_len, 1), " frames (the topology's shortest path), got ", x_observed.rows());
  const MatrixR feats = trajectory::dynamic_features(windows, x_observed);  // T x Dos J, columns = sc.observed
  const Index T = feats.rows();
  AssociationResult r;
  r.observed_dims = sc.observed;
  r.unobserved_dims = sc.unobserved;
  if (settings.states == StateEstimate::Posterior) {
    r.log_likelihood = hmm_calls::posteriors(marg, feats, settings.kernels, r.gamma);
    r.path.resize(T);
    for (Index t = 0; t < T; ++t) r.gamma.row(t).maxCoeff(&r.path(t));
  } else {
    r.log_likelihood = hmm_calls::viterbi_path(marg, feats, settings.kernels, r.path);
    r.gamma = MatrixR::Zero(T, K);
    if (std::isfinite(r.log_likelihood))
      for (Index t = 0; t < T; ++t) r.gamma(t, r.path(t)) = 1.0;
  }
  HMMOTION_CHECK_ARG(std::isfinite(r.log_likelihood), "x_observed",
                     "the model cannot emit this observation (log-likelihood -inf)");

  const Index Du = static_cast<Index>(sc.unobserved.size());
  r.trajectory.resize(T, Ds);
  for (Index c = 0; c < Dos; ++c) r.trajectory.col(observed_static[c]) = x_observed.col(c);
  r.conditional_means.resize(T, Du);
  r.conditional_vars.resize(T, Du);
  if (Du == 0) return r;
  const Index Dus = Du / J;  // unobserved static dimensions; sc.unobserved is window-major over them
  std::vector<Index> unobs_static;
  for (Index c = 0; c < Dus; ++c) unobs_static.push_back(sc.unobserved[c]);

  Vector m(Du), mk(Du);
  Matrix C(Du, Du);
  MatrixR prec;
  const bool mlpg = settings.smooth && J > 1;
  if (mlpg) prec.resize(T, Du * Du);
  for (Index t = 0; t < T; ++t) {
    const Vector o = feats.row(t).transpose();
    if (settings.states == StateEstimate::Viterbi) {
      const Index k = r.path(t);
      sc.conditional_mean(k, o, m);
      C = sc.cov[static_cast<size_t>(k)];
    } else {
      m.setZero();
      C.setZero();
      for (Index k = 0; k < K; ++k) {
        const double g = r.gamma(t, k);
        if (g < 1e-300) continue;
        sc.conditional_mean(k, o, mk);
        m += g * mk;
        C.noalias() += g * (sc.cov[static_cast<size_t>(k)] + mk * mk.transpose());
      }
      C.noalias() -= m * m.transpose();
      C = 0.5 * (C + C.transpose());
    }
    r.conditional_means.row(t) = m.transpose();
    r.conditional_vars.row(t) = C.diagonal().transpose();
    if (mlpg) {
      Eigen::LDLT<Matrix> ldlt(C);
      const Matrix P = ldlt.solve(Matrix::Identity(Du, Du));
      HMMOTION_CHECK_ARG(P.allFinite(), "model", "a conditional covariance is singular at frame ", t,
                         "; raise the variance floor");
      for (Index a = 0; a < Du; ++a)
        for (Index b = 0; b < Du; ++b) prec(t, a * Du + b) = 0.5 * (P(a, b) + P(b, a));
    }
  }
  if (mlpg) {
    trajectory::MLPGWorkspace ws;
    const MatrixR& c = trajectory::mlpg_full(windows, ws, r.conditional_means, prec);
    for (Index a = 0; a < Dus; ++a) r.trajectory.col(unobs_static[a]) = c.col(a);
  } else {
    for (Index a = 0; a < Dus; ++a) r.trajectory.col(unobs_static[a]) = r.conditional_means.col(a);
  }
  return r;
}

ChainResult associate_chain(const hmm::GaussianHMM& te_model, const trajectory::DeltaWindows& te_windows,
                            const std::vector<Index>& te_object, const std::vector<Index>& te_effector,
                            const hmm::GaussianHMM& body_model, const trajectory::DeltaWindows& body_windows,
                            const std::vector<Index>& body_effector, const Eigen::Ref<const MatrixR>& x_object,
                            const AssociationSettings& settings) {
  HMMOTION_CHECK_ARG(te_effector.size() == body_effector.size() && !te_effector.empty(), "body_effector",
                     "expected as many body effector dimensions as te_effector (", te_effector.size(), "), got ",
                     body_effector.size());
  const Index Ds = static_dims(te_model, te_windows);
  for (Index d : te_effector)
    HMMOTION_CHECK_ARG(d >= 0 && d < Ds, "te_effector", "expected static dimensions in [0, ", Ds, "), got ", d);
  ChainResult out;
  out.effector = associate(te_model, te_windows, te_object, x_object, settings);
  MatrixR eff(x_object.rows(), static_cast<Index>(te_effector.size()));
  for (size_t c = 0; c < te_effector.size(); ++c)
    eff.col(static_cast<Index>(c)) = out.effector.trajectory.col(te_effector[c]);
  out.body = associate(body_model, body_windows, body_effector, eff, settings);
  return out;
}

}  // namespace hmmotion::learning
