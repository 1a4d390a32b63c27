// The few calls of seed 003's learning code into the HMM area, in one place (private to learning/): each builds
// the model's PreparedModel (the values derived from its parameters) and a scratch Workspace per call.
#pragma once

#include "hmmotion/core/types.hpp"
#include "hmmotion/hmm/forward_backward.hpp"
#include "hmmotion/hmm/kernels.hpp"
#include "hmmotion/hmm/model.hpp"
#include "hmmotion/hmm/viterbi.hpp"

namespace hmmotion::learning::hmm_calls {

/// Throws InvalidArgument(arg) unless x fits the model (columns, finite, at least min_length() frames).
inline void check_observation(const hmm::GaussianHMM& model, const Eigen::Ref<const MatrixR>& x, const char* arg) {
  hmm::check_sequence(model, x, arg);
}

/// log p(x | model) (forward pass), in the log domain: the online recogniser, log-domain by construction, must
/// agree with it to 1e-9 on sequences a model explains extremely badly (the other models' data, the common case in
/// recognition; the scaled pass detects the emissions it drops there and falls back to the log domain too).
inline double log_likelihood(const hmm::GaussianHMM& model, const Eigen::Ref<const MatrixR>& x, hmm::Kernels k) {
  const hmm::PreparedModel prepared(model);
  hmm::Workspace ws;
  return hmm::forward_log_likelihood(model, prepared, ws, x, hmm::Algorithm::Log, k);
}

/// State posteriors (T x K) into gamma; returns log p(x | model).
inline double posteriors(const hmm::GaussianHMM& model, const Eigen::Ref<const MatrixR>& x, hmm::Kernels k,
                         MatrixR& gamma) {
  const hmm::PreparedModel prepared(model);
  hmm::Workspace ws;
  const hmm::PassResult r = hmm::forward_backward(model, prepared, ws, x, hmm::Algorithm::Log, k);  // as above
  gamma = ws.gamma.topRows(x.rows());
  return r.log_likelihood;
}

/// Viterbi path into path; returns its log-probability.
inline double viterbi_path(const hmm::GaussianHMM& model, const Eigen::Ref<const MatrixR>& x, hmm::Kernels k,
                           VectorI& path) {
  const hmm::PreparedModel prepared(model);
  hmm::Workspace ws;
  return hmm::viterbi(model, prepared, ws, x, path, k);
}

}  // namespace hmmotion::learning::hmm_calls
