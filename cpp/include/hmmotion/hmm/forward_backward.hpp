// Forward-backward for a Gaussian HMM (Rabiner (1989) eqs. 18-27, 37; seed 000 eqs. A.9, A.13): the fast paths.
// The plain version every path here is tested against is hmm/reference.hpp.
//
// Two implementations that agree to rounding: a scaled one (each alpha_t normalised by c_t, emissions
// scaled by their per-frame maximum) that is fast, and a log-domain one. The scaled pass falls back to the
// log domain by itself for a sequence whose scaled probabilities underflow, so callers always get a
// finite answer for any sequence the model can emit, at any length (tested at 10^5 frames).
// On banded topologies (left-to-right with skips) forward_log_likelihood always runs a banded log-domain
// forward vectorised over states (no scaling, so no underflow and no second pass: sequences far from the
// model are the common case when a classifier scores under every label's model), and forward_backward's
// scaled pass runs vectorised over whole rows of states where the CPU has AVX2 (the scalar windowed pass
// otherwise; the two agree to rounding, tested). A banded scaled pass whose emissions underflowed to zero
// (sequences the model explains extremely badly) bounds the mass it may have dropped, measures it against the
// exact log-likelihood when the bound does not settle it, and falls back to the log domain when it matters
// (docs/notes/hmm.md, "Dropped emissions").
#pragma once

#include <vector>

#include "hmmotion/core/types.hpp"
#include "hmmotion/hmm/emission.hpp"
#include "hmmotion/hmm/model.hpp"

namespace hmmotion::hmm {

enum class Algorithm { Scaled, Log };

/// Scratch memory for forward-backward and Viterbi. Reused across calls: after the first call with the
/// longest sequence, further calls allocate nothing. Not shared between threads.
struct Workspace {
  EmissionCache emission;
  MatrixR log_b;       ///< log emission densities (T x K)
  MatrixR b;           ///< exp(log_b - row max) (T x K)
  Vector b_max;        ///< row maxima of log_b (T)
  MatrixR alpha;       ///< scaled or log forward variables (T x K)
  MatrixR beta;        ///< scaled or log backward variables (T x K)
  Vector scale;        ///< scaling factors c_t (T)
  double c_end = 1.0;  ///< sum_i alpha_T(i) e(i), the end-state factor of the last scaled pass
  MatrixR gamma;       ///< state posteriors gamma_t(k) (T x K)
  Matrix xi_sum;       ///< transition posteriors summed over t (K x K)
  RowVector tmp;       ///< scratch (K)
  // transitions with a_ij > 0 as edge lists, grouped by destination (in_*) and by source (out_*)
  std::vector<Index> in_offsets, in_from, out_offsets, out_to;
  std::vector<double> in_p, in_logp, out_p, out_logp;
  Vector log_startprob, log_end;  ///< (K)
  bool dense = true;              ///< use dense products (mask density above one quarter)
  // banded transitions (a_ij = 0 unless -band_lo <= j - i <= band_hi), e.g. left-to-right with skips: the
  // scaled passes then run as contiguous, vectorisable loops over diagonals instead of edge lists
  bool banded = false;
  bool lockstep_band = false;  ///< band_in / band_out filled (banded, or any matrix with K <= 64, as a wide band)
  Index band_lo = 0, band_hi = 0;
  MatrixR band_in;   ///< band_in(w, j) = a(j - o, j), o = w - band_lo ((band_lo + band_hi + 1) x K)
  MatrixR band_out;  ///< band_out(w, i) = a(i, i + o) ((band_lo + band_hi + 1) x K)
  MatrixR band_acc;  ///< scratch for transition posteriors ((band_lo + band_hi + 1) x K)
  // the vectorised banded scaled pass (AVX2): rows of whole padded state vectors (kernels.hpp, BandedPass)
  Index v_kp = 0, v_mg = 0, v_row = 0;   ///< K rounded up to 4, margin, row stride (v_kp + 2 v_mg)
  MatrixR v_band_in, v_band_out, v_acc;  ///< band_in, band_out padded to v_kp columns; scratch ((width) x v_kp)
  Vector v_pi, v_end, v_lb;              ///< startprob, topology.end padded (v_kp); emission scratch (v_kp + 4)
  MatrixR v_alpha, v_b, v_beta;          ///< (T x v_row)
  MatrixR log_band;  ///< log band_in padded with -inf to a multiple of 4 columns, for the banded log-domain forward
  Vector log_work;   ///< two padded rows of log alphas for the banded log-domain forward
  // windows of the banded scaled pass: alpha_t and gamma_t are exactly zero outside the states
  // [win_lo(t), win_hi(t)) (states whose scaled emission underflows against the frame's best state drop
  // out, and a banded model can only move a band's width per frame), so emissions, exps, recursions and
  // the statistics of e_step run over these windows only (beta_t is computed inside them only). After a pass that fell
  // back to the log domain, or on a non-banded topology, every window is the whole range [0, K).
  VectorI win_lo, win_hi;            ///< (T)
  Index start_lo = 0, start_hi = 0;  ///< hull of the states with startprob > 0
  Matrix log_transmat;               ///< log a_ij (K x K)
  // Viterbi
  Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> psi;  ///< back pointers (T x K)
  /// scratch of the lockstep batch kernels (batch.hpp: four sequences per AVX2 vector); grows to the longest group
  /// seen, then allocates nothing
  struct Lanes {
    std::vector<double> lb4;             ///< 4 T K interleaved log densities
    std::vector<double> x4;              ///< 4 T D interleaved frames
    std::vector<Index> range;            ///< per frame, the union of the lanes' live states [lo, hi) (2 T)
    std::vector<double> par4_raw;        ///< emission parameters replicated in four lanes
    double* par4 = nullptr;              ///< par4_raw from its first 32-byte boundary
    std::vector<double> work_raw;        ///< kernel work (16 K doubles) + 4 for the 32-byte alignment
    std::vector<double> split;           ///< 8 T K: the lockstep forward's split emissions
    std::vector<double> a_stay, a_move;  ///< a(j, j), a(j - 1, j) (K)
    std::vector<unsigned char> moves;    ///< T K
  } lanes;

