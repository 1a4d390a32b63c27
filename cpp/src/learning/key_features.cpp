#include "hmmotion/learning/key_features.hpp"

#include <cmath>
#include <limits>

#include "hmmotion/core/error.hpp"

namespace hmmotion::learning {

KeyFeatureResult key_features(const std::vector<hmm::GaussianHMM>& part_models, const KeyFeatureSettings& settings) {
  HMMOTION_CHECK_ARG(!part_models.empty(), "part_models", "expected at least one body part's model");
  HMMOTION_CHECK_ARG(std::isfinite(settings.threshold) && settings.threshold > 0, "threshold",
                     "expected a finite value > 0, got ", settings.threshold);
  const Index D = part_models.front().n_dims();
  for (size_t p = 0; p < part_models.size(); ++p)
    HMMOTION_CHECK_ARG(part_models[p].n_dims() == D, "part_models", "expected every model over ", D,
                       " dimensions, part ", p, " has ", part_models[p].n_dims());
  std::vector<Index> dims = settings.dims;
  if (dims.empty())
    for (Index d = 0; d < D; ++d) dims.push_back(d);
  for (Index d : dims) HMMOTION_CHECK_ARG(d >= 0 && d < D, "dims", "expected indices in [0, ", D, "), got ", d);
  KeyFeatureResult r;
  double best = std::numeric_limits<double>::infinity();
  for (size_t p = 0; p < part_models.size(); ++p) {
    const hmm::GaussianHMM& m = part_models[p];
    const Index K = m.n_states();
    MatrixR s(K, static_cast<Index>(dims.size()));
    std::vector<Index> keys;
    for (Index k = 0; k < K; ++k) {
      const Matrix c = m.covariance(k);
      for (size_t a = 0; a < dims.size(); ++a) {
        const double v = c(dims[a], dims[a]);
        s(k, static_cast<Index>(a)) = settings.measure == SpreadMeasure::Variance ? v : std::sqrt(std::max(v, 0.0));
      }
      const double mx = s.row(k).maxCoeff();
      if (mx < settings.threshold) keys.push_back(k);
      if (mx < best) {
        best = mx;
        r.best_part = static_cast<Index>(p);
        r.best_state = k;
      }
    }
    if (!keys.empty()) r.key_parts.push_back(static_cast<Index>(p));
    r.spread.push_back(std::move(s));
    r.key_states.push_back(std::move(keys));
  }
  return r;
}

}  // namespace hmmotion::learning
