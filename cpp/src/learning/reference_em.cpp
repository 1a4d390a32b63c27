#include "hmmotion/learning/reference_em.hpp"

#include <algorithm>
#include <cmath>

#include "hmmotion/core/error.hpp"
#include "hmmotion/core/interrupt.hpp"
#include "hmmotion/core/logsumexp.hpp"
#include "hmmotion/hmm/forward_backward.hpp"
#include "hmmotion/hmm/init.hpp"

namespace hmmotion::learning {

namespace {

void flatten(const CandidateSets& c, const std::vector<std::vector<double>>& w, ReferenceEMWorkspace& ws) {
  ws.flat.clear();
  ws.flat_w.clear();
  for (size_t l = 0; l < c.size(); ++l)
    for (size_t r = 0; r < c[l].size(); ++r)
      if (w[l][r] > 0.0) {
        ws.flat.push_back(c[l][r]);
        ws.flat_w.push_back(w[l][r]);
      }
}

Index total_frames(const CandidateSets& c) {
  Index n = 0;
  for (const auto& s : c) n += s.front().rows();
  return n;
}

void accumulate(hmm::Statistics& into, const hmm::Statistics& s, double w) {
  into.start.noalias() += w * s.start;
  into.trans.noalias() += w * s.trans;
  into.occupancy.noalias() += w * s.occupancy;
  into.first.noalias() += w * s.first;
  if (s.second_diag.size()) into.second_diag.noalias() += w * s.second_diag;
  for (size_t k = 0; k < s.second_full.size(); ++k) into.second_full[k].noalias() += w * s.second_full[k];
}

}  // namespace

void check_candidates(const hmm::GaussianHMM& model, const CandidateSets& candidates,
                      const std::vector<std::vector<double>>& weights) {
  HMMOTION_CHECK_ARG(!candidates.empty(), "candidates", "expected at least one demonstration");
  const Index D = model.n_dims();
  for (size_t l = 0; l < candidates.size(); ++l) {
    const auto& c = candidates[l];
    HMMOTION_CHECK_ARG(!c.empty(), "candidates", "demonstration ", l, " has no candidate reference point");
    for (size_t r = 0; r < c.size(); ++r) {
      HMMOTION_CHECK_ARG(c[r].cols() == D, "candidates", "demonstration ", l, ", candidate ", r, ": expected ", D,
                         " columns, got ", c[r].cols());
      HMMOTION_CHECK_ARG(c[r].rows() == c[0].rows(), "candidates", "demonstration ", l, ", candidate ", r,
                         ": expected ", c[0].rows(), " frames like candidate 0, got ", c[r].rows());
      HMMOTION_CHECK_ARG(c[r].rows() >= model.topology.min_length(), "candidates", "demonstration ", l, " has ",
                         c[r].rows(), " frames; the topology needs at least ", model.topology.min_length());
      HMMOTION_CHECK_ARG(c[r].allFinite(), "candidates", "demonstration ", l, ", candidate ", r,
                         ": expected finite values");
    }
  }
  if (weights.empty()) return;
  HMMOTION_CHECK_ARG(weights.size() == candidates.size(), "weights", "expected one list per demonstration (",
                     candidates.size(), "), got ", weights.size());
  for (size_t l = 0; l < weights.size(); ++l) {
    HMMOTION_CHECK_ARG(weights[l].size() == candidates[l].size(), "weights", "demonstration ", l, ": expected ",
                       candidates[l].size(), " weights, got ", weights[l].size());
    double s = 0.0;
    for (double v : weights[l]) {
      HMMOTION_CHECK_ARG(std::isfinite(v) && v >= 0.0, "weights", "demonstration ", l,
                         ": expected finite non-negative weights, got ", v);
      s += v;
    }
    HMMOTION_CHECK_ARG(std::abs(s - 1.0) <= 1e-9, "weights", "demonstration ", l,
                       ": expected weights summing to 1, got ", s);
  }
}

std::vector<std::vector<double>> uniform_weights(const CandidateSets& candidates) {
  std::vector<std::vector<double>> w(candidates.size());
  for (size_t l = 0; l < candidates.size(); ++l)
    w[l].assign(candidates[l].size(), 1.0 / static_cast<double>(candidates[l].size()));
  return w;
}

void init_reference_model(hmm::GaussianHMM& model, const CandidateSets& candidates,
                          const std::vector<std::vector<double>>& weights, double var_floor_rel, int max_iter,
                          ReferenceEMWorkspace& ws) {
  check_candidates(model, candidates, weights);
  HMMOTION_CHECK_ARG(std::isfinite(var_floor_rel) && var_floor_rel >= 0.0, "var_floor",
                     "expected a finite non-negative relative floor, got ", var_floor_rel);
  const auto w = weights.empty() ? uniform_weights(candidates) : weights;
  flatten(candidates, w, ws);
  const Vector gv = hmm::global_variance(ws.flat, ws.flat_w);
  model.var_floor = var_floor_rel * (gv.array() > 0.0).select(gv, 1.0);
  hmm::init_segmental(model, ws.flat, ws.flat_w, max_iter, ws.train);
}

double reference_log_likelihood(const hmm::GaussianHMM& model, const CandidateSets& candidates,
                                const std::vector<std::vector<double>>& weights, ReferenceEMWorkspace& ws,
                                hmm::Algorithm algorithm, hmm::Kernels kernels) {
  Index max_len = 0;
  for (const auto& c : candidates) max_len = std::max(max_len, c.front().rows());
  ws.train.prepared.prepare(model);
  ws.train.fb.reserve(ws.train.prepared, max_len);
  ws.loglik.resize(candidates.size());
  double J = 0.0;
  for (size_t l = 0; l < candidates.size(); ++l) {
    ws.loglik[l].assign(candidates[l].size(), kNegInf);
    double m = kNegInf;
    for (size_t r = 0; r < candidates[l].size(); ++r) {
      if (weights[l][r] <= 0.0) continue;
      ws.loglik[l][r] =
          hmm::forward_log_likelihood(model, ws.train.prepared, ws.train.fb, candidates[l][r], algorithm, kernels);
      m = logaddexp(m, std::log(weights[l][r]) + ws.loglik[l][r]);
    }
    J += m;
  }
  return J;
}

ReferenceEMResult reference_em(hmm::GaussianHMM& model, const CandidateSets& candidates,
                               const std::vector<std::vector<double>>& weights, const ReferenceEMSettings& settings,
                               ReferenceEMWorkspace& ws) {
  check_candidates(model, candidates, weights);
  HMMOTION_CHECK_ARG(settings.n_iter >= 0, "n_iter", "expected a non-negative number of iterations");
  HMMOTION_CHECK_ARG(!std::isnan(settings.tol), "tol", "expected a number");
  HMMOTION_CHECK_ARG(settings.prune >= 0.0 && settings.prune < 1e-3, "prune", "expected 0 <= prune < 1e-3, got ",
                     settings.prune);
  model.validate();
  std::vector<std::vector<double>> w = weights.empty() ? uniform_weights(candidates) : weights;
  std::vector<std::vector<double>> rho(candidates.size());
  const double tol = settings.tol * static_cast<double>(total_frames(candidates));
  const hmm::TrainSettings ms;
  ws.loglik.resize(candidates.size());
  ReferenceEMResult out;
  for (int it = 0;; ++it) {
    poll_interrupt();
    // E-step: a forward-backward pass per candidate still in play gives log P(z_{l,r}) and its statistics
    // (every demonstration's candidates in one hmm::e_step_each call: four per lockstep pass); the
    // responsibilities rho_{l,r} (A.5, A.7) then weigh the statistics into the totals (A.8-A.13). Each candidate
    // is passed once per iteration.
    ws.total.reset(model);
    ws.flat.clear();
    ws.flat_index.clear();
    for (size_t l = 0; l < candidates.size(); ++l)
      for (size_t r = 0; r < candidates[l].size(); ++r)
        if (w[l][r] > 0.0) {
          ws.flat.push_back(candidates[l][r]);
          ws.flat_index.push_back(r);
        }
    hmm::e_step_each(model, ws.train, ws.flat, settings.algorithm, ws.flat_stats, ws.flat_ll, settings.kernels);
    double J = 0.0;
    size_t first = 0;  // demo l's candidates in play are flat[first, first + their count)
    for (size_t l = 0; l < candidates.size(); ++l) {
      const size_t nr = candidates[l].size();
      auto& ll = ws.loglik[l];
      ll.assign(nr, kNegInf);
      size_t count = 0;
      double m = kNegInf;
      for (size_t r = 0; r < nr; ++r)
        if (w[l][r] > 0.0) {
          ll[r] = ws.flat_ll[first + count++];
          m = std::max(m, std::log(w[l][r]) + ll[r]);
        }
      double s = 0.0;
      rho[l].assign(nr, 0.0);
      for (size_t r = 0; r < nr; ++r)
        if (w[l][r] > 0.0) s += (rho[l][r] = std::exp(std::log(w[l][r]) + ll[r] - m));
      J += m + std::log(s);
      double kept = 0.0;
      for (double& v : rho[l]) {
        v /= s;
        if (v < settings.prune) v = 0.0;  // the largest is >= 1/|R_l| > prune, so one survives
        kept += v;
      }
      for (size_t i = first; i < first + count; ++i) {
        const size_t r = ws.flat_index[i];
        rho[l][r] /= kept;
        if (rho[l][r] > 0.0) accumulate(ws.total, ws.flat_stats[i], rho[l][r]);
      }
      first += count;
    }
    out.history.push_back(J);
    out.weight_history.push_back(w);
    if (!std::isfinite(J)) throw NumericalError("reference_em: the objective is not finite; check the data's scale");
    const size_t n = out.history.size();
    const bool converged = n >= 2 && J - out.history[n - 2] < tol;
    if (converged || it == settings.n_iter || (settings.progress && !settings.progress(it, J))) {
      out.converged = converged;
      break;
    }
    // M-step: lambda (A.8-A.12) and w (A.7)
    hmm::m_step(model, ws.total, ms);
    if (settings.update_weights) w = rho;
    ++out.n_iter;
  }
  // the responsibilities of the last E-step: under the final parameters
  out.weights = settings.update_weights ? rho : w;
  return out;
}

}  // namespace hmmotion::learning
