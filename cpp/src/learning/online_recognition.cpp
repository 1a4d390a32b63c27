#include "hmmotion/learning/online_recognition.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>

#include "hmm_calls.hpp"
#include "hmmotion/core/check.hpp"
#include "hmmotion/core/error.hpp"
#include "hmmotion/core/logsumexp.hpp"

namespace hmmotion::learning {

namespace {
constexpr double kLog2Pi = 1.8378770664093454836;

void check_models(const std::vector<hmm::GaussianHMM>& models, const std::vector<Index>& observed,
                  const Vector& log_prior) {
  HMMOTION_CHECK_ARG(!models.empty(), "models", "expected at least one model");
  const Index D = models.front().n_dims();
  for (size_t m = 0; m < models.size(); ++m)
    HMMOTION_CHECK_ARG(models[m].n_dims() == D, "models", "expected every model over ", D, " dimensions, model ", m,
                       " has ", models[m].n_dims());
  HMMOTION_CHECK_ARG(!observed.empty(), "observed", "expected at least one observed dimension");
  for (Index d : observed)
    HMMOTION_CHECK_ARG(d >= 0 && d < D, "observed", "expected dimensions in [0, ", D, "), got ", d);
  HMMOTION_CHECK_ARG(log_prior.size() == 0 || log_prior.size() == static_cast<Index>(models.size()), "log_prior",
                     "expected ", models.size(), " entries or none, got ", log_prior.size());
  if (log_prior.size() > 0)
    for (Index m = 0; m < log_prior.size(); ++m)
      HMMOTION_CHECK_ARG(!std::isnan(log_prior(m)) && log_prior(m) < std::numeric_limits<double>::infinity(),
                         "log_prior", "expected finite or -inf entries, got ", log_prior(m));
}
}  // namespace

Vector model_posterior(const Vector& log_likelihoods, const Vector& log_prior) {
  const Index M = log_likelihoods.size();
  Vector lp = log_prior.size() ? log_prior : Vector::Constant(M, -std::log(static_cast<double>(M)));
  Vector s = log_likelihoods + lp;
  const double mx = s.maxCoeff();
  if (!std::isfinite(mx)) s = lp;
  const double z = logsumexp(s);
  return (s.array() - z).exp().matrix();
}

RecognitionResult recognise_partial(const std::vector<hmm::GaussianHMM>& models, const std::vector<Index>& observed,
                                    const Eigen::Ref<const MatrixR>& x, const Vector& log_prior, hmm::Kernels kernels) {
  check_models(models, observed, log_prior);
  check_shape(x, -1, static_cast<Index>(observed.size()), "x");
  check_finite(x, "x");
  RecognitionResult r;
  const Index M = static_cast<Index>(models.size());
  r.log_likelihoods.resize(M);
  bool any = false;
  for (Index m = 0; m < M; ++m) {
    const hmm::GaussianHMM marg = models[static_cast<size_t>(m)].marginal(observed);
    if (x.rows() < marg.topology.min_length()) {
      r.log_likelihoods(m) = kNegInf;
      continue;
    }
    any = true;
    r.log_likelihoods(m) = hmm_calls::log_likelihood(marg, x, kernels);
  }
  HMMOTION_CHECK_ARG(any, "x", "too short for every model: ", x.rows(), " frames (a prefix needs at least ",
                     "the shortest path through a topology)");
  r.posterior = model_posterior(r.log_likelihoods, log_prior);
  r.posterior.maxCoeff(&r.best);
  return r;
}

OnlineRecognizer::OnlineRecognizer(const std::vector<hmm::GaussianHMM>& models, const std::vector<Index>& observed,
                                   const Vector& log_prior)
    : n_obs_(static_cast<Index>(observed.size())), log_prior_(log_prior) {
  check_models(models, observed, log_prior);
  for (const auto& full : models) {
    const hmm::GaussianHMM g = full.marginal(observed);
    const Index K = g.n_states(), Do = n_obs_;
    Model m;
    m.log_start = g.startprob.array().log().matrix();
    m.end_mask = g.topology.end;
    m.in_off.assign(1, 0);
    for (Index j = 0; j < K; ++j) {
      for (Index i = 0; i < K; ++i)
        if (g.transmat(i, j) > 0) {
          m.in_from.push_back(i);
          m.in_logp.push_back(std::log(g.transmat(i, j)));
        }
      m.in_off.push_back(static_cast<Index>(m.in_from.size()));
    }
    m.mean = g.means;
    m.L.resize(static_cast<size_t>(K));
    m.log_norm.resize(K);
    for (Index k = 0; k < K; ++k) {
      Eigen::LLT<Matrix> llt(g.covariance(k));
      if (llt.info() != Eigen::Success)
        throw NumericalError("OnlineRecognizer: a marginal covariance is not positive definite");
      m.L[static_cast<size_t>(k)] = llt.matrixL();
      m.log_norm(k) =
          -0.5 * (static_cast<double>(Do) * kLog2Pi) - m.L[static_cast<size_t>(k)].diagonal().array().log().sum();
    }
    m.alpha.resize(K);
    m.next.resize(K);
    m.lb.resize(K);
    m.z.resize(Do);
    models_.push_back(std::move(m));
  }
  reset();
}

void OnlineRecognizer::reset() {
  const Index M = n_models();
  step_.n_frames = 0;
  step_.log_prefix = Vector::Zero(M);
  step_.log_complete = Vector::Constant(M, kNegInf);
  step_.posterior = model_posterior(Vector::Zero(M), log_prior_);
  step_.posterior.maxCoeff(&step_.best);
  step_.confidence = step_.posterior(step_.best);
}

void OnlineRecognizer::log_emissions(Model& m, const Eigen::Ref<const Vector>& x) {
  const Index K = m.mean.rows();
  for (Index k = 0; k < K; ++k) {
    m.z = x - m.mean.row(k).transpose();
    m.L[static_cast<size_t>(k)].triangularView<Eigen::Lower>().solveInPlace(m.z);
    m.lb(k) = m.log_norm(k) - 0.5 * m.z.squaredNorm();
  }
}

const OnlineStep& OnlineRecognizer::push(const Eigen::Ref<const Vector>& frame) {
  HMMOTION_CHECK_ARG(frame.size() == n_obs_, "frame", "expected ", n_obs_, " entries, got ", frame.size());
  check_finite(frame, "frame");
  const Index M = n_models();
  for (Index mi = 0; mi < M; ++mi) {
    Model& m = models_[static_cast<size_t>(mi)];
    const Index K = m.mean.rows();
    log_emissions(m, frame);
    if (step_.n_frames == 0) {
      m.next = m.log_start + m.lb;
    } else {
      for (Index j = 0; j < K; ++j) {
        double mx = kNegInf;
        for (Index e = m.in_off[j]; e < m.in_off[j + 1]; ++e) mx = std::max(mx, m.alpha(m.in_from[e]) + m.in_logp[e]);
        double s = 0.0;
        if (std::isfinite(mx))
          for (Index e = m.in_off[j]; e < m.in_off[j + 1]; ++e)
            s += std::exp(m.alpha(m.in_from[e]) + m.in_logp[e] - mx);
        m.next(j) = std::isfinite(mx) ? mx + std::log(s) + m.lb(j) : kNegInf;
      }
    }
    m.alpha.swap(m.next);
    step_.log_prefix(mi) = logsumexp(m.alpha);
    double mx = kNegInf;
    for (Index k = 0; k < K; ++k)
      if (m.end_mask(k) > 0) mx = std::max(mx, m.alpha(k));
    double s = 0.0;
    if (std::isfinite(mx))
      for (Index k = 0; k < K; ++k)
        if (m.end_mask(k) > 0) s += std::exp(m.alpha(k) - mx);
    step_.log_complete(mi) = std::isfinite(mx) ? mx + std::log(s) : kNegInf;
  }
  ++step_.n_frames;
  step_.posterior = model_posterior(step_.log_prefix, log_prior_);
  step_.posterior.maxCoeff(&step_.best);
  step_.confidence = step_.posterior(step_.best);
  return step_;
}

}  // namespace hmmotion::learning
