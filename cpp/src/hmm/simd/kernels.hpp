// Raw-array kernels of the banded E-step (emissions of a range of states, posterior-weighted moments) and of
// the banded log-domain forward pass, in
// an AVX2+FMA build chosen at run time (cpp/src/hmm/kernels_avx2.cpp, compiled for AVX2 by target
// attributes only, no Eigen types: the pattern of core/fast_exp.cpp, so the Eigen alignment ABI shared
// with Pinocchio's wheel is unaffected). Rows are padded with zeros to a stride `ld`, a multiple of 4.
#pragma once

#include <cstdint>
#include <cstring>

#include "hmmotion/core/types.hpp"

namespace hmmotion::hmm::kernels {

/// Row stride padded to a multiple of 4 doubles.
constexpr Index padded(Index n) { return (n + 3) / 4 * 4; }

/// Whether sequences with these frame counts (the longest, and all of them) fill the four lanes of a lockstep
/// pass well enough: its buffers (four lanes of the longest) stay within twice the per-frame cost of their
/// frames, so memory stays linear in the frames; otherwise each sequence takes its own pass (one long sequence
/// alone would run as four copies). Short work (longest x K <= 2^18: 16 MiB of buffers) always qualifies.
constexpr bool lanes_pay(Index longest, Index total, Index n_states) {
  return longest * n_states <= (Index(1) << 18) || 4 * longest <= 2 * total;
}

/// Exact frexp for positive normal numbers: returns the mantissa in [0.5, 1) and sets e (v = mantissa 2^e). The
/// scaled passes keep prod_t c_t as mantissa * 2^exponent with it (no log per frame; c_t > 1e-290 stays normal).
inline double split_exponent(double v, int& e) {
  std::uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  e = static_cast<int>((bits >> 52) & 0x7ff) - 1022;
  bits = (bits & ~(std::uint64_t(0x7ff) << 52)) | (std::uint64_t(1022) << 52);
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

/// out[i] = ln[i] - |z|^2 / 2 with z_q = sum_{p <= q} (x_p - mu(i, p)) U_i(p, q), one state per vector, U_i stored as
/// d rows of stride ld at u + i d ld (EmissionCache::whiten; zero below the diagonal and in the padding), x and the
/// rows of mu (EmissionCache::mean) zero-padded to ld. Needs ld <= 16. (The particle controller's per-particle
/// densities; the forward-backward passes use the kernels below.)
void full_emissions_avx2(const double* x, const double* mu, const double* u, const double* ln, Index d, Index ld,
                         Index k0, Index k1, double* out);

/// Gaussian log-densities out[i] = log N(x; mu_i, Sigma_i) of one frame x (d values), vectorised over states (4 per
/// vector), from state-major ("transposed") parameter layouts
/// of stride kp (a multiple of 4, at least K + 3, zero-padded): mu_t[j kp + i] = mu(i, j), and for diagonal
/// models hp_t[j kp + i] = 0.5 / sigma_i(j)^2, for full models u_t[r kp + i] = U_i(p, q) for the r-th pair
/// p <= q in the order q = 0..d-1, p = 0..q. Writes out[i] for i in [k0, k1) only. Full: needs d <= 16.
void diag_emissions_states_avx2(const double* x, Index d, const double* mu_t, const double* hp_t, const double* ln,
                                Index kp, Index k0, Index k1, double* out);
void full_emissions_states_avx2(const double* x, Index d, const double* mu_t, const double* u_t, const double* ln,
                                Index kp, Index k0, Index k1, double* out);

/// log p(x) by the log-domain forward pass over a banded transition matrix (seed 000 eq. A.1-A.2 in logs),
/// vectorised over states: la_t(j) = lb_t(j) + log sum_o exp(la_{t-1}(j - o) + log a(j - o, j)) for the
/// diagonals o = w - blo, w < width, then log sum_j exp(la_T(j) + log e(j)). Nothing is scaled, so nothing
/// underflows whatever the range of the alphas within a frame (a sequence scored under another shape's model
/// spans thousands of nats). lb: T rows of K log densities (stride ldb); log_pi, log_end: (K); log_band:
/// width rows of stride kp (kp >= K, a multiple of 4) with log a(j - o, j) and -inf outside the matrix and for
/// j >= K; work: 2 (kp + 2 mg) doubles with mg = max(blo, width - 1 - blo) rounded up to 4. Returns -inf when no
/// path can emit x.
double banded_log_forward_avx2(const double* lb, Index ldb, Index T, Index K, const double* log_pi,
                               const double* log_end, const double* log_band, Index width, Index blo, Index kp,
                               double* work);
/// Doubles of `work` banded_log_forward_avx2 (and its baseline twin in forward_backward.cpp) needs.
inline Index banded_log_forward_work(Index width, Index blo, Index kp) {
  const Index mg = padded(blo > width - 1 - blo ? blo : width - 1 - blo);
  return 2 * (kp + 2 * mg);
}

/// The scaled forward-backward pass over a banded transition matrix (the windowed pass of forward_backward.cpp,
/// vectorised over whole rows of states): raw pointers to the workspace's padded buffers. Rows of alpha, b and
/// beta have stride `row` = kp + 2 mg, state j at offset mg + j (the margins are kept zero: diagonals read
/// across them); kp = K rounded up to 4; mg = max(blo, width - 1 - blo) rounded up to 4.
struct BandedPass {
  Index T = 0, K = 0, kp = 0, mg = 0, row = 0, width = 0, blo = 0;
  // emissions: frames x (T x d, stride xs) under the state-major parameters of diag/full_emissions_states_avx2
  const double* x = nullptr;
  Index xs = 0, d = 0;
  bool full = false;
  const double *mu_t = nullptr, *cov_t = nullptr, *log_norm_t = nullptr;
  Index ekp = 0;                                           ///< stride of the state-major emission parameters
  const double *pi = nullptr, *end = nullptr;              ///< (kp), zero-padded
  const double *band_in = nullptr, *band_out = nullptr;    ///< (width x kp), zero-padded, as Workspace::band_in/out
  double *alpha = nullptr, *b = nullptr, *beta = nullptr;  ///< (T x row)
  double* scale = nullptr;                                 ///< c_t (T)
  Index *win_lo = nullptr, *win_hi = nullptr;              ///< non-zero hull of alpha_t (T)
  double* gamma = nullptr;                                 ///< (T x K), stride K
  double* acc = nullptr;                                   ///< (width x kp) transition posterior sums
  double* lb = nullptr;                                    ///< scratch (kp + 4)
  double loglik = 0.0, c_end = 1.0;
  /// set by the forward: whether some state with predecessor mass had its scaled emission underflow to 0 (a
  /// dropped emission), and prod_{s < t0} c_s = drop_mantissa 2^drop_exponent at the first such frame t0
  /// (the bound of forward_backward.cpp, dropped_mass_negligible)
  bool dropped = false;
  double drop_mantissa = 1.0;
  long drop_exponent = 0;
  double log_c = 0.0;  ///< log prod_t c_t
};
/// Forward: alpha, b (= exp(log b - frame max over all states), zero where alpha's predecessor mass is zero),
/// scale, windows, loglik, dropped; false when a scaling factor underflows (the caller then uses the log domain).
bool banded_forward_avx2(BandedPass& p);
/// Backward after a successful forward: beta, b overwritten with w_t = b_t beta_t / c_t, gamma, acc; false
/// when beta overflows.
bool banded_backward_avx2(BandedPass& p);

/// Viterbi recursion (Rabiner (1989) eqs. 32-33 in logs) for a left-to-right band of width 2 (a(i, j) = 0 unless j is i
/// or i + 1) and K <= 64, vectorised over states: delta_t(j) = max(delta_{t-1}(j - 1) + log a(j - 1, j),
/// delta_{t-1}(j) + log a(j, j)) + lb_t(j), psi_t(j) the argmax, ties to the smaller i, -1 where both are -inf
/// (as the scalar loop). lb: T rows of K (stride ldb); delta0: delta_0 (K); log_band: as for
/// banded_log_forward_avx2; psi: rows 1..T-1 written (stride psi_ld); last: delta_{T-1} (K).
void viterbi_ltr2_avx2(const double* lb, Index ldb, Index T, Index K, const double* delta0, const double* log_band,
                       Index kp, int* psi, Index psi_ld, double* last);

/// lb4 (T rows of K x 4, as below): the log densities of diag/full_emissions_states_avx2, bit for bit (full needs
/// d <= 16), from the four sequences' frames interleaved, x4[4 (t d + p) + l], and the parameters replicated in four
/// lanes, par4 (32-byte aligned): per state, 4-lane rows of mu (d), then 0.5 / sigma^2 (d, diagonal) or the pairs
/// U(p, q), p <= q, in the order q = 0..d-1, p = 0..q (full), then log_norm. Only the states [range[2 t],
/// range[2 t + 1]) of frame t are computed; the others are set to 0. With `states` (K flags), only the flagged
/// states are computed and the others left as they are.
void emissions_lanes_avx2(const double* x4, Index T, Index d, Index K, bool full, const double* par4,
                          const Index* range, double* lb4, const char* states = nullptr);
/// Four sequences in lockstep, sequence l in lane l of every vector (cpp/src/hmm/batch.cpp): lb4 holds their log
/// densities interleaved, lb4[4 (t K + j) + l] = log b_t(j) of sequence l (rows past a sequence's length are read
/// and ignored; zero them), T[l] >= 1 their lengths; log_pi, log_end (K); log_band as for banded_log_forward_avx2
/// with width 2 and blo 0 (left-to-right without skips). work: 8 K doubles, 32-byte aligned.
/// log_forward: out[l] = log p(x_l), bit for bit banded_log_forward_avx2 on sequence l alone (the same operations
/// in the same order per lane).
void log_forward_ltr2_lanes_avx2(const double* lb4, const Index* T, Index K, const double* log_pi,
                                 const double* log_end, const double* log_band, Index kp, double* work, double* out);
/// The same log p(x_l) to rounding (not bit for bit) by the forward recursion in probabilities with one binary
/// exponent per state and lane (alpha = m 2^E, m in [1, 2)): nothing underflows, whatever the range of the alphas,
/// and no exp/log chain per state (one exp per emission). pi, end (K): startprob and topology end; a_stay[j] =
/// a(j, j), a_move[j] = a(j - 1, j) (a_move[0] unused), every one 0 or >= 1e-300, as pi (the caller checks);
/// work: 16 K doubles, 32-byte aligned; split: 8 tmax K doubles (scratch). Returns false (out unusable) unless
/// every lb4 entry read is finite with |lb| < 7e5 (the range where e^lb = m 2^E splits exactly).
bool scaled_forward_ltr2_lanes_avx2(const double* lb4, const Index* T, Index K, const double* pi, const double* end,
                                    const double* a_stay, const double* a_move, double* work, double* split,
                                    double* out);
/// viterbi: the recursion of viterbi_ltr2_avx2 (same maxima, same ties); moves: rows 1..max T - 1 of K bytes, bit l
/// of moves[t K + j] set when lane l's best predecessor of state j at frame t is j - 1 (else j); last4 (K x 4,
/// interleaved): delta at each lane's last frame. work: 4 K doubles, 32-byte aligned.
void viterbi_ltr2_lanes_avx2(const double* lb4, const Index* T, Index K, const double* log_pi, const double* log_band,
                             Index kp, double* work, unsigned char* moves, double* last4);

/// For k in [lo, hi) with w g[k] != 0: occ[k] += w g[k], m(k, :) += w g[k] v (rows of stride ld, v padded).
void moments_avx2(const double* v, Index ld, Index lo, Index hi, const double* g, double w, double* occ, double* m);

// ---- the lockstep E-step: up to four sequences at once, one per AVX2 lane (cpp/src/hmm/lockstep_avx2.cpp) ----
// The recursions over frames are latency-bound when vectorised over states (each frame waits for the previous
// frame's normalisation); with one sequence per lane and the states looped as scalars, the four sequences'
// recursions run side by side and a frame's work is vertical (no horizontal sums, one division for four frames).
// Buffers are lane-interleaved: element (t, j) of lane l at ((t * n + j) * 4 + l) for a row length n.

/// Lane offset of element (t, j) in a lane-interleaved T x n buffer.
constexpr Index lane_at(Index t, Index j, Index n) { return (t * n + j) * 4; }

/// The scaled forward-backward pass of up to four sequences in lockstep over a banded transition matrix
/// (a(i, j) = 0 unless -blo <= j - i <= width - 1 - blo). Rabiner (1989) eqs. 19-25 with the scaling of Rabiner (1989)
/// Rabiner (1989) eq. 91: per lane, alpha_t = (alpha_{t-1} A) .* b_t / c_t with b_t = exp(log b_t - m_t), m_t the
/// frame's maximum over the states reachable at t (the band's hull from the start states), beta by the same c_t.
/// Exactness is checked per lane rather than assumed: in exact arithmetic sum_j alpha_t(j) beta_t(j) = 1 at every
/// frame, and a path whose mass the scaled pass drops (an alpha or a b below the double range, i.e. a within-frame
/// dynamic range beyond 1e308: sequences the model explains extremely badly) breaks that identity at the frames before
/// the drop, or leaves a b_t(j) = 0 whose beta_t(j) / c_t is big enough for the dropped mass to matter. A lane fails
/// (ok[l] = false: the caller re-runs that sequence in the log domain) when |sum alpha beta - 1| > 1e-8 at some frame,
/// on such a b, when a c_t leaves [1e-290, max], or when beta overflows. One lane's model (EmissionCache and Workspace
/// arrays; every lane's model has the same K, D, covariance type and band).
struct LockstepParams {
  const double *mean = nullptr, *half_precision = nullptr, *whiten = nullptr, *log_norm = nullptr;
  const double *pi = nullptr, *end = nullptr;            ///< (K)
  const double *band_in = nullptr, *band_out = nullptr;  ///< (width x K), Workspace::band_in / band_out
};
struct LockstepPass {
  Index K = 0, D = 0, T = 0;    ///< states, dims, frames of the longest lane
  Index F = 0;                  ///< features per frame in `v` (the first D are x_t), a multiple of 4
  Index len[4] = {0, 0, 0, 0};  ///< lane lengths (0: unused lane)
  bool full = false;
  Index ld = 0;              ///< row stride of the emission parameters (EmissionCache::ld)
  LockstepParams params[4];  ///< each lane's model
  Index width = 0, blo = 0;
  Index start_lo = 0, start_hi = 0;  ///< hull of the states with pi > 0 in any lane's model
  const double* v = nullptr;         ///< T x F lanes: frame features (lockstep_features)
  double* b = nullptr;               ///< T x K lanes: scratch (scaled emissions)
  double* alpha = nullptr;           ///< T x K lanes: alpha_t, then gamma_t (unweighted; zero past a lane's end)
  double* inv_c = nullptr;           ///< T lanes: 1 / c_t
  double* beta = nullptr;            ///< 2 x K lanes: scratch
  double* acc = nullptr;             ///< width x K lanes: sum_t alpha_t(i) b_{t+1}(i + o) beta_{t+1}(i + o) / c_{t+1}
  Index* hull = nullptr;             ///< 2 T: the reachable states [hull[2t], hull[2t + 1]) of frame t
  double* rep = nullptr;             ///< lockstep_rep_size doubles: scratch (the parameters replicated per lane)
  Index* reach = nullptr;            ///< 3 K + 2: scratch (which states can still reach an end state)
  Index* span = nullptr;             ///< 2 K: alpha_t(j) (so gamma_t(j)) is zero in every lane outside the frames
                                     ///< [span[j], span[K + j]) (set by the forward pass)
  double loglik[4] = {0, 0, 0, 0};
  bool ok[4] = {false, false, false, false};
};
/// Doubles of LockstepPass::rep.
inline Index lockstep_rep_size(Index K, Index D, bool full, Index width) {
  return 4 * K * (D + (full ? D * (D + 1) / 2 : D) + 1) + 8 * width * K + 8 * K;
}
/// Forward and backward passes of p (AVX2+FMA): alpha ends up holding gamma_t = alpha^_t .* beta_t (not
/// renormalised: its sum is checked to be 1 within 1e-8). Returns true when every used lane is ok.
bool lockstep_pass_avx2(LockstepPass& p);
/// occ[j] += sum_{t, l} w_l g_t(j), m(j, f) += sum_{t, l} w_l g_t(j) v_t(f) for f < n_out, for the
/// lane-interleaved gamma g (T x K) and features v (T x F, F a multiple of 4, zero-padded); m has rows of stride
/// ldm. Lanes with w_l = 0 are skipped whatever they hold (NaN included). The sums over t run over
/// [span[j], span[K + j]) (LockstepPass::span: g_t(j) is zero outside).
void lockstep_moments_avx2(const double* g, const double* v, Index T, Index K, Index F, const Index* span,
                           const double w[4], double* occ, double* m, Index ldm, Index n_out);

}  // namespace hmmotion::hmm::kernels
