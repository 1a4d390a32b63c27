// Sampling state and observation sequences from a Gaussian HMM.
#pragma once

#include <cstdint>

#include "hmmotion/core/rng.hpp"
#include "hmmotion/hmm/model.hpp"

namespace hmmotion::hmm {

/// Draws n frames: states (n) from startprob/transmat, observations (n x D) from the states' Gaussians.
void sample(const GaussianHMM& model, Index n, Rng& rng, VectorI& states, MatrixR& observations);

}  // namespace hmmotion::hmm
