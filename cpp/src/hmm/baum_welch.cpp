#include "hmmotion/hmm/baum_welch.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <string>

#include "hmmotion/core/check.hpp"
#include "hmmotion/core/error.hpp"
#include "hmmotion/core/logsumexp.hpp"

namespace hmmotion::hmm {

void Statistics::reset(const GaussianHMM& model) {
  const Index k = model.n_states(), d = model.n_dims();
  start.setZero(k);
  trans.setZero(k, k);
  occupancy.setZero(k);
  first.setZero(k, d);
  if (model.covariance_type == CovarianceType::Diagonal) {
    second_diag.setZero(k, d);
  } else {
    second_full.resize(static_cast<size_t>(k));
    for (auto& s : second_full) s.setZero(d, d);
  }
}

void check_training_data(const GaussianHMM& model, const SeqList& sequences, const std::vector<double>& weights) {
  HMMOTION_CHECK_ARG(!sequences.empty(), "sequences", "expected at least one sequence, got an empty list");
  for (size_t n = 0; n < sequences.size(); ++n) {
    const std::string arg = "sequences[" + std::to_string(n) + "]";
    check_sequence(model, sequences[n], arg.c_str());
  }
  if (weights.empty()) return;
  HMMOTION_CHECK_ARG(weights.size() == sequences.size(), "weights", "expected one weight per sequence (",
                     sequences.size(), "), got ", weights.size());
  double total = 0.0;
  for (size_t n = 0; n < weights.size(); ++n) {
    HMMOTION_CHECK_ARG(std::isfinite(weights[n]) && weights[n] >= 0.0, "weights",
                       "expected finite non-negative weights, got ", weights[n], " at ", n);
    total += weights[n];
  }
  HMMOTION_CHECK_ARG(total > 0.0, "weights", "expected at least one positive weight");
}

double e_step(const GaussianHMM& model, TrainWorkspace& ws, const SeqList& sequences,
              const std::vector<double>& weights, Algorithm algorithm) {
  Index max_len = 0;
  for (const auto& s : sequences) max_len = std::max(max_len, s.rows());
  ws.fb.prepare(model, max_len);
  ws.stats.reset(model);
  Statistics& st = ws.stats;
  const bool diag = model.covariance_type == CovarianceType::Diagonal;
  double total = 0.0;
  for (size_t n = 0; n < sequences.size(); ++n) {
    const double w = weights.empty() ? 1.0 : weights[n];
    if (w == 0.0) continue;
    const SeqView& x = sequences[n];
    const Index T = x.rows();
    const PassResult r = forward_backward(model, ws.fb, x, algorithm);
    if (r.log_likelihood == kNegInf)
      throw NumericalError(detail::concat("sequences[", n, "] has zero probability under the model (",
                                          "its topology cannot emit it)"));
    total += w * r.log_likelihood;
    const auto gamma = ws.fb.gamma.topRows(T);
    // weighted sufficient statistics (seed 000 eqs. A.9-A.13 with the sequence weight w)
    st.start.noalias() += w * gamma.row(0).transpose();
    st.trans.noalias() += w * ws.fb.xi_sum;
    st.occupancy.noalias() += w * gamma.colwise().sum().transpose();
    st.first.noalias() += w * (gamma.transpose() * x);
    if (diag) {
      if (ws.weighted.rows() < T || ws.weighted.cols() != x.cols()) ws.weighted.resize(std::max(T, ws.weighted.rows()), x.cols());
      auto sq = ws.weighted.topRows(T);
      sq = x.array().square().matrix();
      st.second_diag.noalias() += w * (gamma.transpose() * sq);
    } else {
      if (ws.weighted.rows() < T || ws.weighted.cols() != x.cols()) ws.weighted.resize(std::max(T, ws.weighted.rows()), x.cols());
      auto gx = ws.weighted.topRows(T);
      for (Index k = 0; k < model.n_states(); ++k) {
        gx = gamma.col(k).asDiagonal() * x;
        st.second_full[static_cast<size_t>(k)].noalias() += w * (x.transpose() * gx);
      }
    }
  }
  return total;
}

void floor_covariance(Matrix& cov, const Vector& floor) {
  const Index d = cov.rows();
  if (floor.size() != d || !(floor.array() > 0.0).all()) return;
  // constrained ML: Sigma >= F. Whiten by F^{-1/2}, clip eigenvalues at 1, unwhiten.
  thread_local Eigen::SelfAdjointEigenSolver<Matrix> solver;
  thread_local Matrix white, tmp;
  thread_local Vector f, lambda;
  f = floor.array().sqrt().matrix();
  white = f.cwiseInverse().asDiagonal() * cov * f.cwiseInverse().asDiagonal();
  solver.compute(white);
  if (solver.info() != Eigen::Success) return;
  if (solver.eigenvalues().minCoeff() >= 1.0) return;
  lambda = solver.eigenvalues().cwiseMax(1.0);
  tmp.noalias() = solver.eigenvectors() * lambda.asDiagonal();
  white.noalias() = tmp * solver.eigenvectors().transpose();
  cov.noalias() = f.asDiagonal() * white * f.asDiagonal();
  for (Index p = 0; p < d; ++p)
    for (Index q = p + 1; q < d; ++q) cov(p, q) = cov(q, p) = 0.5 * (cov(p, q) + cov(q, p));
}

void m_step(GaussianHMM& model, const Statistics& st, const TrainSettings& settings) {
  const Index k = model.n_states(), d = model.n_dims();
  if (settings.update_startprob) {
    const double s = st.start.sum();
    if (s > 0.0) model.startprob = st.start / s;
  }
  if (settings.update_transmat) {
    for (Index i = 0; i < k; ++i) {
      const double s = st.trans.row(i).sum();
      if (s > 0.0) model.transmat.row(i) = st.trans.row(i) / s;  // zero-count rows keep their values
    }
  }
  for (Index i = 0; i < k; ++i) {
    const double occ = st.occupancy(i);
    if (!(occ > 0.0) || !std::isfinite(occ)) continue;  // a state no data reaches keeps its parameters
    if (settings.update_means) model.means.row(i) = st.first.row(i) / occ;
    if (!settings.update_covars) continue;
    const auto mu = model.means.row(i);
    if (model.covariance_type == CovarianceType::Diagonal) {
      for (Index j = 0; j < d; ++j) {
        double v = st.second_diag(i, j) / occ - 2.0 * mu(j) * st.first(i, j) / occ + mu(j) * mu(j);
        v = std::max(v, model.var_floor(j));
        if (v > 0.0 && std::isfinite(v)) model.variances(i, j) = v;
      }
    } else {
      // Sigma = E[x x'] - mu E[x]' - E[x] mu' + mu mu', in thread-local scratch (no allocation per call)
      thread_local Matrix c;
      thread_local Eigen::LLT<Matrix> llt;
      const Matrix& s2 = st.second_full[static_cast<size_t>(i)];
      c = s2 / occ;
      c.noalias() -= (st.first.row(i).transpose() / occ) * mu;
      c.noalias() -= mu.transpose() * (st.first.row(i) / occ);
      c.noalias() += mu.transpose() * mu;
      for (Index p = 0; p < d; ++p)
        for (Index q = p + 1; q < d; ++q) c(p, q) = c(q, p) = 0.5 * (c(p, q) + c(q, p));
      floor_covariance(c, model.var_floor);
      if (c.allFinite() && llt.compute(c).info() == Eigen::Success) model.covariances[static_cast<size_t>(i)] = c;
    }
  }
  if (!model.means.allFinite() || !model.transmat.allFinite() || !model.startprob.allFinite())
    throw NumericalError("the M-step produced non-finite parameters; check the data scale or raise var_floor");
}

TrainResult baum_welch(GaussianHMM& model, const SeqList& sequences, const std::vector<double>& weights,
                       const TrainSettings& settings, TrainWorkspace& ws) {
  HMMOTION_CHECK_ARG(settings.n_iter >= 0, "n_iter", "expected a non-negative number of iterations, got ",
                     settings.n_iter);
  HMMOTION_CHECK_ARG(!std::isnan(settings.tol), "tol", "expected a number (-inf runs every iteration), got NaN");
  model.validate();
  check_training_data(model, sequences, weights);
  TrainResult result;
  double prev = kNegInf;
  for (int it = 0; it < settings.n_iter; ++it) {
    // E-step at the current parameters, then M-step; convergence is judged on the E-step values (hmmlearn's
    // order, so histories compare one to one)
    const double ll = e_step(model, ws, sequences, weights, settings.algorithm);
    m_step(model, ws.stats, settings);
    ++result.n_iter;
    result.history.push_back(ll);
    if (settings.progress && !settings.progress(it, ll)) break;
    if (std::isfinite(prev) && ll - prev < settings.tol) {
      result.converged = true;
      break;
    }
    prev = ll;
  }
  return result;
}

Vector global_variance(const SeqList& sequences, const std::vector<double>& weights) {
  HMMOTION_CHECK_ARG(!sequences.empty(), "sequences", "expected at least one sequence");
  const Index d = sequences[0].cols();
  Vector s1 = Vector::Zero(d), s2 = Vector::Zero(d);
  double n = 0.0;
  for (size_t i = 0; i < sequences.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    const Eigen::Ref<const MatrixR> x = sequences[i];
    s1 += w * x.colwise().sum().transpose();
    n += w * static_cast<double>(x.rows());
  }
  const Vector mean = s1 / n;
  for (size_t i = 0; i < sequences.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    s2 += w * (sequences[i].rowwise() - mean.transpose()).array().square().colwise().sum().matrix().transpose();
  }
  const Vector var = s2 / n;
  if (!var.allFinite())
    throw NumericalError("the data's variance overflows the double range; rescale the data");
  return var;
}

}  // namespace hmmotion::hmm
