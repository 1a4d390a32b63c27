// The Gaussian HMM model: start and transition probabilities with a topology mask, one Gaussian per state.
// Read-only for every algorithm (docs/architecture.md: a Model is read, a PreparedModel is derived from it, a
// Workspace is written).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hmmotion/core/types.hpp"

namespace hmmotion::hmm {

enum class CovarianceType { Diagonal, Full };

/// "diag" / "full" <-> CovarianceType; throws InvalidArgument(arg) for anything else.
CovarianceType covariance_type_from_string(const std::string& s, const char* arg = "covariance_type");
const char* to_string(CovarianceType c);

/// Which transitions exist. A zero in `transitions` stays zero through training.
struct Topology {
  Matrix transitions;  ///< allowed transitions i -> j as 0/1 (K x K)
  Vector start;        ///< allowed first states as 0/1 (K)
  Vector end;          ///< allowed last states as 0/1 (K); left-to-right models must end in the last state

  Index n_states() const { return transitions.rows(); }
  /// Left-to-right: i -> i, i+1, ..., i+1+skip; starts in state 0; ends in state K-1 when `require_end`.
  static Topology left_to_right(Index n_states, Index skip = 0, bool require_end = true);
  /// Every transition allowed, any start and end state.
  static Topology ergodic(Index n_states);
  /// A user mask (K x K, entries 0/1); start and end default to every state.
  static Topology from_mask(const Matrix& mask, const Vector& start = Vector(), const Vector& end = Vector());
  /// Checks 0/1 entries, at least one allowed start, end and successor per state; throws InvalidArgument.
  void validate(const char* arg = "topology") const;
  /// The fewest frames any sequence needs to start in an allowed start state and finish in an allowed end
  /// state (shortest path + 1); -1 if no end state is reachable.
  Index min_length() const;
};

/// A hidden Markov model with one Gaussian per state.
///
/// Versioning: every GaussianHMM carries a parameter version (`version()`), which a PreparedModel
/// (forward_backward.hpp) records when it is prepared; the algorithms throw StaleModel when the two differ.
/// The parameters are public fields, so **a C++ caller that writes a field (means, variances, covariances,
/// startprob, transmat, topology, covariance_type) must call `touch()` afterwards**; the library's own
/// mutation paths do (set_covariance, m_step, the initialisers, baum_welch). Versions are drawn from one
/// process-wide counter, so two models share a version only when one is an unmodified copy of the other (equal
/// parameters). var_floor is read by training only and needs no touch().
struct GaussianHMM {
  CovarianceType covariance_type = CovarianceType::Diagonal;
  Topology topology;
  Vector startprob;                 ///< initial state probabilities (K), zero outside topology.start
  Matrix transmat;                  ///< transition probabilities a_ij (K x K), rows sum to one, zero outside the mask
  MatrixR means;                    ///< state means (K x D)
  MatrixR variances;                ///< diagonal covariances (K x D); used when covariance_type == Diagonal
  std::vector<Matrix> covariances;  ///< full covariances (K of D x D); used when covariance_type == Full
  Vector var_floor;                 ///< absolute variance floor per dimension (D), applied by training; may be zero

  Index n_states() const { return means.rows(); }
  Index n_dims() const { return means.cols(); }

  /// An untrained model with the given topology: uniform start/transition rows over the mask, zero means,
  /// unit covariances.
  static GaussianHMM make(const Topology& topology, Index n_dims, CovarianceType covariance_type);

  /// The covariance of state k as a D x D matrix, whatever the covariance type.
  Matrix covariance(Index k) const;
  /// Set the covariance of state k from a D x D matrix (its diagonal when Diagonal); calls touch().
  void set_covariance(Index k, const Matrix& c);

  /// The parameter version (see above): equal versions mean equal parameters, as long as every writer of the
  /// public fields called touch().
  std::uint64_t version() const { return version_; }
  /// Mark the parameters as changed (a new version): call after writing any public field.
  void touch() { version_ = next_version(); }

  /// Checks every parameter: shapes, finite, probabilities on the mask summing to one, covariances
  /// symmetric positive definite. Throws InvalidArgument naming the parameter.
  void validate() const;

  /// Expected state durations 1 / (1 - a_ii) in frames (K); infinite for an absorbing state, reported as
  /// a large finite number (1e300) so no NaN or inf leaks out.
  Vector expected_state_durations() const;

  /// The same model over a subset of the dimensions (marginal Gaussians), for scoring partial observations
  /// (seed 003 sec. II-B). `dims` are distinct indices in [0, D).
  GaussianHMM marginal(const std::vector<Index>& dims) const;

 private:
  static std::uint64_t next_version();
  std::uint64_t version_ = next_version();
};

}  // namespace hmmotion::hmm
