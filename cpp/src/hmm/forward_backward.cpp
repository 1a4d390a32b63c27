#include "hmmotion/hmm/forward_backward.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "hmmotion/core/check.hpp"
#include "hmmotion/core/error.hpp"
#include "hmmotion/core/fast_exp.hpp"
#include "hmmotion/core/limits.hpp"
#include "hmmotion/core/logsumexp.hpp"
#include "hmmotion/hmm/reference.hpp"
#include "simd/kernels.hpp"

namespace hmmotion::hmm {

namespace {
// (always inlined: Workspace::reserve runs before every pass, and out of line these were a call per buffer)
__attribute__((always_inline)) inline void ensure(MatrixR& m, Index rows, Index cols) {
  if (m.rows() < rows || m.cols() != cols) m.resize(std::max(rows, m.rows()), cols);
}
__attribute__((always_inline)) inline void ensure(Vector& v, Index n) {
  if (v.size() < n) v.resize(n);
}
// below this a scaling factor has lost precision: recompute in the log domain
constexpr double kTiny = 1e-290;
// exp of anything at or below this is taken as exactly 0 (fast_exp.hpp's rule: no subnormal probabilities)
constexpr double kExpFloor = -708.0;
constexpr double kLn2 = 0.69314718055994530942;

// What a banded scaled pass dropped: whether, at some frame, a state with predecessor mass had its scaled emission
// b_t(j) = exp(log b_t(j) - m_t) underflow to exactly 0 (log b_t(j) - m_t <= -708, m_t the frame's maximum over
// every state), and prod_{s < t0} c_s = mantissa 2^exponent at the first such frame t0; log_c = log prod_s c_s.
struct Drops {
  bool any = false;
  double mantissa = 1.0;
  long exponent = 0;
  double log_c = 0.0;
};

// The paths through dropped emissions carry at most T e^-708 / (c_end prod_{s >= t0} c_s) of the mass the scaled
// pass kept (docs/notes/hmm.md, "Dropped emissions": every emission is at most the frame's maximum, each c_s <= 1):
// true when that bound is below 1e-12, i.e. the pass is exact to rounding without a second look.
constexpr double kDropNats = 708.0 - 27.7;  // 1e-12 = e^-27.63
bool drops_negligible(const Drops& d, double c_end, Index T) {
  if (!d.any) return true;
  const double log_prefix = std::log(d.mantissa) + static_cast<double>(d.exponent) * kLn2;
  return log_prefix - d.log_c - std::log(c_end) + std::log(static_cast<double>(T)) < kDropNats;
}
}  // namespace

StaleModel::StaleModel()
    : InvalidArgument("prepared",
                      "prepared for another model or an older version of this one (the model changed since): call "
                      "prepared.prepare(model) again; C++ callers that write a GaussianHMM's fields must call "
                      "model.touch() afterwards") {}

void Workspace::reserve(const PreparedModel& pm, Index max_len) {
  const Index k = pm.n_states;
  max_len = std::max<Index>(max_len, 1);
  const Index v_row = pm.banded ? pm.v_row : 0;
  // T x K for the emissions, scaled emissions, alpha, beta, gamma and Viterbi back-pointers, and a few per frame
  if (log_b.rows() < max_len || log_b.cols() != k)
    check_allocation("X", static_cast<double>(max_len), 8.0 * (6.0 * static_cast<double>(k) + 6.0 + 3.0 * v_row),
                     "frames (sequence length) of the forward-backward workspace");
  ensure(log_b, max_len, k);
  ensure(b, max_len, k);
  ensure(alpha, max_len, k);
  ensure(beta, max_len, k);
  ensure(gamma, max_len, k);
  ensure(b_max, max_len);
  ensure(scale, max_len);
  if (xi_sum.rows() != k || xi_sum.cols() != k) xi_sum.resize(k, k);
  if (tmp.size() != k) tmp.resize(k);
  if (psi.rows() < max_len || psi.cols() != k) psi.resize(std::max(max_len, psi.rows()), k);
  if (pm.lockstep_band) {
    const Index width = pm.band_in.rows();
    if (band_acc.rows() != width || band_acc.cols() != k) band_acc.resize(width, k);
  }
  if (v_row > 0) {
    const Index width = pm.band_in.rows();
    if (v_acc.rows() != width || v_acc.cols() != pm.v_kp) v_acc.resize(width, pm.v_kp);
    if (v_lb.size() < pm.v_kp + 4) v_lb.resize(pm.v_kp + 4);
    if (v_alpha.rows() < max_len || v_alpha.cols() != v_row) {
      const Index rows = v_alpha.cols() == v_row ? std::max(max_len, v_alpha.rows()) : max_len;
      v_alpha.resize(rows, v_row);
      v_b.resize(rows, v_row);
      v_beta.resize(rows, v_row);
    }
  }
  if (log_work.size() < pm.log_work_size) log_work.resize(pm.log_work_size);
  if (win_lo.size() < max_len) {
    win_lo.resize(max_len);
    win_hi.resize(max_len);
  }
}

void full_windows(Workspace& ws, Index T, Index n_states) {
  ws.win_lo.head(T).setZero();
  ws.win_hi.head(T).setConstant(n_states);
}

void PreparedModel::prepare(const GaussianHMM& model) {
  version_ = 0;  // (until it is done: a prepare that throws leaves it stale)
  const Index k = model.n_states();
  emission.prepare(model);
  n_states = k;
  n_dims = model.n_dims();
  // edge lists of the non-zero transitions, their logs computed once (log a_ij on the edges only, the rest -inf:
  // a left-to-right model has 2K edges of K^2 entries)
  const Matrix& a = model.transmat;
  log_transmat.setConstant(k, k, kNegInf);
  in_offsets.assign(static_cast<size_t>(k) + 1, 0);
  out_offsets.assign(static_cast<size_t>(k) + 1, 0);
  in_from.clear();
  in_p.clear();
  in_logp.clear();
  // one column-major scan: the in-lists (by destination), the logs, the bandwidths of the non-zero transitions,
  // and the count of each source's edges (out_offsets[i + 1])
  band_lo = band_hi = 0;
  for (Index j = 0; j < k; ++j) {
    for (Index i = 0; i < k; ++i) {
      const double p = a(i, j);
      if (!(p > 0.0)) continue;
      const double lp = std::log(p);
      log_transmat(i, j) = lp;
      in_from.push_back(i);
      in_p.push_back(p);
      in_logp.push_back(lp);
      ++out_offsets[static_cast<size_t>(i) + 1];
      band_lo = std::max(band_lo, i - j);
      band_hi = std::max(band_hi, j - i);
    }
    in_offsets[static_cast<size_t>(j) + 1] = static_cast<Index>(in_from.size());
  }
  // the out-lists (by source, destinations ascending) from the in-lists: out_offsets[i] runs as row i's cursor,
  // then shifts back to the row starts
  const size_t n_edges = in_from.size();
  for (size_t i = 0; i < static_cast<size_t>(k); ++i) out_offsets[i + 1] += out_offsets[i];
  out_to.resize(n_edges);
  out_p.resize(n_edges);
  out_logp.resize(n_edges);
  for (Index j = 0; j < k; ++j)
    for (Index e = in_offsets[static_cast<size_t>(j)]; e < in_offsets[static_cast<size_t>(j) + 1]; ++e) {
      const size_t at = static_cast<size_t>(out_offsets[static_cast<size_t>(in_from[static_cast<size_t>(e)])]++);
      out_to[at] = j;
      out_p[at] = in_p[static_cast<size_t>(e)];
      out_logp[at] = in_logp[static_cast<size_t>(e)];
    }
  for (size_t i = static_cast<size_t>(k); i > 0; --i) out_offsets[i] = out_offsets[i - 1];
  out_offsets[0] = 0;
  dense = static_cast<Index>(n_edges) * 4 > k * k;
  const Index width = band_lo + band_hi + 1;
  banded = width * 2 <= k;  // narrow bands beat both edge lists and dense products
  if (banded) dense = false;
  // the lockstep E-step (baum_welch.cpp) takes any transition matrix as a band, up to width 2K - 1
  lockstep_band = banded || k <= 64;
  if (lockstep_band) {
    band_in.setZero(width, k);
    band_out.setZero(width, k);
    for (Index w = 0; w < width; ++w) {
      const Index o = w - band_lo;
      for (Index j = 0; j < k; ++j)
        if (j - o >= 0 && j - o < k) band_in(w, j) = a(j - o, j);
      for (Index i = 0; i < k; ++i)
        if (i + o >= 0 && i + o < k) band_out(w, i) = a(i, i + o);
    }
  }
  if (banded) {
    // log a(j - o, j) by diagonal for the banded log-domain forward, -inf outside the matrix and the padding
    const Index kp = kernels::padded(k);
    log_band.setConstant(width, kp, kNegInf);
    for (Index w = 0; w < width; ++w)
      for (Index j = 0; j < k; ++j)
        if (band_in(w, j) > 0.0) log_band(w, j) = log_transmat(j - (w - band_lo), j);
    log_work_size = kernels::banded_log_forward_work(width, band_lo, kp);
    // the vectorised scaled pass
    v_kp = kp;
    v_mg = kernels::padded(std::max(band_lo, band_hi));
    v_row = kp + 2 * v_mg;
    v_band_in.setZero(width, kp);
    v_band_in.leftCols(k) = band_in;
    v_band_out.setZero(width, kp);
    v_band_out.leftCols(k) = band_out;
    v_pi.setZero(kp);
    v_pi.head(k) = model.startprob;
    v_end.setZero(kp);
    v_end.head(k) = model.topology.end;
  } else {
    v_row = 0;
    log_work_size = 0;
  }
  start_lo = k;
  start_hi = 0;
  for (Index j = 0; j < k; ++j)
    if (model.startprob(j) > 0.0) {
      start_lo = std::min(start_lo, j);
      start_hi = j + 1;
    }
  log_startprob = model.startprob.array().log().matrix();
  log_end = model.topology.end.array().log().matrix();
  version_ = model.version();
}

void check_sequence(const GaussianHMM& model, const Eigen::Ref<const MatrixR>& x, const char* arg) {
  check_sequence(model, x, arg, model.topology.min_length());
}

void check_sequence(const GaussianHMM& model, const Eigen::Ref<const MatrixR>& x, const char* arg, Index min_len,
                    bool values) {
  HMMOTION_CHECK_ARG(x.cols() == model.n_dims(), arg, "expected ", model.n_dims(),
                     " columns (the model's dimension), got ", x.cols());
  HMMOTION_CHECK_ARG(x.rows() >= 1, arg, "expected at least one frame, got an empty sequence");
  HMMOTION_CHECK_ARG(x.rows() >= min_len, arg, "a sequence of ", x.rows(), " frames is shorter than the ", min_len,
                     " frames this topology needs to go from a start state to an end state");
  if (!values) return;
  check_finite(x, arg);
  // squares of larger values overflow in the Gaussian densities: refuse them here, with a remedy
  const double big = x.cwiseAbs().maxCoeff();
  HMMOTION_CHECK_ARG(big <= 1e150, arg, "values up to ", big,
                     " overflow the Gaussian densities (squares exceed the double range); rescale the data");
}

namespace {

// ---- scaled pass ---------------------------------------------------------------------------------
// Raw loops over row-major buffers: K is small (tens), where Eigen's per-row expression overhead dominates.
// returns false when a scaling factor underflows (the caller then uses the log domain); `drops` gets what the pass
// dropped (a state with predecessor mass, or a start state, whose scaled emission underflowed to 0: the rule of the
// banded passes, docs/notes/hmm.md "Dropped emissions"), which the caller checks with dense_pass_kept_the_mass. The
// check costs a compare per state only where an emission is exactly 0.
bool scaled_forward(const GaussianHMM& model, const PreparedModel& pm, Workspace& ws, Index T, double& loglik,
                    Drops& dropped) {
  Drops drops;  // (a local: written through the reference, it would be reloaded every frame)
  const Index k = model.n_states();
  const Index ld = ws.log_b.cols();  // == k
  // scaled emissions b_t = exp(log_b_t - max_k log_b_t), one vectorised exp over the block; may_drop: some b_t(j)
  // is exactly 0 (only then does the pass look for dropped emissions)
  double offset = 0.0;
  bool may_drop = false;
  for (Index t = 0; t < T; ++t) {
    const double* lb = ws.log_b.data() + t * ld;
    double m = lb[0], lo = lb[0];
    for (Index j = 1; j < k; ++j) {
      m = std::max(m, lb[j]);
      lo = std::min(lo, lb[j]);
    }
    ws.b_max(t) = m;
    offset += m;
    may_drop |= lo - m <= kExpFloor;  // the exp gives exactly 0 there (fast_exp.hpp)
    double* bt = ws.b.data() + t * ld;
    for (Index j = 0; j < k; ++j) bt[j] = lb[j] - m;
  }
  exp_inplace(ws.b.data(), T * ld);
  const Index* in_off = pm.in_offsets.data();
  const Index* in_from = pm.in_from.data();
  const double* in_p = pm.in_p.data();
  // alpha_0 = pi .* b_0, normalised (Rabiner (1989) eq. 19 with the scaling of eq. 91)
  double* a0 = ws.alpha.data();
  double c = 0.0;
  bool drop = false;
  for (Index j = 0; j < k; ++j) {
    const double bj = ws.b(0, j);
    if (bj == 0.0) drop |= model.startprob(j) > 0.0;
    a0[j] = model.startprob(j) * bj;
    c += a0[j];
  }
  if (!(c > kTiny)) return false;
  if (drop) drops = Drops{true, 1.0, 0};
  double inv = 1.0 / c;
  for (Index j = 0; j < k; ++j) a0[j] *= inv;
  ws.scale(0) = c;
  // sum_t log c_t without a log per frame: keep prod c_t as mantissa * 2^exponent (frexp is exact)
  int exponent = 0;
  double mantissa = std::frexp(c, &exponent);
  for (Index t = 1; t < T; ++t) {
    // alpha_t(j) = b_t(j) sum_i alpha_{t-1}(i) a_ij (Rabiner (1989) eq. 20)
    const double* ap = ws.alpha.data() + (t - 1) * ld;
    double* an = ws.alpha.data() + t * ld;
    const double* bt = ws.b.data() + t * ld;
    c = 0.0;
    if (pm.banded) {
      // one contiguous loop per diagonal o: an[j] += alpha_{t-1}(j - o) a(j - o, j)
      for (Index j = 0; j < k; ++j) an[j] = 0.0;
      const Index width = pm.band_in.rows();
      for (Index w = 0; w < width; ++w) {
        const Index o = w - pm.band_lo;
        const Index j0 = std::max<Index>(0, o), j1 = std::min<Index>(k, k + o);
        for (Index j = j0; j < j1; ++j) an[j] += ap[j - o] * pm.band_in(w, j);
      }
      for (Index j = 0; j < k; ++j) {
        if (bt[j] == 0.0) drop |= an[j] > 0.0;
        an[j] *= bt[j];
        c += an[j];
      }
    } else {
      for (Index j = 0; j < k; ++j) {
        double acc = 0.0;
        for (Index e = in_off[j]; e < in_off[j + 1]; ++e) acc += ap[in_from[e]] * in_p[e];
        acc *= bt[j];
        an[j] = acc;
        c += acc;
      }
      // a drop: a state whose scaled emission is 0 although its predecessors have mass; looked for (until the
      // first) in blocks with a zero emission only, the predecessor mass recomputed for the zero states only
      if (may_drop && !drop)
        for (Index j = 0; j < k; ++j) {
          if (bt[j] != 0.0) continue;
          double pre = 0.0;
          for (Index e = in_off[j]; e < in_off[j + 1]; ++e) pre += ap[in_from[e]] * in_p[e];
          drop |= pre > 0.0;
        }
    }
    if (!(c > kTiny) || !std::isfinite(c)) return false;
    // prod_{s < t} c_s at the first frame with a drop
    if (drop && !drops.any) drops = Drops{true, mantissa, static_cast<long>(exponent)};
    inv = 1.0 / c;
    for (Index j = 0; j < k; ++j) an[j] *= inv;
    ws.scale(t) = c;
    int e = 0;
    mantissa = std::frexp(mantissa * c, &e);
    exponent += e;
  }
  const double log_c = std::log(mantissa) + exponent * 0.69314718055994530942;
  // end constraint: p(x) = prod c_t * sum_i alpha_T(i) e(i)
  const double* al = ws.alpha.data() + (T - 1) * ld;
  double c_end = 0.0;
  for (Index j = 0; j < k; ++j) c_end += al[j] * model.topology.end(j);
  if (!(c_end > kTiny)) return false;
  ws.c_end = c_end;  // kept for beta_{T-1}
  drops.log_c = log_c;
  dropped = drops;
  loglik = log_c + std::log(c_end) + offset;
  return std::isfinite(loglik);
}

bool scaled_backward(const GaussianHMM& model, const PreparedModel& pm, Workspace& ws, Index T) {
  const Index k = model.n_states();
  const Index ld = ws.beta.cols();
  const double c_end = ws.c_end;
  const Index* out_off = pm.out_offsets.data();
  const Index* out_to = pm.out_to.data();
  const double* out_p = pm.out_p.data();
  double* bl = ws.beta.data() + (T - 1) * ld;
  for (Index j = 0; j < k; ++j) bl[j] = model.topology.end(j) / c_end;
  bool finite = true;
  for (Index t = T - 2; t >= 0; --t) {
    // beta_t(i) = sum_j a_ij b_{t+1}(j) beta_{t+1}(j) / c_{t+1} (Rabiner (1989) eq. 25 with scaling); b_{t+1} is
    // overwritten with w_{t+1} = b_{t+1} .* beta_{t+1} / c_{t+1}, which the transition posteriors reuse
    double* w = ws.b.data() + (t + 1) * ld;
    const double* bn = ws.beta.data() + (t + 1) * ld;
    const double inv = 1.0 / ws.scale(t + 1);
    for (Index j = 0; j < k; ++j) w[j] *= bn[j] * inv;
    double* bc = ws.beta.data() + t * ld;
    if (pm.banded) {
      // bc[i] = sum_o a(i, i + o) w[i + o], one contiguous loop per diagonal
      for (Index i = 0; i < k; ++i) bc[i] = 0.0;
      const Index width = pm.band_out.rows();
      for (Index d = 0; d < width; ++d) {
        const Index o = d - pm.band_lo;
        const Index i0 = std::max<Index>(0, -o), i1 = std::min<Index>(k, k - o);
        for (Index i = i0; i < i1; ++i) bc[i] += pm.band_out(d, i) * w[i + o];
      }
      for (Index i = 0; i < k; ++i) finite = finite && bc[i] <= std::numeric_limits<double>::max();
    } else {
      for (Index i = 0; i < k; ++i) {
        double acc = 0.0;
        for (Index e = out_off[i]; e < out_off[i + 1]; ++e) acc += out_p[e] * w[out_to[e]];
        bc[i] = acc;
        finite = finite && acc <= std::numeric_limits<double>::max();
      }
    }
  }
  return finite;
}

void scaled_posteriors(const GaussianHMM& model, const PreparedModel& pm, Workspace& ws, Index T) {
  const Index k = model.n_states();
  const Index ld = ws.gamma.cols();
  // gamma_t = alpha_t .* beta_t (rows sum to one up to rounding; renormalised)
  for (Index t = 0; t < T; ++t) {
    const double* a = ws.alpha.data() + t * ld;
    const double* bb = ws.beta.data() + t * ld;
    double* g = ws.gamma.data() + t * ld;
    double s = 0.0;
    for (Index j = 0; j < k; ++j) {
      g[j] = a[j] * bb[j];
      s += g[j];
    }
    if (s > 0.0) {
      const double inv = 1.0 / s;
      for (Index j = 0; j < k; ++j) g[j] *= inv;
    }
  }
  // xi summed over t: a_ij sum_t alpha_t(i) w_{t+1}(j) (Rabiner (1989) eq. 37); one GEMM when dense, edge sums when
  // sparse
  if (T < 2) {
    ws.xi_sum.setZero();
    return;
  }
  if (pm.dense) {
    ws.xi_sum.noalias() = ws.alpha.topRows(T - 1).transpose() * ws.b.middleRows(1, T - 1);
    ws.xi_sum.array() *= model.transmat.array();
    return;
  }
  if (pm.banded) {
    // acc(d, i) = sum_t alpha_t(i) w_{t+1}(i + o): contiguous in i, then xi(i, i + o) = a(i, i + o) acc(d, i)
    const Index width = pm.band_out.rows();
    ws.band_acc.setZero();
    for (Index t = 0; t + 1 < T; ++t) {
      const double* a = ws.alpha.data() + t * ld;
      const double* wn = ws.b.data() + (t + 1) * ld;
      for (Index d = 0; d < width; ++d) {
        const Index o = d - pm.band_lo;
        const Index i0 = std::max<Index>(0, -o), i1 = std::min<Index>(k, k - o);
        double* acc = &ws.band_acc(d, 0);
        for (Index i = i0; i < i1; ++i) acc[i] += a[i] * wn[i + o];
      }
    }
    ws.xi_sum.setZero();
    for (Index d = 0; d < width; ++d) {
      const Index o = d - pm.band_lo;
      for (Index i = std::max<Index>(0, -o); i < std::min<Index>(k, k - o); ++i)
        ws.xi_sum(i, i + o) = pm.band_out(d, i) * ws.band_acc(d, i);
    }
    return;
  }
  ws.xi_sum.setZero();
  const Index* out_off = pm.out_offsets.data();
  const Index* out_to = pm.out_to.data();
  for (Index i = 0; i < k; ++i) {
    for (Index e = out_off[i]; e < out_off[i + 1]; ++e) {
      const Index j = out_to[e];
      double acc = 0.0;
      for (Index t = 0; t + 1 < T; ++t) acc += ws.alpha(t, i) * ws.b(t + 1, j);
      ws.xi_sum(i, j) = acc * pm.out_p[e];
    }
  }
}

// ---- windowed scaled pass (banded topologies) -------------------------------------------------------
// The scaled pass of above restricted to the states each frame can be in: alpha_t can only be non-zero on
// [lo_{t-1} - band_lo, hi_{t-1} + band_hi), its emissions are computed there only (straight from x, scaled by
// their maximum over that range), and the window is then trimmed to the hull of the non-zero alphas. Every
// skipped term is an exact zero, so this is the same algorithm as the dense scaled pass, at O(T x window).
// tiny trip counts (a window of a few states, D dimensions): the vectoriser's prologues and epilogues
// cost more than they save here (measured with callgrind)
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC push_options
#pragma GCC optimize("no-tree-vectorize", "no-tree-loop-distribute-patterns")
#endif
bool windowed_forward(const GaussianHMM& model, const PreparedModel& pm, Workspace& ws,
                      const Eigen::Ref<const MatrixR>& x, double& loglik, Kernels kernels, Drops& drops) {
  const Index k = model.n_states(), T = x.rows();
  const Index ld = ws.alpha.cols();  // == k
  const Index width = pm.band_in.rows(), blo = pm.band_lo, bhi = pm.band_hi;
  const double* bin = pm.band_in.data();
  const double* pi = model.startprob.data();
  const Index xs = x.outerStride();
  Index* wlo = ws.win_lo.data();
  Index* whi = ws.win_hi.data();
  double* scale = ws.scale.data();
  double offset = 0.0, mantissa = 1.0;
  long exponent = 0;
  for (Index t = 0; t < T; ++t) {
    double* an = ws.alpha.data() + t * ld;
    double* bt = ws.b.data() + t * ld;
    const Index plo = t == 0 ? pm.start_lo : std::max<Index>(0, wlo[t - 1] - blo);
    const Index phi = t == 0 ? pm.start_hi : std::min<Index>(k, whi[t - 1] + bhi);
    // pre_j = sum_i alpha_{t-1}(i) a_ij over the previous window (Rabiner (1989) eq. 20), or pi_j (eq. 19), into an
    if (t == 0) {
      for (Index j = plo; j < phi; ++j) an[j] = pi[j];
    } else {
      // one contiguous loop per diagonal o: an[j] += alpha_{t-1}(j - o) a(j - o, j)
      const double* ap = ws.alpha.data() + (t - 1) * ld;
      const Index alo = wlo[t - 1], ahi = whi[t - 1];
      for (Index j = plo; j < phi; ++j) an[j] = 0.0;
      for (Index w = 0; w < width; ++w) {
        const Index o = w - blo;
        const double* bw = bin + w * ld;
        const Index j0 = std::max(plo, alo + o), j1 = std::min(phi, ahi + o);
        for (Index j = j0; j < j1; ++j) an[j] += ap[j - o] * bw[j];
      }
    }
    // emissions of every state, scaled by the frame's maximum over all of them exactly as the dense pass
    // does (same exact zeros, same c_t): when the reachable states explain the frame far worse than some
    // other state, c_t < kTiny is what tells that exact zeros from underflow may have dropped the paths
    // that matter, and the sequence is redone in the log domain (a maximum over the reachable states only,
    // or any scaling that keeps c_t near 1, would hide it: tested). The exps run over the window only.
    log_emissions_frame(pm.emission, x.data() + t * xs, 0, k, bt, kernels);
    double m = bt[0];
    for (Index j = 1; j < k; ++j) m = std::max(m, bt[j]);
    for (Index j = plo; j < phi; ++j) bt[j] -= m;
    exp_inplace(bt + plo, phi - plo);
    offset += m;
    double c = 0.0;
    bool drop = false;  // a state with predecessor mass whose scaled emission underflowed to 0
    for (Index j = plo; j < phi; ++j) {
      const double pre = an[j];
      drop |= (pre > 0.0) & (bt[j] == 0.0);
      c += (an[j] = pre * bt[j]);
    }
    // trim to the non-zero hull, normalise (the scaling of Rabiner (1989) eq. 91)
    Index lo = plo, hi = phi;
    while (lo < hi && an[lo] == 0.0) ++lo;
    while (hi > lo && an[hi - 1] == 0.0) --hi;
    if (!(c > kTiny) || !(c <= std::numeric_limits<double>::max())) return false;
    if (drop && !drops.any) drops = Drops{true, mantissa, exponent};
    const double inv = 1.0 / c;
    for (Index j = lo; j < hi; ++j) an[j] *= inv;
    wlo[t] = lo;
    whi[t] = hi;
    scale[t] = c;
    int e = 0;
    mantissa = kernels::split_exponent(mantissa * c, e);
    exponent += e;
  }
  const double log_c = std::log(mantissa) + static_cast<double>(exponent) * 0.69314718055994530942;
  const double* al = ws.alpha.data() + (T - 1) * ld;
  double c_end = 0.0;
  for (Index j = wlo[T - 1]; j < whi[T - 1]; ++j) c_end += al[j] * model.topology.end(j);
  if (!(c_end > kTiny)) return false;
  ws.c_end = c_end;
  drops.log_c = log_c;
  loglik = log_c + std::log(c_end) + offset;
  return std::isfinite(loglik);
}

// gamma_t = alpha_t .* beta_t over window t, renormalised; zero elsewhere
inline void windowed_gamma(Workspace& ws, Index t, Index k) {
  const Index lo = ws.win_lo(t), hi = ws.win_hi(t);
  const double* a = ws.alpha.data() + t * k;
  const double* bb = ws.beta.data() + t * k;
  double* g = ws.gamma.data() + t * k;
  for (Index j = 0; j < lo; ++j) g[j] = 0.0;
  for (Index j = hi; j < k; ++j) g[j] = 0.0;
  double s = 0.0;
  for (Index j = lo; j < hi; ++j) s += (g[j] = a[j] * bb[j]);
  if (s > 0.0) {
    const double inv = 1.0 / s;
    for (Index j = lo; j < hi; ++j) g[j] *= inv;
  }
}

// backward pass, state posteriors and transition posteriors in one sweep over the windows
bool windowed_backward(const GaussianHMM& model, const PreparedModel& pm, Workspace& ws, Index T) {
  const Index k = model.n_states(), ld = ws.beta.cols();
  const Index width = pm.band_out.rows(), blo = pm.band_lo;
  const double* bout = pm.band_out.data();
  const Index* wlo = ws.win_lo.data();
  const Index* whi = ws.win_hi.data();
  double* bl = ws.beta.data() + (T - 1) * ld;
  for (Index j = wlo[T - 1]; j < whi[T - 1]; ++j) bl[j] = model.topology.end(j) / ws.c_end;
  windowed_gamma(ws, T - 1, k);
  ws.band_acc.setZero();
  double* acc = ws.band_acc.data();
  bool finite = true;
  for (Index t = T - 2; t >= 0; --t) {
    // w_{t+1} = b_{t+1} .* beta_{t+1} / c_{t+1} over window t+1 (overwrites b_{t+1})
    const Index nlo = wlo[t + 1], nhi = whi[t + 1], lo = wlo[t], hi = whi[t];
    double* w = ws.b.data() + (t + 1) * ld;
    const double* bn = ws.beta.data() + (t + 1) * ld;
    const double inv = 1.0 / ws.scale(t + 1);
    for (Index j = nlo; j < nhi; ++j) w[j] *= bn[j] * inv;
    // beta_t(i) = sum_j a_ij w_{t+1}(j) (Rabiner (1989) eq. 25 with scaling); acc(d, i) += alpha_t(i) w_{t+1}(i + o)
    // (Rabiner (1989) eq. 37)
    const double* at = ws.alpha.data() + t * ld;
    double* bc = ws.beta.data() + t * ld;
    for (Index i = lo; i < hi; ++i) bc[i] = 0.0;
    for (Index d = 0; d < width; ++d) {
      // one contiguous loop per diagonal o: j = i + o in [nlo, nhi)
      const Index o = d - blo;
      const double* bd = bout + d * ld;
      double* ad = acc + d * ld;
      const Index i0 = std::max(lo, nlo - o), i1 = std::min(hi, nhi - o);
      for (Index i = i0; i < i1; ++i) {
        const double wj = w[i + o];
        bc[i] += bd[i] * wj;
        ad[i] += at[i] * wj;
      }
    }
    for (Index i = lo; i < hi; ++i) finite = finite && bc[i] <= std::numeric_limits<double>::max();
    windowed_gamma(ws, t, k);
  }
  // xi(i, i + o) = a(i, i + o) acc(d, i)
  ws.xi_sum.setZero();
  for (Index d = 0; d < width; ++d) {
    const Index o = d - blo;
    for (Index i = std::max<Index>(0, -o); i < std::min<Index>(k, k - o); ++i)
      ws.xi_sum(i, i + o) = bout[d * ld + i] * acc[d * ld + i];
  }
  return finite;
}

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC pop_options
#endif

// ---- log-domain pass -------------------------------------------------------------------------------
// the baseline twin of kernels::banded_log_forward_avx2 (same recursion, std::exp and std::log)
double banded_log_forward_scalar(const double* lb, Index ldb, Index T, Index K, const double* log_pi,
                                 const double* log_end, const double* log_band, Index width, Index blo, Index kp,
                                 double* work) {
  const double ninf = -std::numeric_limits<double>::infinity();
  const Index bhi = width - 1 - blo;
  const Index mg = kernels::padded(std::max(blo, bhi)), row = kp + 2 * mg;
  double* prev = work;
  double* cur = work + row;
  std::fill(work, work + 2 * row, ninf);
  for (Index j = 0; j < K; ++j) cur[mg + j] = log_pi[j] + lb[j];
  for (Index t = 1; t < T; ++t) {
    std::swap(prev, cur);
    const double* lbt = lb + t * ldb;
    for (Index j = 0; j < K; ++j) {
      double mx = ninf;
      for (Index w = 0; w < width; ++w) mx = std::max(mx, prev[mg + j - (w - blo)] + log_band[w * kp + j]);
      if (!(mx > ninf)) {
        cur[mg + j] = ninf;
        continue;
      }
      double s = 0.0;
      for (Index w = 0; w < width; ++w) s += std::exp(prev[mg + j - (w - blo)] + log_band[w * kp + j] - mx);
      cur[mg + j] = lbt[j] + mx + std::log(s);
    }
  }
  double mx = ninf;
  for (Index j = 0; j < K; ++j) mx = std::max(mx, cur[mg + j] + log_end[j]);
  if (!(mx > ninf)) return mx;
  double s = 0.0;
  for (Index j = 0; j < K; ++j) s += std::exp(cur[mg + j] + log_end[j] - mx);
  return mx + std::log(s);
}

// the log-domain forward into `la` (T x K log alphas; ws.alpha, or ws.beta as scratch)
double log_forward_into(const GaussianHMM& model, const PreparedModel& pm, Workspace& ws, Index T, MatrixR& la) {
  const Index k = model.n_states();
  la.row(0) = pm.log_startprob.transpose() + ws.log_b.row(0);
  for (Index t = 1; t < T; ++t) {
    for (Index j = 0; j < k; ++j) {
      double m = kNegInf;
      for (Index e = pm.in_offsets[j]; e < pm.in_offsets[j + 1]; ++e)
        m = std::max(m, la(t - 1, pm.in_from[e]) + pm.in_logp[e]);
      double s = 0.0;
      if (m > kNegInf)
        for (Index e = pm.in_offsets[j]; e < pm.in_offsets[j + 1]; ++e)
          s += std::exp(la(t - 1, pm.in_from[e]) + pm.in_logp[e] - m);
      la(t, j) = (m > kNegInf ? m + std::log(s) : kNegInf) + ws.log_b(t, j);
    }
  }
  return logsumexp(la.row(T - 1) + pm.log_end.transpose());
}

double log_forward(const GaussianHMM& model, const PreparedModel& pm, Workspace& ws, Index T) {
  return log_forward_into(model, pm, ws, T, ws.alpha);
}

void log_backward(const GaussianHMM& model, const PreparedModel& pm, Workspace& ws, Index T) {
  const Index k = model.n_states();
  ws.beta.row(T - 1) = pm.log_end.transpose();
  for (Index t = T - 2; t >= 0; --t) {
    ws.tmp = ws.log_b.row(t + 1) + ws.beta.row(t + 1);
    for (Index i = 0; i < k; ++i) {
      double m = kNegInf;
      for (Index e = pm.out_offsets[i]; e < pm.out_offsets[i + 1]; ++e)
        m = std::max(m, pm.out_logp[e] + ws.tmp(pm.out_to[e]));
      double s = 0.0;
      if (m > kNegInf)
        for (Index e = pm.out_offsets[i]; e < pm.out_offsets[i + 1]; ++e)
          s += std::exp(pm.out_logp[e] + ws.tmp(pm.out_to[e]) - m);
      ws.beta(t, i) = m > kNegInf ? m + std::log(s) : kNegInf;
    }
  }
}

void log_posteriors(const GaussianHMM& model, const PreparedModel& pm, Workspace& ws, Index T, double loglik) {
  const Index k = model.n_states();
  ws.gamma.topRows(T) = (ws.alpha.topRows(T) + ws.beta.topRows(T)).array() - loglik;
  // exactly 0 where the log posterior is -inf (or below the normal range): Eigen's vectorised exp clamps its
  // argument and returns 5.6e-309 for -inf, which brought forbidden start states back to life in EM
  ws.gamma.topRows(T) =
      (ws.gamma.topRows(T).array() > kExpFloor).select(ws.gamma.topRows(T).array().exp(), 0.0).matrix();
  for (Index t = 0; t < T; ++t) {
    const double s = ws.gamma.row(t).sum();
    if (s > 0) ws.gamma.row(t) /= s;
  }
  ws.xi_sum.setZero();
  for (Index t = 0; t + 1 < T; ++t) {
    ws.tmp = ws.log_b.row(t + 1) + ws.beta.row(t + 1);
    for (Index i = 0; i < k; ++i)
      for (Index e = pm.out_offsets[i]; e < pm.out_offsets[i + 1]; ++e) {
        const Index j = pm.out_to[e];
        ws.xi_sum(i, j) += std::exp(ws.alpha(t, i) + pm.out_logp[e] + ws.tmp(j) - loglik);
      }
  }
}

}  // namespace

namespace {
// log p(x) by the banded log-domain forward (no scaling, nothing underflows), vectorised over states with AVX2
double banded_log_likelihood(const GaussianHMM& model, const PreparedModel& pm, Workspace& ws,
                             const Eigen::Ref<const MatrixR>& x, bool avx2) {
  log_emissions(model, pm.emission, x, ws.log_b, avx2 ? Kernels::Avx2 : Kernels::Scalar);
  const auto run = avx2 ? kernels::banded_log_forward_avx2 : banded_log_forward_scalar;
  return run(ws.log_b.data(), ws.log_b.cols(), x.rows(), model.n_states(), pm.log_startprob.data(), pm.log_end.data(),
             pm.log_band.data(), pm.log_band.rows(), pm.band_lo, pm.log_band.cols(), ws.log_work.data());
}

// Whether a banded scaled forward that dropped emissions (`d`) kept all the mass that matters. First the bound of
// drops_negligible (no work); when it does not hold (a sequence far from the model, or thousands of frames), the
// exact log-likelihood: the scaled pass stands when it lost at most 1e-12 max(1, |log p(x)|) of the mass (its
// posteriors are then off by at most twice that), else the caller redoes the sequence in the log domain.
bool scaled_pass_kept_the_mass(const GaussianHMM& model, const PreparedModel& pm, Workspace& ws,
                               const Eigen::Ref<const MatrixR>& x, const Drops& d, double c_end, double loglik,
                               bool avx2) {
  if (drops_negligible(d, c_end, x.rows())) return true;
  const double exact = banded_log_likelihood(model, pm, ws, x, avx2);
  return std::abs(exact - loglik) <= 1e-12 * std::max(1.0, std::abs(exact));
}

// The same two stages for the dense scaled forward (scaled_forward, non-banded topologies): the bound of
// drops_negligible, then the exact log-likelihood by the log-domain forward, into ws.beta (scratch here: the scaled
// backward overwrites it). `exact` is set when stage 2 ran (then ws.beta holds the log alphas).
bool dense_pass_kept_the_mass(const GaussianHMM& model, const PreparedModel& pm, Workspace& ws, Index T, const Drops& d,
                              double loglik, bool& exact) {
  exact = false;
  if (drops_negligible(d, ws.c_end, T)) return true;
  const double ll = log_forward_into(model, pm, ws, T, ws.beta);
  exact = true;
  return std::abs(ll - loglik) <= 1e-12 * std::max(1.0, std::abs(ll));
}

// the windowed scaled pass, vectorised over whole rows of states (kernels::banded_forward/backward_avx2)
bool vector_pass(const GaussianHMM& model, const PreparedModel& pm, Workspace& ws, const Eigen::Ref<const MatrixR>& x,
                 double& loglik) {
  const Index T = x.rows(), k = model.n_states();
  kernels::BandedPass p;
  p.T = T;
  p.K = k;
  p.kp = pm.v_kp;
  p.mg = pm.v_mg;
  p.row = pm.v_row;
  p.width = pm.band_in.rows();
  p.blo = pm.band_lo;
  p.x = x.data();
  p.xs = x.outerStride();
  p.d = x.cols();
  const EmissionCache& e = pm.emission;
  p.full = e.full;
  p.mu_t = e.mean_t.data();
  p.cov_t = e.full ? e.whiten_t.data() : e.half_precision_t.data();
  p.log_norm_t = e.log_norm_t.data();
  p.ekp = e.kp;
  p.pi = pm.v_pi.data();
  p.end = pm.v_end.data();
  p.band_in = pm.v_band_in.data();
  p.band_out = pm.v_band_out.data();
  p.alpha = ws.v_alpha.data();
  p.b = ws.v_b.data();
  p.beta = ws.v_beta.data();
  p.scale = ws.scale.data();
  p.win_lo = ws.win_lo.data();
  p.win_hi = ws.win_hi.data();
  p.gamma = ws.gamma.data();
  p.acc = ws.v_acc.data();
  p.lb = ws.v_lb.data();
  if (!kernels::banded_forward_avx2(p)) return false;
  if (p.dropped && !scaled_pass_kept_the_mass(model, pm, ws, x, Drops{true, p.drop_mantissa, p.drop_exponent, p.log_c},
                                              p.c_end, p.loglik, true))
    return false;
  if (!kernels::banded_backward_avx2(p)) return false;
  // xi(i, i + o) = a(i, i + o) acc(o, i) (Rabiner (1989) eq. 37)
  ws.xi_sum.setZero();
  const Index width = p.width;
  for (Index d = 0; d < width; ++d) {
    const Index o = d - p.blo;
    for (Index i = std::max<Index>(0, -o); i < std::min<Index>(k, k - o); ++i)
      ws.xi_sum(i, i + o) = pm.v_band_out(d, i) * ws.v_acc(d, i);
  }
  loglik = p.loglik;
  return true;
}

double checked(double ll) {
  if (std::isnan(ll))
    throw NumericalError(
        "the log-likelihood is NaN: the model's variances or the data's scale are outside the "
        "double range (rescale the data or raise var_floor)");
  return ll;
}
}  // namespace

namespace {
// forward_from_log_b on a checked PreparedModel and a reserved workspace
double forward_on_log_b(const GaussianHMM& model, const PreparedModel& pm, Workspace& ws, Index T,
                        Algorithm algorithm) {
  double ll = 0.0;
  Drops drops;
  // a pass that dropped emissions stands when the bound holds; otherwise the exact log-domain forward is the answer
  if (algorithm == Algorithm::Scaled && scaled_forward(model, pm, ws, T, ll, drops) &&
      drops_negligible(drops, ws.c_end, T))
    return ll;
  return checked(log_forward(model, pm, ws, T));
}
}  // namespace

double forward_from_log_b(const GaussianHMM& model, const PreparedModel& pm, Workspace& ws, Index T,
                          Algorithm algorithm) {
  pm.check(model);
  ws.reserve(pm, T);
  return forward_on_log_b(model, pm, ws, T, algorithm);
}

double forward_log_likelihood(const GaussianHMM& model, const PreparedModel& pm, Workspace& ws,
                              const Eigen::Ref<const MatrixR>& x, Algorithm algorithm, Kernels kernels) {
  pm.check(model);
  if (kernels == Kernels::Reference) return checked(reference::log_likelihood(model, x));
  const bool avx2 = use_avx2(kernels);
  const Kernels resolved = avx2 ? Kernels::Avx2 : Kernels::Scalar;
  ws.reserve(pm, x.rows());
  if (pm.banded) {
    // the banded log-domain forward, vectorised over states, for either algorithm: no scaling to underflow, so
    // no second pass for sequences far from the model (the common case when a classifier scores a sequence
    // under every other label's model), and about as fast as the scaled pass for the rest
    return checked(banded_log_likelihood(model, pm, ws, x, avx2));
  }
  log_emissions(model, pm.emission, x, ws.log_b, resolved);
  return forward_on_log_b(model, pm, ws, x.rows(), algorithm);
}

PassResult forward_backward(const GaussianHMM& model, const PreparedModel& pm, Workspace& ws,
                            const Eigen::Ref<const MatrixR>& x, Algorithm algorithm, Kernels kernels) {
  const Index T = x.rows();
  pm.check(model);
  ws.reserve(pm, T);
  PassResult r;
  if (kernels == Kernels::Reference) {
    const reference::Posteriors p = reference::forward_backward(model, x);
    full_windows(ws, T, model.n_states());
    ws.gamma.topRows(T) = p.gamma;
    ws.xi_sum = p.xi_sum;
    r.log_likelihood = checked(p.log_likelihood);
    r.used_log_domain = true;
    return r;
  }
  const bool avx2 = use_avx2(kernels);
  const Kernels resolved = avx2 ? Kernels::Avx2 : Kernels::Scalar;
  if (algorithm == Algorithm::Scaled && pm.banded && avx2 && (!pm.emission.full || x.cols() <= 16)) {
    if (vector_pass(model, pm, ws, x, r.log_likelihood)) return r;
    algorithm = Algorithm::Log;  // the scalar windowed pass would underflow too
    r.used_log_domain = true;
  }
  if (algorithm == Algorithm::Scaled && pm.banded) {
    double ll = 0.0;
    Drops drops;
    if (windowed_forward(model, pm, ws, x, ll, resolved, drops) &&
        scaled_pass_kept_the_mass(model, pm, ws, x, drops, ws.c_end, ll, avx2) && windowed_backward(model, pm, ws, T)) {
      r.log_likelihood = ll;
      return r;
    }
    algorithm = Algorithm::Log;  // the dense scaled pass would underflow too
    r.used_log_domain = true;
  }
  full_windows(ws, T, model.n_states());
  log_emissions(model, pm.emission, x, ws.log_b, resolved);
  bool have_log_alpha = false;  // stage 2 of the drop check left the log alphas in ws.beta
  if (algorithm == Algorithm::Scaled) {
    double ll = 0.0;
    Drops drops;
    bool exact = false;
    const bool kept =
        scaled_forward(model, pm, ws, T, ll, drops) && dense_pass_kept_the_mass(model, pm, ws, T, drops, ll, exact);
    if (kept && scaled_backward(model, pm, ws, T)) {
      scaled_posteriors(model, pm, ws, T);
      r.log_likelihood = ll;
      return r;
    }
    have_log_alpha = exact && !kept;  // (when kept, the scaled backward has overwritten ws.beta)
    r.used_log_domain = true;
  }
  if (have_log_alpha) {
    ws.alpha.swap(ws.beta);  // (same shapes: swaps the buffers, copies nothing)
    r.log_likelihood = checked(logsumexp(ws.alpha.row(T - 1) + pm.log_end.transpose()));
  } else {
    r.log_likelihood = checked(log_forward(model, pm, ws, T));
  }
  if (r.log_likelihood == kNegInf) {
    ws.gamma.topRows(T).setZero();
    ws.xi_sum.setZero();
    return r;
  }
  log_backward(model, pm, ws, T);
  log_posteriors(model, pm, ws, T, r.log_likelihood);
  return r;
}

}  // namespace hmmotion::hmm
