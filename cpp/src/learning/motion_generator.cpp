// The motion generator's branches and start conditioning (motion_generator.hpp).
#include "hmmotion/learning/motion_generator.hpp"

#include <cmath>
#include <limits>

#include "hmmotion/core/error.hpp"
#include "hmmotion/learning/association.hpp"

namespace hmmotion::learning {

BranchResult split_branches(const Eigen::Ref<const MatrixR>& paths, const BranchSettings& settings) {
  HMMOTION_CHECK_ARG(std::isfinite(settings.gap) && settings.gap > 1.0, "settings.gap",
                     "expected a finite ratio > 1, got ", settings.gap);
  const Index n = paths.rows();
  HMMOTION_CHECK_ARG(n > 0 && paths.cols() > 0 && paths.allFinite(), "paths",
                     "expected a finite (n >= 1, F >= 1) matrix, got (", n, ", ", paths.cols(), ")");
  BranchResult out;
  std::vector<Index> all(static_cast<size_t>(n));
  for (Index i = 0; i < n; ++i) all[static_cast<size_t>(i)] = i;
  out.heights = Vector::Zero(std::max<Index>(n - 1, 0));
  if (n < 3) {
    out.branches = {all};
    if (n == 2) out.heights[0] = (paths.row(0) - paths.row(1)).norm();
    return out;
  }
  // pairwise Euclidean distances between the paths
  Matrix dist(n, n);
  for (Index i = 0; i < n; ++i)
    for (Index j = 0; j < n; ++j) dist(i, j) = (paths.row(i) - paths.row(j)).norm();
  std::vector<std::vector<Index>> clusters;
  for (Index i = 0; i < n; ++i) clusters.push_back({i});
  // the clusters before every merge: history[m] holds them just before merge m
  std::vector<std::vector<std::vector<Index>>> history;
  for (Index m = 0; m + 1 < n; ++m) {
    double best = std::numeric_limits<double>::infinity();
    size_t ba = 0, bb = 1;
    for (size_t a = 0; a < clusters.size(); ++a)
      for (size_t b = a + 1; b < clusters.size(); ++b) {
        double s = 0.0;
        for (const Index i : clusters[a])
          for (const Index j : clusters[b]) s += dist(i, j);
        const double h = s / static_cast<double>(clusters[a].size() * clusters[b].size());
        if (h < best) {
          best = h;
          ba = a;
          bb = b;
        }
      }
    history.push_back(clusters);
    out.heights[m] = best;
    clusters[ba].insert(clusters[ba].end(), clusters[bb].begin(), clusters[bb].end());
    clusters.erase(clusters.begin() + static_cast<std::ptrdiff_t>(bb));
  }
  // cut before the merge with the largest jump in height, if that jump is more than `gap`
  Index m = 0;
  double top = -1.0;
  for (Index k = 0; k + 1 < n - 1; ++k) {
    const double r = out.heights[k + 1] / std::max(out.heights[k], 1e-12);
    if (r > top) {
      top = r;
      m = k;
    }
  }
  if (!(top > settings.gap)) {
    out.branches = {all};
    return out;
  }
  out.split = m;
  out.branches = history[static_cast<size_t>(m + 1)];
  return out;
}

StartConditionedStates condition_on_start(const hmm::GaussianHMM& model, Index n_start,
                                          const Eigen::Ref<const Vector>& start,
                                          const StartConditioningSettings& settings) {
  HMMOTION_CHECK_ARG(model.covariance_type == hmm::CovarianceType::Full, "model",
                     "start conditioning needs full covariances, got a \"", hmm::to_string(model.covariance_type),
                     "\" model");
  const Index D = model.n_dims(), K = model.n_states();
  HMMOTION_CHECK_ARG(n_start > 0 && n_start < D, "n_start", "expected 0 < n_start < ", D, ", got ", n_start);
  HMMOTION_CHECK_ARG(start.size() == n_start && start.allFinite(), "start", "expected ", n_start,
                     " finite values, got ", start.size());
  HMMOTION_CHECK_ARG(std::isfinite(settings.ridge) && settings.ridge >= 0.0, "settings.ridge",
                     "expected a finite ridge >= 0, got ", settings.ridge);
  // the conditioning on the ridged covariances Sigma_bb + r I (the other blocks unchanged)
  hmm::GaussianHMM ridged = model;
  for (auto& S : ridged.covariances) S.bottomRightCorner(n_start, n_start).diagonal().array() += settings.ridge;
  std::vector<Index> observed;
  for (Index d = D - n_start; d < D; ++d) observed.push_back(d);
  const StateConditionals sc = condition_states(ridged, observed);
  StartConditionedStates out;
  out.means.resize(K, D - n_start);
  Vector mu(D - n_start);
  for (Index k = 0; k < K; ++k) {
    sc.conditional_mean(k, start, mu);
    out.means.row(k) = mu.transpose();
  }
  out.covariances = sc.cov;
  return out;
}

}  // namespace hmmotion::learning
