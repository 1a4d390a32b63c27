// Baum-Welch (EM) training over many weighted variable-length sequences (seed 000 eqs. A.7-A.13 with
// the per-sequence weights that reference-point-weighted EM needs: each sequence's sufficient statistics
// are multiplied by its weight).
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "hmmotion/core/types.hpp"
#include "hmmotion/hmm/batch.hpp"
#include "hmmotion/hmm/forward_backward.hpp"
#include "hmmotion/hmm/model.hpp"

namespace hmmotion::hmm {

struct TrainSettings {
  int n_iter = 100;  ///< at most this many EM iterations
  double tol =
      1e-2;  ///< stop when the weighted log-likelihood improves by less than this (absolute); -inf never stops early
  bool update_startprob = true, update_transmat = true, update_means = true, update_covars = true;
  Algorithm algorithm = Algorithm::Scaled;
  Kernels kernels = Kernels::Auto;  ///< which implementation runs the E-step (hmm/kernels.hpp)
  /// Called after each iteration with (iteration, log-likelihood); return false to stop. May be empty.
  std::function<bool(int, double)> progress;
};

/// Training report (a non-converged run is reported here, it does not throw).
struct TrainResult {
  std::vector<double> history;  ///< weighted log-likelihood of the parameters entering each iteration
  int n_iter = 0;               ///< iterations run (M-steps applied)
  bool converged = false;       ///< stopped by `tol` rather than by n_iter
};

/// Sufficient statistics of one E-step (weighted sums over sequences).
struct Statistics {
  Vector start;                     ///< sum_n w_n gamma_0 (K)
  Matrix trans;                     ///< sum_n w_n sum_t xi_t (K x K)
  Vector occupancy;                 ///< sum_n w_n sum_t gamma_t (K)
  MatrixR first;                    ///< sum_n w_n sum_t gamma_t(k) x_t (K x D)
  MatrixR second_diag;              ///< sum_n w_n sum_t gamma_t(k) x_t^2 (K x D), diagonal models
  std::vector<Matrix> second_full;  ///< sum_n w_n sum_t gamma_t(k) x_t x_t' (K of D x D), full models
  void reset(const GaussianHMM& model);
};

/// Scratch for training; reused across calls. Training changes the model every iteration, so the E-steps
/// (e_step, e_step_each, baum_welch, init_segmental) re-prepare `prepared` from the model they are given at every
/// call: it is theirs, not an input.
struct TrainWorkspace {
  PreparedModel prepared;  ///< the model of the current E-step, prepared by it
  Workspace fb;
  DensityReuse viterbi_reuse;  ///< the densities kept between init_segmental's Viterbi passes
  Statistics stats;
  MatrixR weighted;  ///< scratch (T x D)
  /// per-state sums of gamma_t(k) v_t with the frame features v_t = [x_t, x_t^2] (diagonal) or
  /// [x_t, upper triangle of x_t x_t'] (full), accumulated over each frame's window only (K x L)
  MatrixR moments;
  Vector frame;  ///< scratch v_t (L)
  /// buffers of the lockstep E-step (four sequences per pass, lane-interleaved; cpp/src/hmm/simd/kernels.hpp)
  struct Lockstep {
    std::vector<double> v, b, alpha, inv_c, beta, acc, rep;
    std::vector<Index> hull, order, reach, span;
    std::vector<Index> present;      ///< the models of one group's lanes (baum_welch_many)
    std::uint64_t fit_id = 0;        ///< non-zero inside baum_welch: the sequences are fixed, v may be reused
    std::uint64_t features_for = 0;  ///< the fit_id v was built for
  } lockstep;
  Index log_domain_reruns = 0;  ///< sequences the last e_step re-ran in the log domain (failed lockstep checks)
};

/// Checks sequences for training/scoring: non-empty, D columns, finite, long enough for the topology, and
/// weights (empty = all ones, else one finite non-negative weight per sequence, not all zero).
void check_training_data(const GaussianHMM& model, const SeqList& sequences, const std::vector<double>& weights);

/// Accumulation of the state occupancies and moments into ws.stats, frame by frame (used by e_step and
/// by the hard-alignment estimate of the initialisation): begin_moments, then add_frame_moments for each
/// frame, then end_moments adds the moments into ws.stats.first / second_diag / second_full.
/// Statistics::reset must have been called first; allocation-free after the first call.
void begin_moments(const GaussianHMM& model, TrainWorkspace& ws);
/// Frame x (D values) with state posteriors g[k] for k in [lo, hi) (zero elsewhere), sequence weight w.
void add_frame_moments(const GaussianHMM& model, TrainWorkspace& ws, const double* x, Index lo, Index hi,
                       const double* g, double w, Kernels kernels = Kernels::Auto);
/// Frame x (D values) assigned to one state with weight w.
void add_frame_moments(const GaussianHMM& model, TrainWorkspace& ws, const double* x, Index state, double w,
                       Kernels kernels = Kernels::Auto);
void end_moments(const GaussianHMM& model, TrainWorkspace& ws);

/// One E-step: accumulates statistics into ws.stats; returns the weighted total log-likelihood.
/// Kernels::Reference: reference::e_step. With Auto or Avx2 kernels, the scaled algorithm on a banded topology
/// (left-to-right with skips) and an AVX2 CPU, the sequences run
/// four at a time through a lockstep pass (one sequence per vector lane), whose exactness is checked per
/// sequence; a sequence that fails the check (one the model explains so badly that the scaled pass would drop a
/// path that matters) is re-run in the log domain. Otherwise each sequence runs through forward_backward.
double e_step(const GaussianHMM& model, TrainWorkspace& ws, const SeqList& sequences,
              const std::vector<double>& weights, Algorithm algorithm, Kernels kernels = Kernels::Auto);

/// The E-step of every sequence on its own (weight 1): stats[n] (resized to at least N) and loglik[n] (N) get
/// sequence n's statistics and log-likelihood. The reference-point-weighted EM's candidates, four per lockstep
/// pass where the lockstep pass applies (as e_step, with the same checks and log-domain re-runs).
void e_step_each(const GaussianHMM& model, TrainWorkspace& ws, const SeqList& sequences, Algorithm algorithm,
                 std::vector<Statistics>& stats, std::vector<double>& loglik, Kernels kernels = Kernels::Auto);

/// One M-step from ws.stats (updates the parameters selected in settings). States that received no
/// occupancy keep their parameters; rows of the transition matrix with no counts keep their values; the
/// variance floor model.var_floor is applied as the constrained maximiser (diagonal: max(var, floor); full:
/// eigenvalues of F^{-1/2} Sigma F^{-1/2} clipped at 1), so EM stays monotone.
void m_step(GaussianHMM& model, const Statistics& stats, const TrainSettings& settings);

/// Baum-Welch from the model's current parameters. `weights` may be empty (all ones).
TrainResult baum_welch(GaussianHMM& model, const SeqList& sequences, const std::vector<double>& weights,
                       const TrainSettings& settings, TrainWorkspace& ws);

/// Baum-Welch for several models at once, model m from its current parameters on sequences[m] (weights all
/// one), e.g. the models of a classifier, one per label. Where the models share K, D, the covariance type and
/// the band and all take the lockstep E-step, the sequences of every model fill the lockstep passes together
/// (one model with 6 sequences alone leaves 2 of 8 lanes idle); otherwise, or with a progress callback, each
/// model trains on its own. Each model stops at its own tolerance; the results equal baum_welch's model by
/// model to rounding (baum_welch is this loop with one model). `workspaces`: one per model (distinct). `lanes`: the
/// buffers of the shared lockstep passes, for a caller that keeps them between calls (null: workspaces[0]'s).
std::vector<TrainResult> baum_welch_many(const std::vector<GaussianHMM*>& models, const std::vector<SeqList>& sequences,
                                         const TrainSettings& settings, const std::vector<TrainWorkspace*>& workspaces,
                                         TrainWorkspace::Lockstep* lanes = nullptr);

/// Weighted global variance of the data per dimension (D), the reference for relative variance floors.
Vector global_variance(const SeqList& sequences, const std::vector<double>& weights);

/// Apply a covariance floor F = diag(floor) to a covariance as the constrained ML solution.
void floor_covariance(Matrix& cov, const Vector& floor);

}  // namespace hmmotion::hmm
