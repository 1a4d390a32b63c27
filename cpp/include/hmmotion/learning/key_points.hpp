// Common key points (seed 002 sec. 4.4): an HMM trained on every demonstration's key-point sequence (Baum-Welch for
// multiple observations), the Viterbi state sequence of each, and the states that appear in every (or almost every)
// sequence; the movement is reproduced through those states' key points.
//
// A key-point sequence is n_d x F (trajectory/key_points.hpp: key_point_sequence gives [position, normalised
// time], F = D + 1). The HMM is left-to-right with skips (a demonstration may lack some key points), K states
// (default: the largest n_d), diagonal Gaussians, initialised by segmental k-means (hmm/init.hpp) and trained by
// Baum-Welch (hmm/baum_welch.hpp). A state is common when the Viterbi paths of at least ceil(min_fraction * D)
// sequences visit it. Its common key point is the mean of the key points the paths assign to it (over the
// sequences that visit it); its time is their mean normalised time (the last column).
#pragma once

#include <vector>

#include "hmmotion/core/types.hpp"
#include "hmmotion/hmm/model.hpp"

namespace hmmotion::learning {

struct CommonKeyPointSettings {
  Index n_states = 0;           ///< K (>= 2); 0: the longest key-point sequence's length
  Index skip = 2;               ///< states a transition may skip (left-to-right topology)
  double min_fraction = 1.0;    ///< "every (or almost every)": the fraction of sequences that must visit a state
  int n_iter = 50;              ///< Baum-Welch iterations at most
  double var_floor_rel = 1e-3;  ///< variance floor relative to the global variance of the key points
};

struct CommonKeyPointResult {
  hmm::GaussianHMM model;            ///< the trained HMM
  std::vector<VectorI> paths;        ///< Viterbi state path of each sequence
  std::vector<Index> common_states;  ///< states visited by enough sequences, increasing
  MatrixR points;                    ///< common key points, one per common state (F columns, time last)
  std::vector<double> history;       ///< Baum-Welch log-likelihoods
};

/// Throws InvalidArgument naming "sequences" (none, mixed F, fewer than 2 rows, non-finite) or the settings field.
CommonKeyPointResult common_key_points(const SeqList& sequences, const CommonKeyPointSettings& settings);

}  // namespace hmmotion::learning