  /// Read the model (transitions, covariance factors) and size for sequences up to `max_len` frames. Call
  /// again whenever the model's parameters change; the passes below assume a prepared workspace.
  void prepare(const GaussianHMM& model, Index max_len = 0);
  /// Grow the per-frame buffers to at least T frames (no-op, no allocation, when already large enough).
  void reserve(Index T, Index n_states);
  /// Throws InvalidArgument("workspace") unless prepared for a model with this many states and dims.
  void check_prepared(const GaussianHMM& model) const;
};

/// Set every window of the first T frames to the whole range [0, K).
void full_windows(Workspace& ws, Index T, Index n_states);

/// Result of one forward-backward pass over one sequence; gamma and xi stay in the workspace.
struct PassResult {
  double log_likelihood = 0.0;   ///< log p(x | model); -inf if the model cannot emit x
  bool used_log_domain = false;  ///< the scaled pass underflowed and the log-domain pass was used
};

/// log p(x | model) by the forward pass only (x: T x D). `ws` must be prepared for `model`. `kernels` selects
/// the implementation (hmm/kernels.hpp; Reference: reference::log_likelihood).
double forward_log_likelihood(const GaussianHMM& model, Workspace& ws, const Eigen::Ref<const MatrixR>& x,
                              Algorithm algorithm = Algorithm::Scaled, Kernels kernels = Kernels::Auto);

/// Full pass: log-likelihood, ws.gamma (top T rows, T x K) and ws.xi_sum (K x K) (Rabiner (1989) eqs. 27 and
/// 37; seed 000 eqs. A.9, A.13). Reference kernels: reference::forward_backward, copied into ws.
PassResult forward_backward(const GaussianHMM& model, Workspace& ws, const Eigen::Ref<const MatrixR>& x,
                            Algorithm algorithm = Algorithm::Scaled, Kernels kernels = Kernels::Auto);

/// Forward pass on precomputed log emissions (top T rows of ws.log_b), for callers that build their own.
double forward_from_log_b(const GaussianHMM& model, Workspace& ws, Index T, Algorithm algorithm);

/// Throws InvalidArgument(arg) unless x is T x D with finite entries and T >= the topology's min_length().
void check_sequence(const GaussianHMM& model, const Eigen::Ref<const MatrixR>& x, const char* arg);
/// check_sequence with the topology's min_length() given (callers checking many sequences compute it once: it is a
/// breadth-first search); values = false checks the shape alone (a sequence whose values another model's check
/// has passed).
void check_sequence(const GaussianHMM& model, const Eigen::Ref<const MatrixR>& x, const char* arg, Index min_len,
                    bool values = true);

}  // namespace hmmotion::hmm
