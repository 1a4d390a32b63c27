// The numerical parts of the motion generator (hmmotion.MotionGenerator, python/hmmotion/generation.py, issue 20):
// the split of a motion's demonstrations into branches, and the start conditioning of a start-conditioned HMM.
//
// Branches: demonstrations of one motion may take different routes (LASA's Multi_Models shapes). Their paths,
// time-normalised to a common frame count F and flattened, are clustered by average linkage under the Euclidean
// distance (the RMS distance between paths when each row is divided by sqrt(F)): repeatedly the two clusters with
// the smallest mean pairwise distance merge (the first such pair in cluster order on ties), the new cluster
// replacing the first of the two and its members following in merge order. The dendrogram is cut before the merge
// m + 1 with the largest ratio h_{m+1} / h_m of consecutive merge heights when that ratio exceeds `gap`; otherwise
// the motion is one branch. Fewer than 3 demonstrations are always one branch.
//
// Start conditioning: a full-covariance HMM over [x, x', x'', x(0)] (the last n_start dimensions the start x(0))
// generates from a new start s through each state's Gaussian conditioned on x(0) = s, as seed 000 eq. 10
// conditions on x^{r_traj}:
//     mu_{a|s,k}    = mu_a,k + Sigma_ab,k (Sigma_bb,k + r I)^-1 (s - mu_b,k)
//     Sigma_{a|s,k} = Sigma_aa,k - Sigma_ab,k (Sigma_bb,k + r I)^-1 Sigma_ba,k
// with the ridge r (in squared units of x) keeping the conditioning well posed with few demonstrations; r = 0 is
// plain Gaussian conditioning (learning::condition_states, which this calls on the ridged covariances).
#pragma once

#include <vector>

#include "hmmotion/core/types.hpp"
#include "hmmotion/hmm/model.hpp"

namespace hmmotion::learning {

struct BranchSettings {
  /// The merge-height ratio above which the demonstrations split (> 1; finite).
  double gap = 4.0;
};

struct BranchResult {
  /// The demonstrations (row indices of `paths`) of each branch, in cluster order; one branch of 0..n-1 when
  /// the motion does not split.
  std::vector<std::vector<Index>> branches;
  Vector heights;    ///< (n - 1) the merge heights in merge order (mean pairwise distance; 0 rows for n < 2)
  Index split = -1;  ///< m: the cut is after merge m (0-based), -1 when the motion is one branch
};

/// Splits the demonstrations `paths` (n x F: one time-normalised, flattened path per row, finite) into branches.
/// Throws InvalidArgument("paths") for an empty or non-finite matrix, ("settings.gap") unless gap > 1 is finite.
/// O(n^3) time, O(n^2) memory.
BranchResult split_branches(const Eigen::Ref<const MatrixR>& paths, const BranchSettings& settings = {});

struct StartConditioningSettings {
  /// r: the ridge added to each state's start-covariance block before conditioning (>= 0, squared units of x).
  double ridge = 1.0;
};

struct StartConditionedStates {
  MatrixR means;                    ///< mu_{a|s,k} (K x Da), Da = D - n_start
  std::vector<Matrix> covariances;  ///< Sigma_{a|s,k} (K of Da x Da), symmetric
};

/// Every state of `model` (full covariance, D dimensions, the last n_start of them the start) conditioned on the
/// start `start` (n_start). Throws InvalidArgument("model") unless the model has full covariances,
/// ("n_start") unless 0 < n_start < D, ("start") for a wrong size or non-finite values, ("settings.ridge") for a
/// negative or non-finite ridge; NumericalError when some Sigma_bb,k + r I is not positive definite.
StartConditionedStates condition_on_start(const hmm::GaussianHMM& model, Index n_start,
                                          const Eigen::Ref<const Vector>& start,
                                          const StartConditioningSettings& settings = {});

}  // namespace hmmotion::learning
