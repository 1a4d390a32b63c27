// Common key points by Viterbi (cpp/include/hmmotion/learning/key_points.hpp).
#include "hmmotion/learning/key_points.hpp"

#include <algorithm>
#include <cmath>

#include "hmmotion/core/check.hpp"
#include "hmmotion/core/error.hpp"
#include "hmmotion/hmm/baum_welch.hpp"
#include "hmmotion/hmm/init.hpp"
#include "hmmotion/hmm/viterbi.hpp"

namespace hmmotion::learning {

CommonKeyPointResult common_key_points(const SeqList& seqs, const CommonKeyPointSettings& st) {
  HMMOTION_CHECK_ARG(!seqs.empty(), "sequences", "expected at least one key-point sequence");
  const Index F = seqs[0].cols();
  Index longest = 0;
  for (size_t i = 0; i < seqs.size(); ++i) {
    HMMOTION_CHECK_ARG(seqs[i].cols() == F && seqs[i].rows() >= 2, "sequences",
                       detail::concat("expected at least 2 key points of ", F, " columns in sequence ", i));
    check_finite(seqs[i], "sequences");
    longest = std::max(longest, seqs[i].rows());
  }
  HMMOTION_CHECK_ARG(st.n_states == 0 || st.n_states >= 2, "n_states", "expected 0 or at least 2, got ", st.n_states);
  HMMOTION_CHECK_ARG(st.skip >= 0, "skip", "expected >= 0, got ", st.skip);
  HMMOTION_CHECK_ARG(st.min_fraction > 0 && st.min_fraction <= 1, "min_fraction", "expected a fraction in (0, 1], got ",
                     st.min_fraction);
  HMMOTION_CHECK_ARG(st.n_iter >= 0, "n_iter", "expected >= 0, got ", st.n_iter);
  const Index K = st.n_states == 0 ? longest : st.n_states;
  CommonKeyPointResult out;
  out.model = hmm::GaussianHMM::make(hmm::Topology::left_to_right(K, st.skip, true), F, hmm::CovarianceType::Diagonal);
  const std::vector<double> weights(seqs.size(), 1.0);
  out.model.var_floor = st.var_floor_rel * hmm::global_variance(seqs, weights);
  hmm::TrainWorkspace ws;
  hmm::init_segmental(out.model, seqs, weights, 20, ws);
  hmm::TrainSettings ts;
  ts.n_iter = st.n_iter;
  ts.tol = 1e-6;
  out.history = hmm::baum_welch(out.model, seqs, weights, ts, ws).history;
  std::vector<int> visits(static_cast<size_t>(K), 0);
  MatrixR sum = MatrixR::Zero(K, F);
  Vector count = Vector::Zero(K);
  const hmm::PreparedModel prepared(out.model);
  hmm::Workspace fb;
  for (const SeqView& x : seqs) {
    VectorI path;
    const double lp = hmm::viterbi(out.model, prepared, fb, x, path);
    if (!std::isfinite(lp))
      throw NumericalError("common_key_points: a key-point sequence has no Viterbi path (too short for the topology?)");
    std::vector<bool> seen(static_cast<size_t>(K), false);
    for (Index t = 0; t < path.size(); ++t) {
      seen[path(t)] = true;
      sum.row(path(t)) += x.row(t);
      count(path(t)) += 1;
    }
    for (Index k = 0; k < K; ++k) visits[k] += seen[k] ? 1 : 0;
    out.paths.push_back(path);
  }
  const double need = std::ceil(st.min_fraction * static_cast<double>(seqs.size()) - 1e-9);
  for (Index k = 0; k < K; ++k)
    if (visits[k] >= need) out.common_states.push_back(k);
  out.points.resize(static_cast<Index>(out.common_states.size()), F);
  for (size_t j = 0; j < out.common_states.size(); ++j) {
    const Index k = out.common_states[j];
    out.points.row(static_cast<Index>(j)) = sum.row(k) / count(k);
  }
  return out;
}

}  // namespace hmmotion::learning
