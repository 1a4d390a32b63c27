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

#include <cstdint>
#include <vector>

#include "hmmotion/core/error.hpp"
#include "hmmotion/core/types.hpp"
#include "hmmotion/hmm/emission.hpp"
#include "hmmotion/hmm/model.hpp"

namespace hmmotion::hmm {

enum class Algorithm { Scaled, Log };

/// Thrown when a PreparedModel is used with a model whose parameter version differs from the one it was prepared
/// for (another model, or this model after a change): re-prepare it. An InvalidArgument naming "prepared".
class StaleModel : public InvalidArgument {
 public:
  StaleModel();
};

/// Everything the fast paths derive from a model's parameter values (docs/architecture.md, "Model / PreparedModel /
/// Workspace"): the emission factors, the transitions as edge lists, bands and their logs, the padded AVX2
/// layouts. Stamped with the model's version (GaussianHMM::version): every algorithm taking a PreparedModel throws
/// StaleModel unless `prepared.version() == model.version()`, so a PreparedModel cannot compute with stale values
/// (C++ callers writing a model's public fields must call model.touch(), model.hpp). Read-only once prepared: one
/// PreparedModel may be used by any number of threads at once, each with its own Workspace. The fields are the
/// internal layouts of the passes (read them, do not write them).
struct PreparedModel {
  PreparedModel() = default;
  /// prepare(model).
  explicit PreparedModel(const GaussianHMM& model) { prepare(model); }
  /// Derive everything from the model's current parameters and take its version (reuses this object's storage:
  /// no allocation when the sizes did not change). Throws NumericalError if a covariance is not positive definite.
  void prepare(const GaussianHMM& model);
  /// The model version this was prepared for (0: never prepared).
  std::uint64_t version() const { return version_; }
  /// Throws StaleModel unless prepared for `model`'s current version.
  void check(const GaussianHMM& model) const {
    if (version_ != model.version()) throw StaleModel();
  }

  Index n_states = 0, n_dims = 0;  ///< K, D
  EmissionCache emission;          ///< per-state emission factors
  // transitions with a_ij > 0 as edge lists, grouped by destination (in_*) and by source (out_*)
  std::vector<Index> in_offsets, in_from, out_offsets, out_to;
  std::vector<double> in_p, in_logp, out_p, out_logp;
  Vector log_startprob, log_end;  ///< (K)
  Matrix log_transmat;            ///< log a_ij (K x K)
  bool dense = true;              ///< use dense products (mask density above one quarter)
  // banded transitions (a_ij = 0 unless -band_lo <= j - i <= band_hi), e.g. left-to-right with skips: the
  // scaled passes then run as contiguous, vectorisable loops over diagonals instead of edge lists
  bool banded = false;
  bool lockstep_band = false;  ///< band_in / band_out filled (banded, or any matrix with K <= 64, as a wide band)
  Index band_lo = 0, band_hi = 0;
  MatrixR band_in;   ///< band_in(w, j) = a(j - o, j), o = w - band_lo ((band_lo + band_hi + 1) x K)
  MatrixR band_out;  ///< band_out(w, i) = a(i, i + o) ((band_lo + band_hi + 1) x K)
  MatrixR log_band;  ///< log band_in padded with -inf to a multiple of 4 columns, for the banded log-domain forward
  Index log_work_size = 0;  ///< doubles of Workspace::log_work the banded log-domain forward needs
  // the vectorised banded scaled pass (AVX2): rows of whole padded state vectors (kernels.hpp, BandedPass)
  Index v_kp = 0, v_mg = 0, v_row = 0;  ///< K rounded up to 4, margin, row stride (v_kp + 2 v_mg)
  MatrixR v_band_in, v_band_out;        ///< band_in, band_out padded to v_kp columns
  Vector v_pi, v_end;                   ///< startprob, topology.end padded (v_kp)
  Index start_lo = 0, start_hi = 0;     ///< hull of the states with startprob > 0

