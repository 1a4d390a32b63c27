// Recognition from partial observation (seed 003 sec. II-B and IV-B.1, after Inamura et al.'s "motion recognition
// from partial observation"): which of several Gaussian HMMs best explains an observation of some of their
// dimensions, scored by the marginal densities of those dimensions (GaussianHMM::marginal). Offline on a whole
// sequence, and online frame by frame: one forward recursion per model (Rabiner (1989) eqs. 19-20, log domain)
// advanced by one frame per push, O(number of allowed transitions) per model and frame (the band of a
// left-to-right model), the prefix never recomputed. docs/notes/association.md.
#pragma once

#include <vector>

#include "hmmotion/core/types.hpp"
#include "hmmotion/hmm/kernels.hpp"
#include "hmmotion/hmm/model.hpp"

namespace hmmotion::learning {

struct RecognitionResult {
  Vector log_likelihoods;  ///< log p(x_o | marginal of model m) (M); -inf where a model cannot emit x
  Vector posterior;        ///< p(m | x_o) from the log-likelihoods and the prior (M)
  Index best = -1;         ///< argmax of the posterior
};

/// Posterior over models from log-likelihoods and log priors (both M; an empty log_prior is uniform). All -inf
/// gives the prior.
Vector model_posterior(const Vector& log_likelihoods, const Vector& log_prior);

/// Offline recognition of x (T x |observed|, columns = the model dimensions `observed`, same D for every model) by
/// each model's marginal over `observed`, the end-state constraint of each topology honoured. `log_prior`: M log
/// prior probabilities, or empty for uniform. Throws InvalidArgument naming "models" (none, or different D),
/// "observed", "x" (shape, non-finite, shorter than every model's min_length), "log_prior".
RecognitionResult recognise_partial(const std::vector<hmm::GaussianHMM>& models, const std::vector<Index>& observed,
                                    const Eigen::Ref<const MatrixR>& x, const Vector& log_prior = Vector(),
                                    hmm::Kernels kernels = hmm::Kernels::Auto);

/// The state after each online frame.
struct OnlineStep {
  Index n_frames = 0;     ///< frames seen
  Vector log_prefix;      ///< log p(x_1..t | model m), any current state (M)
  Vector log_complete;    ///< log p(x_1..t | model m) ending in an allowed end state (M): equals the offline score
  Vector posterior;       ///< p(m | x_1..t) from log_prefix and the prior (M)
  Index best = -1;        ///< argmax of the posterior (the decision)
  double confidence = 0;  ///< posterior(best)
};

/// Online recognition: push one observed frame at a time. The models are copied (their marginals over `observed`,
/// with covariance factors precomputed) at construction; the recogniser then holds the forward variables of one
/// stream. const methods may run from several threads; push and reset may not run concurrently with anything else
/// on the same object (one recogniser per stream).
class OnlineRecognizer {
 public:
  /// Throws as recognise_partial (frames are checked in push).
  OnlineRecognizer(const std::vector<hmm::GaussianHMM>& models, const std::vector<Index>& observed,
                   const Vector& log_prior = Vector());
  /// Forget the stream.
  void reset();
  /// Advance every model's forward recursion by one frame (|observed| entries); returns the updated step. Throws
  /// InvalidArgument("frame") for a wrong length or a non-finite entry.
  const OnlineStep& push(const Eigen::Ref<const Vector>& frame);
  const OnlineStep& step() const { return step_; }
  Index n_models() const { return static_cast<Index>(models_.size()); }
  Index n_observed() const { return n_obs_; }

 private:
  struct Model {
    Vector log_start, end_mask;          // K
    std::vector<Index> in_off, in_from;  // CSR of allowed transitions by destination
    std::vector<double> in_logp;
    MatrixR mean;               // K x Do
    std::vector<Matrix> L;      // Cholesky factors of the marginal covariances
    Vector log_norm;            // -0.5 (Do log 2 pi + log det)
    Vector alpha, next, lb, z;  // scratch: log alphas, emissions, whitening
  };
  void log_emissions(Model& m, const Eigen::Ref<const Vector>& x);
  std::vector<Model> models_;
  Index n_obs_ = 0;
  Vector log_prior_;
  OnlineStep step_;
};

}  // namespace hmmotion::learning
