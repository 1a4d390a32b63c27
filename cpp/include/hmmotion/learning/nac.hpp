// Reshaping the key state of a TE-HMM by an episodic natural actor-critic (seed 003 sec. IV-B, eqs. 1-10; the
// natural actor-critic of Peters et al. (2005), seed 003 ref. [18]). docs/notes/association.md.
//
// Policy (seed 003 eq. 1): the key state i's mean mu*_i = mu_i + Theta' e, with e (E) the stacked errors x_err,j
// (seed 003 Steps 1-3: observed minus expected mean of each prediction state j) and Theta (E x Dk) the gains
// [Theta_j] stacked the same way. An episode draws frames x_mod,t ~ N(mu*_i, diag(sigma_i)) for the key state's
// duration (sigma_i its variances), and is scored by the caller's penalty r_e (seed 003 eqs. 2-3: the mean over the
// key state's frames of |x_mod,t - mu_i|, or any other). Per episode
//     phi_e = sum_t gamma^t grad_Theta log pi(x_mod,t),  grad = e ((x_mod,t - mu*_i) ./ sigma_i)'   (seed 003 eq. 7)
//     F += phi_e phi_e',  J += phi_e R_e,  w = F^-1 J                                          (seed 003 eqs. 4-6)
// with R_e = -r_e (seed 003's r_e is a penalty; seed 003 eq. 8's ascent is on its negative). When w has converged over
// `window` episodes (the angle between w now and `window` episodes ago below angle_tol; w is solved once
// min_episodes episodes have been seen since the last update), w is clipped to |w| <=
// w_max and Theta += alpha w (seed 003 eq. 8), then F *= beta, J *= beta (seed 003 eqs. 9-10).
#pragma once

#include <cstdint>
#include <deque>

#include "hmmotion/core/rng.hpp"
#include "hmmotion/core/types.hpp"

namespace hmmotion::learning {

/// The paper gives no values; the defaults are those the linear-Gaussian toy test converges with
/// (tests/cpp/learning/test_reshaping.cpp, docs/notes/association.md).
struct NACSettings {
  double gamma = 1.0;      ///< discount of seed 003 eq. 7, in (0, 1]
  double alpha = 20.0;     ///< learning rate of seed 003 eq. 8, > 0
  double beta = 0.0;       ///< forgetting of seed 003 eqs. 9-10, in [0, 1]
  int window = 5;          ///< episodes over which w must have converged, >= 1
  double angle_tol = 0.2;  ///< radians; w converged when angle(w_t, w_{t-window}) < angle_tol, in (0, pi]
  double w_max = 0.01;     ///< upper limit on |w| (the paper's "upper limit on the natural gradient"), > 0
  /// episodes since the last update before w is solved at all (at least the number of regressors); the paper says
  /// nothing; fewer makes w an interpolation of noise that the window test can pass by chance
  int min_episodes = 20;
  /// false (literal seed 003 eqs. 5-6): regress R_e on phi_e alone. true (named extension, Peters et al.'s episodic
  /// NAC): regress on [phi_e; 1], the constant absorbing the mean return (a baseline).
  bool baseline = false;
  /// true (named extension): also regress on the context, [phi_e; 1; e; the upper triangle of e e'], a baseline that
  /// follows the return's dependence on e (the constant alone leaves it in the residual, whose spread grows with
  /// |Theta - Theta*| and makes the estimate random-walk away; docs/notes/association.md). Implies a constant.
  bool context_baseline = false;
  std::uint64_t seed = 0;  ///< the exploration draws
};

struct NACStep {
  Index episode = 0;     ///< episodes observed
  bool updated = false;  ///< Theta changed by this episode (seed 003 eq. 8)
  Index n_updates = 0;   ///< updates so far
  double penalty = 0;    ///< r_e of this episode
  Vector w;              ///< the current natural gradient (E Dk, Theta row-major), zero before it can be solved
};

/// Episodic NAC for the key-state gains. Not thread-safe (one learner per thread).
class NaturalActorCritic {
 public:
  /// `n_context`: E (> 0). `key_mean`: mu_i (Dk). `key_var`: sigma_i (Dk, > 0). Throws InvalidArgument naming the
  /// argument or the settings field.
  NaturalActorCritic(Index n_context, const Vector& key_mean, const Vector& key_var, const NACSettings& settings = {});
  /// Seed 003 eq. 1: mu_i + Theta' e.
  Vector key_mean(const Eigen::Ref<const Vector>& e) const;
  /// n_frames (>= 1) draws x_mod,t ~ N(key_mean(e), diag(key_var)) from the learner's seeded generator (n_frames x Dk).
  MatrixR sample(const Eigen::Ref<const Vector>& e, Index n_frames);
  /// One episode: the context e, the frames x_mod (T x Dk) the policy drew for it, and their penalty r_e. Updates
  /// the statistics and, when w has converged, Theta.
  const NACStep& observe(const Eigen::Ref<const Vector>& e, const Eigen::Ref<const MatrixR>& x_mod, double penalty);
  const MatrixR& theta() const { return theta_; }  ///< E x Dk
  void set_theta(const MatrixR& theta);
  const NACStep& last() const { return step_; }
  const NACSettings& settings() const { return settings_; }

 private:
  NACSettings settings_;
  Index E_, Dk_, n_extra_ = 0;
  Vector mu_, var_;
  MatrixR theta_;
  Matrix F_;
  Vector J_;
  Index count_ = 0;  // episodes since the last update
  std::deque<Vector> history_;
  Rng rng_;
  NACStep step_;
};

}  // namespace hmmotion::learning
