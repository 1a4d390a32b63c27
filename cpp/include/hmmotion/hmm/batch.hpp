// Forward log-likelihoods and Viterbi paths of many sequences under one model, four sequences at a time in the
// four lanes of an AVX2 vector where the model is left-to-right without skips (the common case of recognition
// and of HTK initialisation); elsewhere, or without AVX2, sequence by sequence. The same results either way:
// the lockstep Viterbi repeats the per-sequence kernel's operations lane by lane (the same paths and
// log-probabilities bit for bit); the lockstep forward keeps each alpha as a mantissa and a binary exponent
// instead of a log (no underflow either, one exp per emission instead of an exp and a log per state and frame)
// and equals the log-domain forward to rounding (tests/cpp/hmm/test_batch.cpp).
#pragma once

#include <vector>

#include "hmmotion/core/types.hpp"
#include "hmmotion/hmm/forward_backward.hpp"
#include "hmmotion/hmm/model.hpp"

namespace hmmotion::hmm {

/// out[n * stride] = forward_log_likelihood(model, prepared, ws, sequences[n], algorithm, kernels) for every n (to
/// rounding). `prepared` must be prepared for `model` (else StaleModel); the sequences must pass check_sequence.
/// Allocation-free after the first call with as many frames. The lockstep passes run with Auto or Avx2 kernels only.
void forward_log_likelihoods(const GaussianHMM& model, const PreparedModel& prepared, Workspace& ws,
                             const SeqList& sequences, double* out, Index stride = 1,
                             Algorithm algorithm = Algorithm::Scaled, Kernels kernels = Kernels::Auto);

/// The lane-interleaved frames and log densities of one viterbi_paths call, kept for the next call on the same
/// sequences (HTK initialisation's passes): that call recomputes only the densities of the states marked in
/// `changed`, which the caller sets to the states whose mean or covariance differ (bit for bit) from the last
/// call's model; the others are the last call's values, which a recomputation would give bit for bit. About half
/// of the states keep their parameters from one segmental k-means pass to the next.
struct DensityReuse {
  std::vector<char> changed;  ///< K, set by the caller before every call but the first after reset()
  void reset() { filled = false; }
  // the kept groups (internal)
  bool filled = false;
  Index stride_x = 0, stride_range = 0, stride_lb = 0;  ///< per frame of a group: 4 D, 2, 4 K
  std::vector<size_t> frames_before;  ///< per group of four: the frames (each group's longest) of the groups before
  std::vector<double> x4, lb4;
  std::vector<Index> range;
};

/// viterbi(model, prepared, ws, sequences[n], paths[n]) for every n: paths[n] (T_n) and, when log_probs is not null,
/// (*log_probs)[n] = log p(x_n, path_n | model), -inf (and a path of -1) when no path can emit x_n. `prepared` must be
/// prepared for `model` (else StaleModel). With `reuse` (the same sequences as its last call), unchanged states'
/// densities are kept (lockstep passes only: Auto or Avx2 kernels).
void viterbi_paths(const GaussianHMM& model, const PreparedModel& prepared, Workspace& ws, const SeqList& sequences,
                   std::vector<VectorI>& paths, std::vector<double>* log_probs = nullptr, DensityReuse* reuse = nullptr,
                   Kernels kernels = Kernels::Auto);

}  // namespace hmmotion::hmm
