// Motion speed adaptation (seed 003 sec. IV-C, eqs. 11-12): the speed scale s* from the observed state durations
// against the expected ones 1 / (1 - a_ii), and the left-to-right model at the new speed. docs/notes/association.md.
#pragma once

#include "hmmotion/core/types.hpp"
#include "hmmotion/hmm/model.hpp"

namespace hmmotion::learning {

/// D_i: frames spent in each state along a state path (K entries; 0 for a state the path does not visit).
/// Throws InvalidArgument("path") for a state outside [0, K).
Vector observed_state_durations(const VectorI& path, Index n_states);

/// Seed 003 eq. 11: s* = (D_{i-1} + D_i) / (1 / (1 - a_{i-1,i-1}) + 1 / (1 - a_{i,i})), for 1 <= i < K (the paper's
/// trigger is the observed transition from the first to the second state: i = 1 with the states counted from 0, the
/// durations of the two states seen so far). Throws InvalidArgument naming "observed_durations" (size, negative,
/// D_{i-1} + D_i = 0) or "i".
double speed_scale(const hmm::GaussianHMM& model, const Vector& observed_durations, Index i);

struct SpeedSettings {
  /// Seed 003 eq. 12 gives a*_jj < 0 when s* < 1 - a_jj (a state would have to last less than one frame). false
  /// (literal): throw InvalidArgument("s"); true (named extension): clamp a*_jj at 0 (the one-frame minimum).
  bool clamp = false;
};

/// Seed 003 eq. 12: a*_jj = 1 - (1 - a_jj) / s for every state, so 1 / (1 - a*_jj) = s / (1 - a_jj); the mass that
/// leaves state j, 1 - a*_jj, is shared among its successors in the proportions of the model (for a left-to-right
/// model without skips this is the paper's a*_{j,j+1} = 1 - a*_jj); an absorbing state stays absorbing. Returns the
/// adapted copy (validated). Throws InvalidArgument("s") unless s is finite and > 0 (and, unless clamp, s >= 1 - a_jj
/// for every state).
hmm::GaussianHMM adapt_speed(const hmm::GaussianHMM& model, double s, const SpeedSettings& settings = {});

}  // namespace hmmotion::learning
