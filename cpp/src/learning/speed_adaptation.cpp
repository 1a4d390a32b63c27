#include "hmmotion/learning/speed_adaptation.hpp"

#include <algorithm>
#include <cmath>

#include "hmmotion/core/error.hpp"

namespace hmmotion::learning {

Vector observed_state_durations(const VectorI& path, Index n_states) {
  HMMOTION_CHECK_ARG(n_states >= 1, "n_states", "expected >= 1, got ", n_states);
  Vector d = Vector::Zero(n_states);
  for (Index t = 0; t < path.size(); ++t) {
    HMMOTION_CHECK_ARG(path(t) >= 0 && path(t) < n_states, "path", "expected states in [0, ", n_states, "), got ",
                       path(t), " at frame ", t);
    d(path(t)) += 1.0;
  }
  return d;
}

double speed_scale(const hmm::GaussianHMM& model, const Vector& observed_durations, Index i) {
  const Index K = model.n_states();
  HMMOTION_CHECK_ARG(observed_durations.size() == K, "observed_durations", "expected ", K, " entries, got ",
                     observed_durations.size());
  HMMOTION_CHECK_ARG(i >= 1 && i < K, "i", "expected a state in [1, ", K, "), got ", i);
  for (Index k = 0; k < K; ++k)
    HMMOTION_CHECK_ARG(std::isfinite(observed_durations(k)) && observed_durations(k) >= 0, "observed_durations",
                       "expected finite values >= 0, got ", observed_durations(k), " at ", k);
  const double num = observed_durations(i - 1) + observed_durations(i);
  HMMOTION_CHECK_ARG(num > 0, "observed_durations", "states ", i - 1, " and ", i, " were not observed");
  const Vector e = model.expected_state_durations();
  return num / (e(i - 1) + e(i));
}

hmm::GaussianHMM adapt_speed(const hmm::GaussianHMM& model, double s, const SpeedSettings& settings) {
  HMMOTION_CHECK_ARG(std::isfinite(s) && s > 0, "s", "expected a finite speed scale > 0, got ", s);
  hmm::GaussianHMM out = model;
  const Index K = model.n_states();
  for (Index j = 0; j < K; ++j) {
    const double a = model.transmat(j, j);
    const double leave = 1.0 - a;
    if (leave <= 0) continue;  // absorbing
    double a_new = 1.0 - leave / s;
    if (a_new < 0) {
      HMMOTION_CHECK_ARG(settings.clamp, "s", "speed scale ", s, " asks state ", j, " for a duration below one frame",
                         " (a*_jj = ", a_new, " < 0, seed 003 eq. 12); pass clamp=true to clamp it at 0");
      a_new = 0.0;
    }
    // a state that cannot stay (a_jj = 0 in the mask) keeps a_jj = 0
    if (model.topology.transitions(j, j) == 0) a_new = 0.0;
    const double f = (1.0 - a_new) / leave;
    for (Index k = 0; k < K; ++k)
      if (k != j) out.transmat(j, k) = model.transmat(j, k) * f;
    out.transmat(j, j) = a_new;
  }
  out.validate();
  return out;
}

}  // namespace hmmotion::learning
