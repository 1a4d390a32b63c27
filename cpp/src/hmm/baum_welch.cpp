#include "hmmotion/hmm/baum_welch.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <string>

#include "hmmotion/core/check.hpp"
#include "hmmotion/core/error.hpp"
#include "hmmotion/core/logsumexp.hpp"
#include "kernels.hpp"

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

namespace {
// length of the frame features v_t: D first moments, then D squares (diagonal) or D(D+1)/2 products (full)
Index moment_length(const GaussianHMM& model) {
  const Index d = model.n_dims();
  return d + (model.covariance_type == CovarianceType::Diagonal ? d : d * (d + 1) / 2);
}

// frame features v = [x, x^2] (diagonal) or [x, upper triangle of x x'] (full), zero-padded to the stride
void frame_features(const double* x, Index d, bool diag, double* v) {
  for (Index j = 0; j < d; ++j) v[j] = x[j];
  double* s = v + d;
  if (diag) {
    for (Index j = 0; j < d; ++j) s[j] = x[j] * x[j];
  } else {
    for (Index p = 0; p < d; ++p)
      for (Index q = p; q < d; ++q) *s++ = x[p] * x[q];
  }
}

// occ and m point at the occupancy and moment row of state 0 of the range's numbering
void accumulate(const GaussianHMM& model, TrainWorkspace& ws, const double* x, Index lo, Index hi, const double* g,
                double w, double* occ, double* m) {
  const Index ld = ws.moments.cols(), l = moment_length(model);
  double* v = ws.frame.data();
  frame_features(x, model.n_dims(), model.covariance_type == CovarianceType::Diagonal, v);
  if (simd_kernels()) {
    kernels::moments_avx2(v, ld, lo, hi, g, w, occ, m);
    return;
  }
  for (Index k = lo; k < hi; ++k) {
    const double gk = w * g[k];
    if (gk == 0.0) continue;
    occ[k] += gk;
    double* mk = m + k * ld;
    for (Index j = 0; j < l; ++j) mk[j] += gk * v[j];
  }
}
}  // namespace

void begin_moments(const GaussianHMM& model, TrainWorkspace& ws) {
  const Index k = model.n_states(), ld = kernels::padded(moment_length(model));
  if (ws.moments.rows() != k || ws.moments.cols() != ld) ws.moments.resize(k, ld);
  ws.moments.setZero();
  ws.frame.setZero(ld);  // padding lanes stay zero
}

void add_frame_moments(const GaussianHMM& model, TrainWorkspace& ws, const double* x, Index lo, Index hi,
                       const double* g, double w) {
  accumulate(model, ws, x, lo, hi, g, w, ws.stats.occupancy.data(), ws.moments.data());
}

void add_frame_moments(const GaussianHMM& model, TrainWorkspace& ws, const double* x, Index state, double w) {
  // the range [0, 1) of states numbered from `state`, with posterior 1
  const double one = 1.0;
  accumulate(model, ws, x, 0, 1, &one, w, ws.stats.occupancy.data() + state,
             ws.moments.data() + state * ws.moments.cols());
}

void end_moments(const GaussianHMM& model, TrainWorkspace& ws) {
  const Index k = model.n_states(), d = model.n_dims();
  Statistics& st = ws.stats;
  for (Index i = 0; i < k; ++i) {
    const double* m = ws.moments.data() + i * ws.moments.cols();
    for (Index j = 0; j < d; ++j) st.first(i, j) += m[j];
    const double* s = m + d;
    if (model.covariance_type == CovarianceType::Diagonal) {
      for (Index j = 0; j < d; ++j) st.second_diag(i, j) += s[j];
    } else {
      Matrix& c = st.second_full[static_cast<size_t>(i)];
      for (Index p = 0; p < d; ++p)
        for (Index q = p; q < d; ++q) {
          c(p, q) += *s;
          if (q != p) c(q, p) += *s;
          ++s;
        }
    }
  }
}

double e_step(const GaussianHMM& model, TrainWorkspace& ws, const SeqList& sequences,
              const std::vector<double>& weights, Algorithm algorithm) {
  Index max_len = 0;
  for (const auto& s : sequences) max_len = std::max(max_len, s.rows());
  ws.fb.prepare(model, max_len);
  ws.stats.reset(model);
  begin_moments(model, ws);
  Statistics& st = ws.stats;
  const Index k = model.n_states();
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
    // weighted sufficient statistics (seed 000 eqs. A.9-A.13 with the sequence weight w), over each
    // frame's window of states (gamma is exactly zero outside it)
    const double* g = ws.fb.gamma.data();
    for (Index j = 0; j < k; ++j) st.start(j) += w * g[j];
    st.trans.noalias() += w * ws.fb.xi_sum;
    for (Index t = 0; t < T; ++t)
      add_frame_moments(model, ws, x.data() + t * x.outerStride(), ws.fb.win_lo(t), ws.fb.win_hi(t),
                        g + t * ws.fb.gamma.cols(), w);
  }
  end_moments(model, ws);
  return total;
}

void floor_covariance(Matrix& cov, const Vector& floor) {
  const Index d = cov.rows();
  if (floor.size() != d || !(floor.array() > 0.0).all()) return;
  // constrained ML: Sigma >= F. Whiten by F^{-1/2}, clip eigenvalues at 1, unwhiten.
  thread_local Eigen::SelfAdjointEigenSolver<Matrix> solver;
  thread_local Matrix white, tmp;
  thread_local Vector f, lambda;
  // Sigma - F positive definite <=> every whitened eigenvalue exceeds 1: nothing to clip (one 6x6 Cholesky
  // instead of an eigen-decomposition in the common case)
  thread_local Eigen::LLT<Matrix> llt;
  thread_local Matrix shifted;
  shifted = cov;
  shifted.diagonal() -= floor;
  if (llt.compute(shifted).info() == Eigen::Success) return;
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
