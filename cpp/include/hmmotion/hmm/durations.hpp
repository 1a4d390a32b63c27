// State durations (seed 000, section 4.2: generation uses each state's mean duration in the training data).
#pragma once

#include <vector>

#include "hmmotion/hmm/forward_backward.hpp"

namespace hmmotion::hmm {

/// Mean number of consecutive frames spent in each state per visit, from the Viterbi alignment of every
/// sequence (weighted by `weights`, empty = ones). A state no alignment visits gets its expected duration
/// 1/(1 - a_ii), capped at the longest sequence. Result: (K), frames.
Vector mean_viterbi_durations(const GaussianHMM& model, const SeqList& sequences, const std::vector<double>& weights,
                              Workspace& ws);
/// The same, preparing `prepared` for `model` (reusing its storage: a trainer's TrainWorkspace::prepared, so the
/// durations after training allocate nothing new).
Vector mean_viterbi_durations(const GaussianHMM& model, const SeqList& sequences, const std::vector<double>& weights,
                              PreparedModel& prepared, Workspace& ws);

/// Mean frames per visit to each state along the given state paths (as mean_viterbi_durations).
Vector mean_path_durations(const GaussianHMM& model, const std::vector<VectorI>& paths,
                           const std::vector<double>& weights);

}  // namespace hmmotion::hmm