 private:
  std::uint64_t version_ = 0;
};

/// Scratch memory for forward-backward and Viterbi, sized from K, D, T (and the band of the PreparedModel in use):
/// no parameter values, so one Workspace serves any sequence of models (every pass grows it to what it needs).
/// Reused across calls: after the first call with the longest sequence, further calls with the same model shape
/// allocate nothing. Not shared between threads (one per thread; the PreparedModel may be shared).
struct Workspace {
  MatrixR log_b;                 ///< log emission densities (T x K)
  MatrixR b;                     ///< exp(log_b - row max) (T x K)
  Vector b_max;                  ///< row maxima of log_b (T)
  MatrixR alpha;                 ///< scaled or log forward variables (T x K)
  MatrixR beta;                  ///< scaled or log backward variables (T x K)
  Vector scale;                  ///< scaling factors c_t (T)
  double c_end = 1.0;            ///< sum_i alpha_T(i) e(i), the end-state factor of the last scaled pass
  MatrixR gamma;                 ///< state posteriors gamma_t(k) (T x K)
  Matrix xi_sum;                 ///< transition posteriors summed over t (K x K)
  RowVector tmp;                 ///< scratch (K)
  MatrixR band_acc;              ///< scratch for transition posteriors ((band_lo + band_hi + 1) x K)
  MatrixR v_acc;                 ///< the vectorised banded pass's transition posteriors (width x v_kp)
  Vector v_lb;                   ///< its emission scratch (v_kp + 4)
  MatrixR v_alpha, v_b, v_beta;  ///< its rows (T x v_row)
  Vector log_work;               ///< two padded rows of log alphas for the banded log-domain forward
  // windows of the banded scaled pass: alpha_t and gamma_t are exactly zero outside the states
  // [win_lo(t), win_hi(t)) (states whose scaled emission underflows against the frame's best state drop
  // out, and a banded model can only move a band's width per frame), so emissions, exps, recursions and
  // the statistics of e_step run over these windows only (beta_t is computed inside them only). After a pass that fell
  // back to the log domain, or on a non-banded topology, every window is the whole range [0, K).
  VectorI win_lo, win_hi;  ///< (T)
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

  /// Grow the buffers to at least T frames of `prepared`'s shape (no-op, no allocation, when already large
  /// enough). Every pass calls it; callers may call it ahead to allocate up front.
  void reserve(const PreparedModel& prepared, Index T);
};

/// Set every window of the first T frames to the whole range [0, K).
void full_windows(Workspace& ws, Index T, Index n_states);

/// Result of one forward-backward pass over one sequence; gamma and xi stay in the workspace.
struct PassResult {
  double log_likelihood = 0.0;   ///< log p(x | model); -inf if the model cannot emit x
  bool used_log_domain = false;  ///< the scaled pass underflowed and the log-domain pass was used
};

/// log p(x | model) by the forward pass only (x: T x D). `prepared` must be prepared for `model` (else StaleModel);
/// `ws` is any Workspace (grown as needed). `kernels` selects the implementation (hmm/kernels.hpp; Reference:
/// reference::log_likelihood).
double forward_log_likelihood(const GaussianHMM& model, const PreparedModel& prepared, Workspace& ws,
                              const Eigen::Ref<const MatrixR>& x, Algorithm algorithm = Algorithm::Scaled,
                              Kernels kernels = Kernels::Auto);

/// Full pass: log-likelihood, ws.gamma (top T rows, T x K) and ws.xi_sum (K x K) (Rabiner (1989) eqs. 27 and
/// 37; seed 000 eqs. A.9, A.13). Reference kernels: reference::forward_backward, copied into ws. Throws StaleModel
/// unless `prepared` is prepared for `model`.
PassResult forward_backward(const GaussianHMM& model, const PreparedModel& prepared, Workspace& ws,
                            const Eigen::Ref<const MatrixR>& x, Algorithm algorithm = Algorithm::Scaled,
                            Kernels kernels = Kernels::Auto);

/// Forward pass on precomputed log emissions (top T rows of ws.log_b, T x K), for callers that build their own.
/// Throws StaleModel unless `prepared` is prepared for `model`.
double forward_from_log_b(const GaussianHMM& model, const PreparedModel& prepared, Workspace& ws, Index T,
                          Algorithm algorithm);

/// Throws InvalidArgument(arg) unless x is T x D with finite entries and T >= the topology's min_length().
void check_sequence(const GaussianHMM& model, const Eigen::Ref<const MatrixR>& x, const char* arg);
/// check_sequence with the topology's min_length() given (callers checking many sequences compute it once: it is a
/// breadth-first search); values = false checks the shape alone (a sequence whose values another model's check
/// has passed).
void check_sequence(const GaussianHMM& model, const Eigen::Ref<const MatrixR>& x, const char* arg, Index min_len,
                    bool values = true);

}  // namespace hmmotion::hmm
