#include "hmmotion/hmm/durations.hpp"

#include <algorithm>

#include "hmmotion/hmm/batch.hpp"

namespace hmmotion::hmm {

Vector mean_path_durations(const GaussianHMM& model, const std::vector<VectorI>& paths,
                           const std::vector<double>& weights) {
  const Index k = model.n_states();
  Vector total = Vector::Zero(k), visits = Vector::Zero(k);
  Index max_len = 1;
  for (size_t n = 0; n < paths.size(); ++n) {
    const double w = weights.empty() ? 1.0 : weights[n];
    const VectorI& p = paths[n];
    max_len = std::max(max_len, p.size());
    Index t = 0;
    while (t < p.size()) {
      Index u = t;
      while (u + 1 < p.size() && p(u + 1) == p(t)) ++u;
      if (p(t) >= 0 && p(t) < k) {
        total(p(t)) += w * static_cast<double>(u - t + 1);
        visits(p(t)) += w;
      }
      t = u + 1;
    }
  }
  const Vector expected = model.expected_state_durations();
  Vector d(k);
  for (Index i = 0; i < k; ++i)
    d(i) = visits(i) > 0 ? total(i) / visits(i) : std::min(expected(i), static_cast<double>(max_len));
  return d;
}

Vector mean_viterbi_durations(const GaussianHMM& model, const SeqList& sequences, const std::vector<double>& weights,
                              Workspace& ws) {
  PreparedModel prepared;
  return mean_viterbi_durations(model, sequences, weights, prepared, ws);
}

Vector mean_viterbi_durations(const GaussianHMM& model, const SeqList& sequences, const std::vector<double>& weights,
                              PreparedModel& prepared, Workspace& ws) {
  Index max_len = 0;
  for (const auto& s : sequences) max_len = std::max(max_len, s.rows());
  prepared.prepare(model);
  ws.reserve(prepared, max_len);
  std::vector<VectorI> paths(sequences.size());
  viterbi_paths(model, prepared, ws, sequences, paths);
  return mean_path_durations(model, paths, weights);
}

}  // namespace hmmotion::hmm
