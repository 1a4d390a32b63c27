// Key features of a manipulation task (seed 003 sec. III): one HMM per candidate body part, trained on the object's
// position (and orientation) relative to that part; a state whose variance is below a threshold in every tested
// dimension marks the part as a key body part and the state as a key timing (paper: 10 states, 0.02 m).
// docs/notes/association.md.
#pragma once

#include <vector>

#include "hmmotion/core/types.hpp"
#include "hmmotion/hmm/model.hpp"

namespace hmmotion::learning {

/// What is compared with the threshold. The paper plots "variance in [m]" against 0.02 [m]; the literal reading is
/// the variance itself (in m^2 for positions in m), the other its square root (a length, in m).
enum class SpreadMeasure { Variance, StandardDeviation };

struct KeyFeatureSettings {
  double threshold = 0.02;                          ///< > 0 (seed 003 sec. III: 0.02)
  SpreadMeasure measure = SpreadMeasure::Variance;  ///< literal: the variance
  std::vector<Index> dims;                          ///< the model dimensions tested (empty: all), e.g. x, y, z
};

struct KeyFeatureResult {
  std::vector<MatrixR> spread;                 ///< per part, K x |dims|: the variance (or standard deviation) per state
  std::vector<std::vector<Index>> key_states;  ///< per part, the states below the threshold in every tested dim
  std::vector<Index> key_parts;                ///< parts with at least one key state, ascending
  Index best_part = -1;                        ///< the part whose least-spread state has the smallest max spread
  Index best_state = -1;                       ///< that state
};

/// Seed 003 sec. III step 3 over one trained HMM per candidate part (any covariance type; same D for all).
/// Throws InvalidArgument naming "part_models" (empty, different D), "threshold", "dims".
KeyFeatureResult key_features(const std::vector<hmm::GaussianHMM>& part_models,
                              const KeyFeatureSettings& settings = {});

}  // namespace hmmotion::learning
