// Association of unobserved dimensions from observed ones through a Gaussian HMM (seed 003 sec. II-B: "motion
// recognition from partial observation" and "proto-symbol based duplication of an observed motion", Inamura et al.;
// docs/notes/association.md).
//
// The model's D dimensions are D_s static dimensions times J delta windows, window-major (column j D_s + d is window
// j of static dimension d; trajectory/windows.hpp), J = 1 for a model of static features only. The caller names the
// observed static dimensions; their J windows are the observed model dimensions o, every other model dimension is
// unobserved, u. Per state k (full covariance):
//     mu_{u|o,k}(x_o) = mu_u,k + Sigma_uo,k Sigma_oo,k^-1 (x_o - mu_o,k)
//     Sigma_{u|o,k}   = Sigma_uu,k - Sigma_uo,k Sigma_oo,k^-1 Sigma_ou,k          (the Schur complement)
// computed through the Cholesky factor of Sigma_oo,k. The state sequence comes from the marginal model over o
// (GaussianHMM::marginal): the Viterbi path, or the state posteriors gamma_t(k); each frame then has one Gaussian
// over u (the path's state's conditional, or the moment-matched mixture sum_k gamma_t(k) N(mu_{u|o,k}, Sigma_{u|o,k}))
// and MLPG (trajectory/mlpg.hpp, full covariances) turns the per-frame means and precisions of the unobserved
// static and dynamic features into the smooth static trajectory.
#pragma once

#include <vector>

#include "hmmotion/core/types.hpp"
#include "hmmotion/hmm/kernels.hpp"
#include "hmmotion/hmm/model.hpp"
#include "hmmotion/trajectory/windows.hpp"

namespace hmmotion::learning {

/// Per-state Gaussian conditioning of the unobserved on the observed model dimensions.
struct StateConditionals {
  std::vector<Index> observed;    ///< observed model dimensions o (in the caller's order), Do
  std::vector<Index> unobserved;  ///< every other model dimension, ascending, Du
  MatrixR mean_o;                 ///< mu_o,k (K x Do)
  MatrixR mean_u;                 ///< mu_u,k (K x Du)
  std::vector<Matrix> gain;       ///< Sigma_uo,k Sigma_oo,k^-1 (K of Du x Do)
  std::vector<Matrix> cov;        ///< Sigma_{u|o,k} (K of Du x Du), symmetric positive semi-definite

  Index n_states() const { return mean_o.rows(); }
  /// mu_{u|o,k}(x_o) into `out` (Du); x_o has Do entries ordered as `observed`.
  void conditional_mean(Index k, const Eigen::Ref<const Vector>& x_o, Eigen::Ref<Vector> out) const;
};

/// The conditionals of every state of `model` given the model dimensions `observed` (distinct, in [0, D), at least
/// one; may be all of them, then Du = 0). Throws InvalidArgument("model") unless the model has full covariances
/// (association needs the cross-covariances Sigma_uo), InvalidArgument("observed") for bad indices, NumericalError
/// if some Sigma_oo,k is not positive definite.
StateConditionals condition_states(const hmm::GaussianHMM& model, const std::vector<Index>& observed);

/// How the state sequence of the observation is estimated.
enum class StateEstimate {
  Viterbi,   ///< the most likely path; each frame uses its state's conditional (the default)
  Posterior  ///< gamma_t(k) from forward-backward; each frame uses the moment-matched mixture of the conditionals
};

struct AssociationSettings {
  StateEstimate states = StateEstimate::Viterbi;
  /// MLPG over the unobserved static and dynamic features (true), or the conditional means of the static
  /// unobserved features frame by frame (false). With J = 1 both give the same trajectory.
  bool smooth = true;
  hmm::Kernels kernels = hmm::Kernels::Auto;
};

struct AssociationResult {
  MatrixR trajectory;         ///< T x D_s: the observed static dimensions as given, the unobserved associated
  MatrixR conditional_means;  ///< T x Du: per-frame conditional means of the unobserved model dimensions (pre-MLPG)
  MatrixR conditional_vars;   ///< T x Du: their per-frame variances (diagonals of the per-frame covariances)
  MatrixR gamma;              ///< T x K: state posteriors (Posterior) or the one-hot Viterbi path (Viterbi)
  VectorI path;               ///< T: the Viterbi path (Viterbi) or argmax_k gamma_t(k) (Posterior)
  double log_likelihood = 0;  ///< log p(observed features | marginal model) (Posterior) or of the path (Viterbi)
  std::vector<Index> observed_dims;    ///< observed model dimensions
  std::vector<Index> unobserved_dims;  ///< unobserved model dimensions (the columns of conditional_means)
};

/// The observed model dimensions of static dimensions `observed_static` under J windows of a model with D_s static
/// dimensions: j D_s + d for j = 0..J-1, d in observed_static (this order: window-major, as dynamic_features).
std::vector<Index> observed_feature_dims(const std::vector<Index>& observed_static, Index n_static, Index n_windows);

/// Associates the whole static trajectory from the observed static dimensions (see the file comment).
/// `windows`: the J windows the model's features were made with (model D = D_s J). `observed_static`: distinct static
/// dimensions in [0, D_s). `x_observed`: T x |observed_static| static trajectory, T >= the topology's min_length().
/// Throws InvalidArgument naming "model" (no full covariances), "windows" (D not a multiple of J), "observed_static",
/// "x_observed" (shape, non-finite, too short for the topology, or impossible under the model).
AssociationResult associate(const hmm::GaussianHMM& model, const trajectory::DeltaWindows& windows,
                            const std::vector<Index>& observed_static, const Eigen::Ref<const MatrixR>& x_observed,
                            const AssociationSettings& settings = {});

/// One association with precomputed conditionals (sc from condition_states(model, observed_feature_dims(...))).
AssociationResult associate(const hmm::GaussianHMM& model, const StateConditionals& sc,
                            const trajectory::DeltaWindows& windows, const std::vector<Index>& observed_static,
                            const Eigen::Ref<const MatrixR>& x_observed, const AssociationSettings& settings = {});

struct ChainResult {
  AssociationResult effector;  ///< object -> effector through the TE-HMM
  AssociationResult body;      ///< effector -> whole body through the B-HMM
};

/// Seed 003 Fig. 2: object -> effector (TE-HMM) -> whole body (B-HMM). The TE-HMM's static dimensions
/// `te_effector` of the first association become the observation of the B-HMM's static dimensions
/// `body_effector` (same length and order). Throws as associate(), and InvalidArgument("body_effector") when the
/// two lists differ in length.
ChainResult associate_chain(const hmm::GaussianHMM& te_model, const trajectory::DeltaWindows& te_windows,
                            const std::vector<Index>& te_object, const std::vector<Index>& te_effector,
                            const hmm::GaussianHMM& body_model, const trajectory::DeltaWindows& body_windows,
                            const std::vector<Index>& body_effector, const Eigen::Ref<const MatrixR>& x_object,
                            const AssociationSettings& settings = {});

}  // namespace hmmotion::learning
