// Viterbi decoding (Rabiner (1989) eqs. 30-35) in the log domain, honouring the topology's end states.
#pragma once

#include "hmmotion/core/types.hpp"
#include "hmmotion/hmm/forward_backward.hpp"

namespace hmmotion::hmm {

/// Most likely state path of x (T x D). Writes `path` (T); returns its joint log-probability
/// log p(x, path | model), -inf when no path can emit x. `kernels`: hmm/kernels.hpp (Reference:
/// reference::viterbi).
double viterbi(const GaussianHMM& model, const PreparedModel& prepared, Workspace& ws,
               const Eigen::Ref<const MatrixR>& x, VectorI& path, Kernels kernels = Kernels::Auto);

/// Viterbi on precomputed log emissions (top T rows of ws.log_b). Reference kernels run as Scalar here.
double viterbi_from_log_b(const GaussianHMM& model, const PreparedModel& prepared, Workspace& ws, Index T,
                          VectorI& path, Kernels kernels = Kernels::Auto);

}  // namespace hmmotion::hmm
