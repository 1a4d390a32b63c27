// Trains a 3-state left-to-right Gaussian HMM on two short synthetic sequences with the installed hmmotion and
// prints its log-likelihood; exits non-zero if the result is not finite or the library's version() is not the
// version CMake found.
#include <cmath>
#include <cstring>
#include <iostream>

#include "hmmotion/core/version.hpp"
#include "hmmotion/hmm/baum_welch.hpp"
#include "hmmotion/hmm/forward_backward.hpp"
#include "hmmotion/hmm/init.hpp"

int main() {
  using namespace hmmotion;
  MatrixR a(30, 2), b(24, 2);
  for (Index t = 0; t < a.rows(); ++t) a.row(t) << std::sin(0.2 * t), 0.1 * t;
  for (Index t = 0; t < b.rows(); ++t) b.row(t) << std::sin(0.25 * t) + 0.05, 0.12 * t;
  const SeqList seqs{as_seq(a), as_seq(b)};
  auto model = hmm::GaussianHMM::make(hmm::Topology::left_to_right(3), 2, hmm::CovarianceType::Diagonal);
  model.var_floor = 1e-3 * hmm::global_variance(seqs, {});
  hmm::TrainWorkspace ws;
  hmm::init_segmental(model, seqs, {}, 20, ws);
  hmm::TrainSettings settings;
  settings.n_iter = 10;
  const hmm::TrainResult r = hmm::baum_welch(model, seqs, {}, settings, ws);
  const hmm::PreparedModel prepared(model);
  hmm::Workspace fb;
  const double ll = hmm::forward_log_likelihood(model, prepared, fb, a);
  std::cout << "hmmotion " << version() << ": " << r.n_iter << " EM iterations, log-likelihood " << ll << "\n";
  if (std::strcmp(version(), EXPECTED_VERSION) != 0) {
    std::cerr << "version() is " << version() << ", the package config says " << EXPECTED_VERSION << "\n";
    return 1;
  }
  return std::isfinite(ll) ? 0 : 1;
}
