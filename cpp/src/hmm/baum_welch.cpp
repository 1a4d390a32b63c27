#include "hmmotion/hmm/baum_welch.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "hmmotion/core/check.hpp"
#include "hmmotion/core/error.hpp"
#include "hmmotion/core/interrupt.hpp"
#include "hmmotion/core/logsumexp.hpp"
#include "hmmotion/hmm/reference.hpp"
#include "simd/kernels.hpp"
#include "small_llt.hpp"

namespace hmmotion::hmm {

void Statistics::reset(const GaussianHMM& model) {
  const Index k = model.n_states(), d = model.n_dims();
  start.setZero(k);
  trans.setZero(k, k);
  occupancy.setZero(k);
  first.setZero(k, d);
  if (model.covariance_type == CovarianceType::Diagonal) {
    second_diag.setZero(k, d);
  } else {
    second_full.resize(static_cast<size_t>(k));
    for (auto& s : second_full) s.setZero(d, d);
  }
}

void check_training_data(const GaussianHMM& model, const SeqList& sequences, const std::vector<double>& weights) {
  HMMOTION_CHECK_ARG(!sequences.empty(), "sequences", "expected at least one sequence, got an empty list");
  const Index min_len = model.topology.min_length();
  for (size_t n = 0; n < sequences.size(); ++n) {
    const std::string arg = "sequences[" + std::to_string(n) + "]";
    check_sequence(model, sequences[n], arg.c_str(), min_len);
  }
  if (weights.empty()) return;
  HMMOTION_CHECK_ARG(weights.size() == sequences.size(), "weights", "expected one weight per sequence (",
                     sequences.size(), "), got ", weights.size());
  double total = 0.0;
  for (size_t n = 0; n < weights.size(); ++n) {
    HMMOTION_CHECK_ARG(std::isfinite(weights[n]) && weights[n] >= 0.0, "weights",
                       "expected finite non-negative weights, got ", weights[n], " at ", n);
    total += weights[n];
  }
  HMMOTION_CHECK_ARG(total > 0.0, "weights", "expected at least one positive weight");
}

namespace {
// length of the frame features v_t: D first moments, then D squares (diagonal) or D(D+1)/2 products (full)
Index moment_length(const GaussianHMM& model) {
  const Index d = model.n_dims();
  return d + (model.covariance_type == CovarianceType::Diagonal ? d : d * (d + 1) / 2);
}

// frame features v = [x, x^2] (diagonal) or [x, upper triangle of x x'] (full), zero-padded to the stride
void frame_features(const double* x, Index d, bool diag, double* v) {
  for (Index j = 0; j < d; ++j) v[j] = x[j];
  double* s = v + d;
  if (diag) {
    for (Index j = 0; j < d; ++j) s[j] = x[j] * x[j];
  } else {
    for (Index p = 0; p < d; ++p)
      for (Index q = p; q < d; ++q) *s++ = x[p] * x[q];
  }
}

// occ and m point at the occupancy and moment row of state 0 of the range's numbering
void accumulate(const GaussianHMM& model, TrainWorkspace& ws, const double* x, Index lo, Index hi, const double* g,
                double w, double* occ, double* m, bool avx2) {
  const Index ld = ws.moments.cols(), l = moment_length(model);
  double* v = ws.frame.data();
  frame_features(x, model.n_dims(), model.covariance_type == CovarianceType::Diagonal, v);
  if (avx2) {
    kernels::moments_avx2(v, ld, lo, hi, g, w, occ, m);
    return;
  }
  for (Index k = lo; k < hi; ++k) {
    const double gk = w * g[k];
    if (gk == 0.0) continue;
    occ[k] += gk;
    double* mk = m + k * ld;
    for (Index j = 0; j < l; ++j) mk[j] += gk * v[j];
  }
}
}  // namespace

void begin_moments(const GaussianHMM& model, TrainWorkspace& ws) {
  const Index k = model.n_states(), ld = kernels::padded(moment_length(model));
  if (ws.moments.rows() != k || ws.moments.cols() != ld) ws.moments.resize(k, ld);
  ws.moments.setZero();
  ws.frame.setZero(ld);  // padding lanes stay zero
}

void add_frame_moments(const GaussianHMM& model, TrainWorkspace& ws, const double* x, Index lo, Index hi,
                       const double* g, double w, Kernels kernels) {
  accumulate(model, ws, x, lo, hi, g, w, ws.stats.occupancy.data(), ws.moments.data(), use_avx2(kernels));
}

void add_frame_moments(const GaussianHMM& model, TrainWorkspace& ws, const double* x, Index state, double w,
                       Kernels kernels) {
  // the range [0, 1) of states numbered from `state`, with posterior 1
  const double one = 1.0;
  accumulate(model, ws, x, 0, 1, &one, w, ws.stats.occupancy.data() + state,
             ws.moments.data() + state * ws.moments.cols(), use_avx2(kernels));
}

void end_moments(const GaussianHMM& model, TrainWorkspace& ws) {
  const Index k = model.n_states(), d = model.n_dims();
  Statistics& st = ws.stats;
  for (Index i = 0; i < k; ++i) {
    const double* m = ws.moments.data() + i * ws.moments.cols();
    for (Index j = 0; j < d; ++j) st.first(i, j) += m[j];
    const double* s = m + d;
    if (model.covariance_type == CovarianceType::Diagonal) {
      for (Index j = 0; j < d; ++j) st.second_diag(i, j) += s[j];
    } else {
      Matrix& c = st.second_full[static_cast<size_t>(i)];
      for (Index p = 0; p < d; ++p)
        for (Index q = p; q < d; ++q) {
          c(p, q) += *s;
          if (q != p) c(q, p) += *s;
          ++s;
        }
    }
  }
}

namespace {
std::atomic<std::uint64_t> g_fits{0};  // ids of baum_welch calls (TrainWorkspace::Lockstep::fit_id)

// statistics of one sequence from the pass in ws.fb (gamma, xi_sum) with weight w
void add_sequence(const GaussianHMM& model, TrainWorkspace& ws, const SeqView& x, double w, Kernels kernels) {
  Statistics& st = ws.stats;
  const bool avx2 = use_avx2(kernels);
  const double* g = ws.fb.gamma.data();
  for (Index j = 0; j < model.n_states(); ++j) st.start(j) += w * g[j];
  st.trans.noalias() += w * ws.fb.xi_sum;
  for (Index t = 0; t < x.rows(); ++t)
    accumulate(model, ws, x.data() + t * x.outerStride(), ws.fb.win_lo(t), ws.fb.win_hi(t), g + t * ws.fb.gamma.cols(),
               w, ws.stats.occupancy.data(), ws.moments.data(), avx2);
}

double sequence_pass(const GaussianHMM& model, TrainWorkspace& ws, const SeqView& x, size_t n, double w,
                     Algorithm algorithm, Kernels kernels) {
  const PassResult r = forward_backward(model, ws.prepared, ws.fb, x, algorithm, kernels);
  if (r.log_likelihood == kNegInf)
    throw NumericalError(
        detail::concat("sequences[", n, "] has zero probability under the model (", "its topology cannot emit it)"));
  // weighted sufficient statistics (seed 000 eqs. A.9-A.13 with the sequence weight w), over each frame's
  // window of states (gamma is exactly zero outside it)
  add_sequence(model, ws, x, w, kernels);
  return w * r.log_likelihood;
}

Index longest(const SeqList& sequences) {
  Index n = 0;
  for (const auto& x : sequences) n = std::max(n, x.rows());
  return n;
}

template <class V>
void grow(V& v, size_t n) {
  if (v.size() < n) v.resize(n);
}

// kernels::lanes_pay over all the sequences of an E-step
bool lockstep_fills_lanes(const GaussianHMM& model, const SeqList& sequences) {
  Index total = 0, longest = 0;
  for (const auto& x : sequences) {
    total += x.rows();
    longest = std::max(longest, x.rows());
  }
  return kernels::lanes_pay(longest, total, model.n_states());
}

bool lockstep_applies(const GaussianHMM& model, const TrainWorkspace& ws, Algorithm algorithm, Kernels kernels) {
  return algorithm == Algorithm::Scaled && ws.prepared.lockstep_band && use_avx2(kernels) &&
         (model.covariance_type == CovarianceType::Diagonal || model.n_dims() <= 16);
}

// The jobs in `ls.order` four at a time through kernels::lockstep_pass_avx2, longest first (lanes of a group
// differ little in length). A job is a sequence of one of M models: job = m * S + n for sequence n of model m
// (S > every n; with one model, job = n). All M models have the same K, D, covariance type and band. For each
// group, `visit(p, g0, lanes)` reads the pass's results (p.ok, p.loglik, gamma in p.alpha, transition sums in
// p.acc) before the next group overwrites them. The lane-interleaved frame features of every group are built
// once per baum_welch call (its sequences do not change between iterations), or per call outside one.
struct Models {
  const GaussianHMM* const* model;
  TrainWorkspace* const* ws;
  const SeqList* const* seqs;
  Index M, S;
  const SeqView& x(Index job) const { return (*seqs[job / S])[static_cast<size_t>(job % S)]; }
};

template <class Visit>
void lockstep_groups(const Models& mm, TrainWorkspace::Lockstep& ls, double* v, Visit&& visit) {
  const GaussianHMM& model = *mm.model[0];
  const Index K = model.n_states(), D = model.n_dims();
  const bool diag = model.covariance_type == CovarianceType::Diagonal;
  const Index n_feat = moment_length(model), F = kernels::padded(n_feat);
  const PreparedModel& fb0 = mm.ws[0]->prepared;
  std::sort(ls.order.begin(), ls.order.end(), [&](Index a, Index b) {  // (std::stable_sort allocates)
    const Index ra = mm.x(a).rows(), rb = mm.x(b).rows();
    return ra != rb ? ra > rb : a < b;
  });
  const Index width = fb0.band_in.rows();
  Index start_lo = K, start_hi = 0;
  for (Index m = 0; m < mm.M; ++m) {
    start_lo = std::min(start_lo, mm.ws[m]->prepared.start_lo);
    start_hi = std::max(start_hi, mm.ws[m]->prepared.start_hi);
  }
  const bool reuse = ls.fit_id != 0 && ls.features_for == ls.fit_id;
  Index v_off = 0;
  for (size_t g0 = 0; g0 < ls.order.size(); g0 += 4) {
    const int lanes = static_cast<int>(std::min<size_t>(4, ls.order.size() - g0));
    const Index T = mm.x(ls.order[g0]).rows();
    grow(ls.b, static_cast<size_t>(T * K * 4));
    grow(ls.alpha, static_cast<size_t>(T * K * 4));
    grow(ls.inv_c, static_cast<size_t>(T * 4));
    grow(ls.beta, static_cast<size_t>(2 * K * 4));
    grow(ls.acc, static_cast<size_t>(width * K * 4));
    grow(ls.hull, static_cast<size_t>(2 * T));
    grow(ls.rep, static_cast<size_t>(kernels::lockstep_rep_size(K, D, !diag, width)));
    grow(ls.reach, static_cast<size_t>(3 * K + 2));
    grow(ls.span, static_cast<size_t>(2 * K));
    kernels::LockstepPass p;
    p.K = K;
    p.D = D;
    p.T = T;
    p.F = F;
    p.full = !diag;
    p.ld = fb0.emission.ld;
    for (int l = 0; l < 4; ++l) {
      // unused lanes run a copy of lane 0 (same model, same data) with weight 0, so that every frame has four
      // live lanes and no lane-end blends or exp-skipping exceptions apply
      const Index m = ls.order[g0 + static_cast<size_t>(l < lanes ? l : 0)] / mm.S;
      const PreparedModel& fb = mm.ws[m]->prepared;
      const EmissionCache& e = fb.emission;
      kernels::LockstepParams& q = p.params[l];
      q.mean = e.mean.data();
      q.half_precision = diag ? e.half_precision.data() : nullptr;
      q.whiten = diag ? nullptr : e.whiten.data();
      q.log_norm = e.log_norm.data();
      q.pi = mm.model[m]->startprob.data();
      q.end = mm.model[m]->topology.end.data();
      q.band_in = fb.band_in.data();
      q.band_out = fb.band_out.data();
    }
    p.width = width;
    p.blo = fb0.band_lo;
    p.start_lo = start_lo;
    p.start_hi = start_hi;
    const Index v_size = T * F * 4;
    if (!reuse) grow(ls.v, static_cast<size_t>(v_off + v_size));
    p.v = ls.v.data() + v_off;
    p.b = ls.b.data();
    p.alpha = ls.alpha.data();
    p.inv_c = ls.inv_c.data();
    p.beta = ls.beta.data();
    p.acc = ls.acc.data();
    p.hull = ls.hull.data();
    p.rep = ls.rep.data();
    p.reach = ls.reach.data();
    p.span = ls.span.data();
    // the frame features [x, x^2] or [x, x x'] of the four lanes, interleaved, zero past each lane's end
    double* lv = ls.v.data() + v_off;
    if (!reuse && n_feat < F)  // the padding features
      for (Index t = 0; t < T; ++t)
        std::fill(lv + kernels::lane_at(t, n_feat, F), lv + kernels::lane_at(t + 1, 0, F), 0.0);
    for (int l = 0; l < lanes; ++l) {
      const SeqView& x = mm.x(ls.order[g0 + l]);
      p.len[l] = x.rows();
      if (reuse) continue;
      for (Index t = 0; t < x.rows(); ++t) {
        frame_features(x.data() + t * x.outerStride(), D, diag, v);
        double* out = lv + kernels::lane_at(t, 0, F) + l;
        for (Index f = 0; f < n_feat; ++f) out[4 * f] = v[f];
      }
      for (Index t = x.rows(); t < T; ++t) {  // zero past the lane's end
        double* out = lv + kernels::lane_at(t, 0, F) + l;
        for (Index f = 0; f < n_feat; ++f) out[4 * f] = 0.0;
      }
    }
    for (int l = lanes; l < 4; ++l) {
      p.len[l] = p.len[0];
      if (reuse) continue;
      for (Index t = 0; t < p.len[0]; ++t) {
        double* out = lv + kernels::lane_at(t, 0, F);
        for (Index f = 0; f < n_feat; ++f) out[4 * f + l] = out[4 * f];
      }
    }
    v_off += v_size;
    kernels::lockstep_pass_avx2(p);
    visit(p, g0, lanes);
  }
  ls.features_for = ls.fit_id;
}

template <class Visit>
void lockstep_groups(const GaussianHMM& model, TrainWorkspace& ws, const SeqList& sequences, Visit&& visit) {
  const GaussianHMM* m = &model;
  TrainWorkspace* w = &ws;
  const SeqList* s = &sequences;
  const Models mm{&m, &w, &s, 1, std::max<Index>(1, static_cast<Index>(sequences.size()))};
  lockstep_groups(mm, ws.lockstep, ws.frame.data(), std::forward<Visit>(visit));
}

// adds the lanes' statistics with weights w (0: lane left out, whatever it holds) into ws.stats / ws.moments
void add_lanes(const GaussianHMM& model, TrainWorkspace& ws, const kernels::LockstepPass& p, const double w[4]) {
  const Index K = model.n_states(), width = p.width;
  Statistics& st = ws.stats;
  kernels::lockstep_moments_avx2(p.alpha, p.v, p.T, K, p.F, p.span, w, st.occupancy.data(), ws.moments.data(),
                                 ws.moments.cols(), moment_length(model));
  for (Index j = 0; j < K; ++j)
    for (int l = 0; l < 4; ++l)
      if (w[l] != 0.0) st.start(j) += w[l] * p.alpha[kernels::lane_at(0, j, K) + l];  // 0 * NaN: skip
  for (Index d = 0; d < width; ++d) {
    const Index o = d - p.blo;
    for (Index i = std::max<Index>(0, -o); i < std::min<Index>(K, K - o); ++i) {
      const double* a = p.acc + kernels::lane_at(d, i, K);
      double s = 0.0;
      for (int l = 0; l < 4; ++l)
        if (w[l] != 0.0) s += w[l] * a[l];
      st.trans(i, i + o) += ws.prepared.band_out(d, i) * s;
    }
  }
}

// the weighted E-step through the lockstep pass; a lane that fails the pass's exactness check is re-run alone
// in the log domain
double lockstep_e_step(const GaussianHMM& model, TrainWorkspace& ws, const SeqList& sequences,
                       const std::vector<double>& weights) {
  auto& ls = ws.lockstep;
  ls.order.clear();
  for (size_t n = 0; n < sequences.size(); ++n)
    if (weights.empty() || weights[n] != 0.0) ls.order.push_back(static_cast<Index>(n));
  double total = 0.0;
  lockstep_groups(model, ws, sequences, [&](const kernels::LockstepPass& p, size_t g0, int lanes) {
    double w[4] = {0.0, 0.0, 0.0, 0.0};
    for (int l = 0; l < lanes; ++l) {
      const double wl = weights.empty() ? 1.0 : weights[static_cast<size_t>(ls.order[g0 + l])];
      if (p.ok[l]) {
        w[l] = wl;
        total += wl * p.loglik[l];
      }
    }
    add_lanes(model, ws, p, w);
    for (int l = 0; l < lanes; ++l)
      if (!p.ok[l]) {
        const size_t n = static_cast<size_t>(ls.order[g0 + l]);
        ++ws.log_domain_reruns;
        total += sequence_pass(model, ws, sequences[n], n, weights.empty() ? 1.0 : weights[n], Algorithm::Log,
                               Kernels::Auto);
      }
  });
  return total;
}
}  // namespace

double e_step(const GaussianHMM& model, TrainWorkspace& ws, const SeqList& sequences,
              const std::vector<double>& weights, Algorithm algorithm, Kernels kernels) {
  ws.log_domain_reruns = 0;
  if (kernels == Kernels::Reference) return reference::e_step(model, sequences, weights, ws.stats);
  ws.prepared.prepare(model);
  ws.fb.reserve(ws.prepared, longest(sequences));
  ws.stats.reset(model);
  begin_moments(model, ws);
  double total = 0.0;
  if (lockstep_applies(model, ws, algorithm, kernels) && lockstep_fills_lanes(model, sequences)) {
    total = lockstep_e_step(model, ws, sequences, weights);
  } else {
    for (size_t n = 0; n < sequences.size(); ++n) {
      const double w = weights.empty() ? 1.0 : weights[n];
      if (w == 0.0) continue;
      total += sequence_pass(model, ws, sequences[n], n, w, algorithm, kernels);
    }
  }
  end_moments(model, ws);
  return total;
}

void e_step_each(const GaussianHMM& model, TrainWorkspace& ws, const SeqList& sequences, Algorithm algorithm,
                 std::vector<Statistics>& stats, std::vector<double>& loglik, Kernels kernels) {
  if (stats.size() < sequences.size()) stats.resize(sequences.size());
  loglik.assign(sequences.size(), kNegInf);
  if (kernels == Kernels::Reference) {
    ws.log_domain_reruns = 0;
    for (size_t n = 0; n < sequences.size(); ++n) {
      try {
        loglik[n] = reference::e_step(model, SeqList{sequences[n]}, {}, stats[n]);
      } catch (const NumericalError&) {  // (as sequence_pass's message, with this sequence's index)
        throw NumericalError(detail::concat("sequences[", n, "] has zero probability under the model (",
                                            "its topology cannot emit it)"));
      }
    }
    return;
  }
  ws.prepared.prepare(model);
  ws.fb.reserve(ws.prepared, longest(sequences));
  ws.log_domain_reruns = 0;
  ws.stats.reset(model);
  begin_moments(model, ws);  // sizes ws.frame and ws.moments before the groups use them
  // one sequence's statistics from ws.fb's pass or none, into stats[n]
  auto single = [&](size_t n, Algorithm algo) {
    ws.stats.reset(model);
    begin_moments(model, ws);
    loglik[n] = sequence_pass(model, ws, sequences[n], n, 1.0, algo, kernels);
    end_moments(model, ws);
    stats[n] = ws.stats;
  };
  if (!lockstep_applies(model, ws, algorithm, kernels) || !lockstep_fills_lanes(model, sequences)) {
    for (size_t n = 0; n < sequences.size(); ++n) single(n, algorithm);
    return;
  }
  auto& ls = ws.lockstep;
  ls.order.resize(sequences.size());
  for (size_t n = 0; n < sequences.size(); ++n) ls.order[n] = static_cast<Index>(n);
  lockstep_groups(model, ws, sequences, [&](const kernels::LockstepPass& p, size_t g0, int lanes) {
    for (int l = 0; l < lanes; ++l) {
      const size_t n = static_cast<size_t>(ls.order[g0 + l]);
      if (!p.ok[l]) {
        ++ws.log_domain_reruns;
        single(n, Algorithm::Log);
        continue;
      }
      double w[4] = {0.0, 0.0, 0.0, 0.0};
      w[l] = 1.0;
      ws.stats.reset(model);
      begin_moments(model, ws);
      add_lanes(model, ws, p, w);
      end_moments(model, ws);
      stats[n] = ws.stats;
      loglik[n] = p.loglik[l];
    }
  });
}

namespace {
// unpivoted L D L' of W - shift I (L unit lower triangular, in l below the diagonal); returns the number of
// pivots it completed: N, or the index of the first pivot D_j (kept in dd) that is not above min_pivot in absolute
// value (signed with `positive`)
template <int N>
Index ldl_shifted(const Eigen::Matrix<double, N, N>& w, double shift, double min_pivot, Eigen::Matrix<double, N, N>& l,
                  Eigen::Matrix<double, N, 1>& dd, bool positive = false) {
  for (Index j = 0; j < N; ++j) {
    double djj = w(j, j) - shift;
    for (Index m = 0; m < j; ++m) djj -= l(j, m) * l(j, m) * dd(m);
    dd(j) = djj;
    if (!((positive ? djj : std::abs(djj)) > min_pivot)) return j;
    const double inv = 1.0 / djj;
    for (Index i = j + 1; i < N; ++i) {
      double s = w(i, j);
      for (Index m = 0; m < j; ++m) s -= l(i, m) * l(j, m) * dd(m);
      l(i, j) = s * inv;
    }
  }
  return N;
}

// The clip of floor_covariance when few whitened eigenvalues are below 1 (one in four in five binding floors of the
// full-covariance LASA models, two in most others): W' = W + sum_i (1 - lambda_i) v_i v_i' from the eigenpairs
// (lambda_i, v_i) below 1 alone, found one at a time by Rayleigh quotient iteration, each from a direction of
// negative curvature of C = W_i - I + sum_{j < i} v_j v_j' (W_i: W with the first i directions clipped), made
// orthogonal to the v_j, instead of a full eigen-decomposition (about 5x faster at d = 6). Every step is checked,
// and false sends the caller to the full decomposition:
// - each pair is an eigenpair of W_i to within r = |W_i v - rho v| <= 1e-14 |W|, so an eigenvalue lies within r
//   of rho (symmetric W_i), and rho + r < 1 puts it below 1;
// - C positive definite at the end (its L D L' has positive pivots) shows every other eigenvalue above 1.
// The result then equals the full clip to rounding: where the gap to the next eigenvalue is small, the error in v
// (r / gap) is multiplied by 1 - lambda <= gap.
template <int N>
bool clip_directions(Eigen::Matrix<double, N, N>& w) {
  using M = Eigen::Matrix<double, N, N>;
  using V = Eigen::Matrix<double, N, 1>;
  const double scale = w.norm(), tol = 1e-14 * scale;
  if (!(scale > 0.0) || !std::isfinite(scale)) return false;
  M wc = w, clipped_dirs = M::Zero();  // W_i and sum_j v_j v_j'
  V found[N];
  M l;
  V dd;
  for (int round = 0;; ++round) {
    // the first non-positive pivot k of L D L' = C: x = L^{-T} e_k on the leading block has x' C x = D_k <= 0
    const M a = wc + clipped_dirs;  // (= C + I)
    const Index k = ldl_shifted<N>(a, 1.0, 0.0, l, dd, true);
    if (k == N) {  // C positive definite: every eigenvalue left is above 1
      if (round == 0) return false;
      w = wc;
      return true;
    }
    if (round == N) return false;
    V v = V::Zero();
    v(k) = 1.0;
    for (Index m = k - 1; m >= 0; --m) {
      double s = 0.0;
      for (Index n = m + 1; n <= k; ++n) s -= l(n, m) * v(n);
      v(m) = s;
    }
    for (int j = 0; j < round; ++j) v -= found[j].dot(v) * found[j];
    const double nv = v.norm();
    if (!(nv > 0.0) || !std::isfinite(nv)) return false;
    v /= nv;
    double rho = 0.0, r = 0.0;
    bool converged = false;
    for (int it = 0; it < 12; ++it) {
      const V wv = wc * v;
      rho = v.dot(wv);
      r = (wv - rho * v).norm();
      if (r <= tol) {
        converged = true;
        break;
      }
      // y = (W_i + sum_j v_j v_j' - rho I)^{-1} v by an unpivoted L D L' (any inaccuracy only slows
      // the iteration: the residual decides); the clipped directions, at eigenvalue 2 there instead of 1, stay out of
      // the way of the eigenvalues below 1, and y is kept orthogonal to them. A start on a coordinate axis
      // (k = 0: v = e_0, rho = W(0, 0)) makes the first pivot exactly zero: then the shift moves by 1e-8 |W|.
      if (ldl_shifted<N>(a, rho, 1e-300, l, dd) < N && ldl_shifted<N>(a, rho - 1e-8 * scale, 1e-300, l, dd) < N)
        return false;
      V y = v;
      for (Index i = 1; i < N; ++i)
        for (Index m = 0; m < i; ++m) y(i) -= l(i, m) * y(m);
      for (Index i = 0; i < N; ++i) y(i) /= dd(i);
      for (Index i = N - 2; i >= 0; --i)
        for (Index m = i + 1; m < N; ++m) y(i) -= l(m, i) * y(m);
      for (int j = 0; j < round; ++j) y -= found[j].dot(y) * found[j];
      const double ny = y.norm();
      if (!(ny > 0.0) || !std::isfinite(ny)) return false;
      v = y / ny;
    }
    if (!converged || !(rho + r < 1.0)) return false;
    const M vv = v * v.transpose();
    wc.noalias() += (1.0 - rho) * vv;
    clipped_dirs += vv;
    found[round] = v;
  }
}

// floor_covariance for a dimension known at compile time (fixed-size Eigen types: the factorisations of a 6 x 6
// covariance unrolled, several times faster than the dynamic-size ones); the same algorithm as below. c is
// finite; it is left as it is when the floor does not bind or the eigen-decomposition fails.
template <int N>
bool floor_fixed(Eigen::Matrix<double, N, N>& c, const Eigen::Matrix<double, N, 1>& fl) {
  using M = Eigen::Matrix<double, N, N>;
  M shifted = c;
  shifted.diagonal() -= fl;
  if (positive_definite_fixed<N>(shifted)) return true;
  const Eigen::Matrix<double, N, 1> f = fl.array().sqrt().matrix();
  M clipped = f.cwiseInverse().asDiagonal() * c * f.cwiseInverse().asDiagonal();
  // the clipped whitened matrix has every eigenvalue >= 1, so the result is positive definite: shown by the
  // direction clip's check, and by the eigenvalues of the full clip where rounding (at most ~1e-15 of the
  // largest) cannot reach the smallest (1)
  bool pd = clip_directions<N>(clipped);
  if (!pd) {
    const Eigen::SelfAdjointEigenSolver<M> solver(clipped);
    if (solver.info() != Eigen::Success) return false;
    if (solver.eigenvalues().minCoeff() >= 1.0) return false;
    clipped =
        solver.eigenvectors() * solver.eigenvalues().cwiseMax(1.0).asDiagonal() * solver.eigenvectors().transpose();
    pd = solver.eigenvalues().maxCoeff() < 1e12;
  }
  M out = f.asDiagonal() * clipped * f.asDiagonal();
  for (Index p = 0; p < N; ++p)
    for (Index q = p + 1; q < N; ++q) out(p, q) = out(q, p) = 0.5 * (out(p, q) + out(q, p));
  c = out;
  return pd;
}

template <int N>
bool floor_covariance_fixed(Matrix& cov, const Vector& floor) {
  using M = Eigen::Matrix<double, N, N>;
  M c = cov;
  // a non-finite Sigma is left as it is (the M-step then keeps the state's previous covariance)
  if (!c.allFinite()) return false;
  const bool pd = floor_fixed<N>(c, Eigen::Matrix<double, N, 1>(floor));
  cov = c;
  return pd;
}

// the M-step's covariance of state i (occupancy 1 / inv_occ > 0, mean mu = model.means.row(i) already updated)
// at a dimension known at compile time: Sigma from the moment sums, floored when the floor is usable (F > 0),
// stored when finite and positive definite (else the state keeps its covariance); the dynamic-size path's
// arithmetic, element for element
template <int N>
void update_covariance_fixed(GaussianHMM& model, const Statistics& st, Index i, double inv_occ, bool use_floor) {
  using M = Eigen::Matrix<double, N, N>;
  const Matrix& s2 = st.second_full[static_cast<size_t>(i)];
  double mu[N], e[N];
  for (Index p = 0; p < N; ++p) mu[p] = model.means(i, p), e[p] = st.first(i, p);
  M c;
  for (Index q = 0; q < N; ++q)
    for (Index p = 0; p < N; ++p)
      c(p, q) = s2(p, q) * inv_occ - e[p] * inv_occ * mu[q] - mu[p] * (e[q] * inv_occ) + mu[p] * mu[q];
  for (Index p = 0; p < N; ++p)
    for (Index q = p + 1; q < N; ++q) c(p, q) = c(q, p) = 0.5 * (c(p, q) + c(q, p));
  if (!c.allFinite()) return;
  const bool pd = use_floor && floor_fixed<N>(c, Eigen::Matrix<double, N, 1>(model.var_floor));
  if (c.allFinite() && (pd || positive_definite_fixed<N>(c))) model.covariances[static_cast<size_t>(i)] = c;
}

// floor_covariance; returns true when it has shown the result positive definite (Sigma - F is, F > 0, or the
// clip's eigenvalues are)
bool floor_covariance_checked(Matrix& cov, const Vector& floor) {
  const Index d = cov.rows();
  if (floor.size() != d || !(floor.array() > 0.0).all()) return false;
  switch (d) {
    case 2: return floor_covariance_fixed<2>(cov, floor);
    case 3: return floor_covariance_fixed<3>(cov, floor);
    case 4: return floor_covariance_fixed<4>(cov, floor);
    case 6: return floor_covariance_fixed<6>(cov, floor);
    default: break;
  }
  // constrained ML: Sigma >= F. Whiten by F^{-1/2}, clip eigenvalues at 1, unwhiten.
  // (per-call scratch: this generic path runs only for dimensions without a fixed-size one above)
  Eigen::SelfAdjointEigenSolver<Matrix> solver;
  Matrix white, tmp;
  Vector f, lambda;
  // Sigma - F positive definite <=> every whitened eigenvalue exceeds 1: nothing to clip (one 6x6 Cholesky
  // instead of an eigen-decomposition in the common case)
  Eigen::LLT<Matrix> llt;
  Matrix shifted = cov;
  shifted.diagonal() -= floor;
  if (llt.compute(shifted).info() == Eigen::Success) return true;
  f = floor.array().sqrt().matrix();
  white = f.cwiseInverse().asDiagonal() * cov * f.cwiseInverse().asDiagonal();
  solver.compute(white);
  if (solver.info() != Eigen::Success) return false;
  if (solver.eigenvalues().minCoeff() >= 1.0) return false;
  lambda = solver.eigenvalues().cwiseMax(1.0);
  tmp.noalias() = solver.eigenvectors() * lambda.asDiagonal();
  white.noalias() = tmp * solver.eigenvectors().transpose();
  cov.noalias() = f.asDiagonal() * white * f.asDiagonal();
  for (Index p = 0; p < d; ++p)
    for (Index q = p + 1; q < d; ++q) cov(p, q) = cov(q, p) = 0.5 * (cov(p, q) + cov(q, p));
  return false;
}
}  // namespace

void floor_covariance(Matrix& cov, const Vector& floor) { floor_covariance_checked(cov, floor); }

void m_step(GaussianHMM& model, const Statistics& st, const TrainSettings& settings) {
  model.touch();  // (first: also when it throws half-way)
  const Index k = model.n_states(), d = model.n_dims();
  if (settings.update_startprob) {
    const double s = st.start.sum();
    if (s > 0.0) model.startprob = st.start / s;
  }
  if (settings.update_transmat) {
    // row sums in one column-major pass (the rows of the column-major K x K matrices are strided), summed in
    // the order of row(i).sum(); zero-count rows keep their values
    constexpr Index kMaxStack = 128;
    if (k <= kMaxStack && st.trans.rows() == k && st.trans.cols() == k) {
      double sum[kMaxStack];
      for (Index i = 0; i < k; ++i) sum[i] = st.trans(i, 0);
      for (Index j = 1; j < k; ++j)
        for (Index i = 0; i < k; ++i) sum[i] += st.trans(i, j);
      for (Index j = 0; j < k; ++j)
        for (Index i = 0; i < k; ++i)
          if (sum[i] > 0.0) model.transmat(i, j) = st.trans(i, j) / sum[i];
    } else {
      for (Index i = 0; i < k; ++i) {
        const double s = st.trans.row(i).sum();
        if (s > 0.0) model.transmat.row(i) = st.trans.row(i) / s;
      }
    }
  }
  Matrix c;  // scratch of the generic full-covariance update below
  Eigen::LLT<Matrix> llt;
  // floor_covariance_checked's test of the floor, once for all states
  const bool floor_usable = model.var_floor.size() == d && (model.var_floor.array() > 0.0).all();
  for (Index i = 0; i < k; ++i) {
    const double occ = st.occupancy(i);
    if (!(occ > 0.0) || !std::isfinite(occ)) continue;  // a state no data reaches keeps its parameters
    if (settings.update_means) model.means.row(i) = st.first.row(i) / occ;
    if (!settings.update_covars) continue;
    const auto mu = model.means.row(i);
    if (model.covariance_type == CovarianceType::Diagonal) {
      for (Index j = 0; j < d; ++j) {
        double v = st.second_diag(i, j) / occ - 2.0 * mu(j) * st.first(i, j) / occ + mu(j) * mu(j);
        v = std::max(v, model.var_floor(j));
        if (v > 0.0 && std::isfinite(v)) model.variances(i, j) = v;
      }
    } else if (d == 2 || d == 3 || d == 4 || d == 6) {
      // Sigma = E[x x'] - mu E[x]' - E[x] mu' + mu mu' in fixed-size matrices (unrolled)
      const double inv_occ = 1.0 / occ;
      switch (d) {
        case 2: update_covariance_fixed<2>(model, st, i, inv_occ, floor_usable); break;
        case 3: update_covariance_fixed<3>(model, st, i, inv_occ, floor_usable); break;
        case 4: update_covariance_fixed<4>(model, st, i, inv_occ, floor_usable); break;
        default: update_covariance_fixed<6>(model, st, i, inv_occ, floor_usable); break;
      }
    } else {
      // Sigma = E[x x'] - mu E[x]' - E[x] mu' + mu mu', in scratch shared by the states of this call
      // (element by element, as update_covariance_fixed: Eigen's dynamic-size outer products take its general
      // product path)
      const Matrix& s2 = st.second_full[static_cast<size_t>(i)];
      if (c.rows() != d || c.cols() != d) c.resize(d, d);
      const double inv_occ = 1.0 / occ;
      for (Index q = 0; q < d; ++q)
        for (Index p = 0; p < d; ++p)
          c(p, q) = s2(p, q) * inv_occ - st.first(i, p) * inv_occ * mu(q) - mu(p) * (st.first(i, q) * inv_occ) +
                    mu(p) * mu(q);
      for (Index p = 0; p < d; ++p)
        for (Index q = p + 1; q < d; ++q) c(p, q) = c(q, p) = 0.5 * (c(p, q) + c(q, p));
      // Sigma - F positive definite (floor_covariance's check) implies Sigma is: no second factorisation
      const bool pd = floor_covariance_checked(c, model.var_floor);
      if (c.allFinite() && (pd || llt.compute(c).info() == Eigen::Success))
        model.covariances[static_cast<size_t>(i)] = c;
    }
  }
  if (!model.means.allFinite() || !model.transmat.allFinite() || !model.startprob.allFinite())
    throw NumericalError("the M-step produced non-finite parameters; check the data scale or raise var_floor");
}

namespace {
// One model's part of an EM run
struct EMJob {
  GaussianHMM* model;
  const SeqList* sequences;
  const std::vector<double>* weights;  ///< empty: all ones
  TrainWorkspace* ws;
};

void check_settings(const TrainSettings& settings) {
  HMMOTION_CHECK_ARG(settings.n_iter >= 0, "n_iter", "expected a non-negative number of iterations, got ",
                     settings.n_iter);
  HMMOTION_CHECK_ARG(!std::isnan(settings.tol), "tol", "expected a number (-inf runs every iteration), got NaN");
}

// The E-step of every active model through shared lockstep passes (the models share K, D, the covariance type and
// the band, and all take the lockstep pass; weights all one): total[m] gets model m's log-likelihood, ws[m].stats
// its statistics.
void joint_e_step(const std::vector<EMJob>& jobs, const std::vector<char>& active, const Models& mm,
                  TrainWorkspace::Lockstep& ls, bool first, std::vector<double>& total) {
  const Index S = mm.S;
  ls.order.clear();
  for (size_t m = 0; m < jobs.size(); ++m) {
    if (!active[m]) continue;
    const EMJob& j = jobs[m];
    if (!first) {
      j.ws->prepared.prepare(*j.model);
      j.ws->fb.reserve(j.ws->prepared, longest(*j.sequences));
    }
    j.ws->stats.reset(*j.model);
    begin_moments(*j.model, *j.ws);
    j.ws->log_domain_reruns = 0;
    total[m] = 0.0;
    for (size_t n = 0; n < j.sequences->size(); ++n)
      ls.order.push_back(static_cast<Index>(m) * S + static_cast<Index>(n));
  }
  std::vector<Index>& present = ls.present;
  lockstep_groups(mm, ls, jobs[0].ws->frame.data(), [&](const kernels::LockstepPass& p, size_t g0, int lanes) {
    present.clear();
    for (int l = 0; l < lanes; ++l) {
      const Index m = ls.order[g0 + l] / S;
      if (std::find(present.begin(), present.end(), m) == present.end()) present.push_back(m);
    }
    for (const Index m : present) {
      double w[4] = {0.0, 0.0, 0.0, 0.0};
      for (int l = 0; l < lanes; ++l)
        if (ls.order[g0 + l] / S == m && p.ok[l]) {
          w[l] = 1.0;
          total[static_cast<size_t>(m)] += p.loglik[l];
        }
      add_lanes(*jobs[static_cast<size_t>(m)].model, *jobs[static_cast<size_t>(m)].ws, p, w);
    }
    for (int l = 0; l < lanes; ++l)
      if (!p.ok[l]) {
        const Index job = ls.order[g0 + l], m = job / S, n = job % S;
        const EMJob& j = jobs[static_cast<size_t>(m)];
        ++j.ws->log_domain_reruns;
        total[static_cast<size_t>(m)] += sequence_pass(*j.model, *j.ws, (*j.sequences)[static_cast<size_t>(n)],
                                                       static_cast<size_t>(n), 1.0, Algorithm::Log, Kernels::Auto);
      }
  });
  for (size_t m = 0; m < jobs.size(); ++m)
    if (active[m]) end_moments(*jobs[m].model, *jobs[m].ws);
}

// The EM loop of baum_welch and baum_welch_many (seed 000 eqs. A.7-A.13): each iteration, the E-step of every model
// still training at its current parameters (together through `shared` lockstep passes when given, else model by
// model), then its M-step. Convergence is judged on the E-step values (hmmlearn's order, so histories compare one
// to one); a model stops at its tolerance, at n_iter, or when settings.progress returns false. The jobs are checked.
std::vector<TrainResult> em_loop(const std::vector<EMJob>& jobs, const TrainSettings& settings,
                                 TrainWorkspace::Lockstep* shared) {
  const size_t M = jobs.size();
  std::vector<TrainResult> results(M);
  std::vector<double> prev(M, kNegInf), total(M, 0.0);
  std::vector<char> active(M, 1);
  size_t n_active = M;
  // the lockstep E-step may keep its interleaved copy of the sequences for the iterations of this call only
  struct FitScopes {
    const std::vector<EMJob>& jobs;
    TrainWorkspace::Lockstep* shared;
    ~FitScopes() {
      if (shared) shared->fit_id = 0;
      for (const EMJob& j : jobs) j.ws->lockstep.fit_id = 0;
    }
  } scopes{jobs, shared};
  // the joint passes' view of the models (model m's sequence n is job m * S + n)
  std::vector<const GaussianHMM*> cmodels;
  std::vector<TrainWorkspace*> cws;
  std::vector<const SeqList*> seqs;
  Index S = 1;
  if (shared) {
    for (const EMJob& j : jobs) {
      cmodels.push_back(j.model);
      cws.push_back(j.ws);
      seqs.push_back(j.sequences);
      S = std::max(S, static_cast<Index>(j.sequences->size()));
    }
  } else {
    for (const EMJob& j : jobs) j.ws->lockstep.fit_id = ++g_fits;
  }
  const Models mm{cmodels.data(), cws.data(), seqs.data(), static_cast<Index>(M), S};
  for (int it = 0; it < settings.n_iter && n_active > 0; ++it) {
    poll_interrupt();  // Ctrl-C and other cancellation, between iterations
    if (shared) {
      if (it == 0 || shared->fit_id == 0) shared->fit_id = ++g_fits;  // a new set of jobs: rebuild the features
      joint_e_step(jobs, active, mm, *shared, it == 0, total);
    } else {
      for (size_t m = 0; m < M; ++m)
        if (active[m])
          total[m] = e_step(*jobs[m].model, *jobs[m].ws, *jobs[m].sequences, *jobs[m].weights, settings.algorithm,
                            settings.kernels);
    }
    for (size_t m = 0; m < M; ++m) {
      if (!active[m]) continue;
      m_step(*jobs[m].model, jobs[m].ws->stats, settings);
      TrainResult& r = results[m];
      ++r.n_iter;
      r.history.push_back(total[m]);
      bool stop = settings.progress && !settings.progress(it, total[m]);
      if (!stop && std::isfinite(prev[m]) && total[m] - prev[m] < settings.tol) {
        r.converged = true;
        stop = true;
      }
      prev[m] = total[m];
      if (stop) {
        active[m] = 0;
        --n_active;
        if (shared) shared->fit_id = 0;  // the jobs change
      }
    }
  }
  return results;
}
}  // namespace

TrainResult baum_welch(GaussianHMM& model, const SeqList& sequences, const std::vector<double>& weights,
                       const TrainSettings& settings, TrainWorkspace& ws) {
  check_settings(settings);
  model.validate();
  check_training_data(model, sequences, weights);
  return em_loop({EMJob{&model, &sequences, &weights, &ws}}, settings, nullptr)[0];
}

std::vector<TrainResult> baum_welch_many(const std::vector<GaussianHMM*>& models, const std::vector<SeqList>& sequences,
                                         const TrainSettings& settings, const std::vector<TrainWorkspace*>& workspaces,
                                         TrainWorkspace::Lockstep* lanes) {
  HMMOTION_CHECK_ARG(sequences.size() == models.size(), "sequences", "expected one list of sequences per model (",
                     models.size(), "), got ", sequences.size());
  HMMOTION_CHECK_ARG(workspaces.size() == models.size(), "workspaces", "expected one workspace per model (",
                     models.size(), "), got ", workspaces.size());
  for (size_t m = 0; m < workspaces.size(); ++m)
    HMMOTION_CHECK_ARG(workspaces[m] != nullptr, "workspaces", "expected a workspace, got a null pointer at ", m);
  check_settings(settings);
  const size_t M = models.size();
  if (M == 0) return {};
  const std::vector<double> no_weights;
  std::vector<EMJob> jobs;
  for (size_t m = 0; m < M; ++m) {
    HMMOTION_CHECK_ARG(models[m] != nullptr, "models", "expected a model, got a null pointer at ", m);
    models[m]->validate();
    check_training_data(*models[m], sequences[m], {});
    jobs.push_back(EMJob{models[m], &sequences[m], &no_weights, workspaces[m]});
  }
  // the lanes can mix models that share K, D, the covariance type and the band, all taking the lockstep pass
  bool together = M > 1 && !settings.progress;
  if (together) {
    for (size_t m = 0; m < M; ++m) {
      workspaces[m]->prepared.prepare(*models[m]);
      workspaces[m]->fb.reserve(workspaces[m]->prepared, longest(sequences[m]));
    }
    const GaussianHMM& m0 = *models[0];
    const PreparedModel& f0 = workspaces[0]->prepared;
    for (size_t m = 0; m < M && together; ++m) {
      const GaussianHMM& a = *models[m];
      const PreparedModel& f = workspaces[m]->prepared;
      together = lockstep_applies(a, *workspaces[m], settings.algorithm, settings.kernels) &&
                 a.n_states() == m0.n_states() && a.n_dims() == m0.n_dims() &&
                 a.covariance_type == m0.covariance_type && f.band_lo == f0.band_lo &&
                 f.band_in.rows() == f0.band_in.rows();
    }
  }
  if (!together) return em_loop(jobs, settings, nullptr);
  // the lockstep buffers of this call: the caller's (kept between calls: callers such as HMMClassifier.fit pass
  // new models and workspaces every time, and buffers in workspaces[0] would be allocated and their pages faulted
  // in again each call), released after a call that grew them beyond 64 MB
  TrainWorkspace::Lockstep& ls = lanes ? *lanes : workspaces[0]->lockstep;
  struct Release {
    TrainWorkspace::Lockstep& ls;
    ~Release() {
      const size_t bytes = sizeof(double) * (ls.v.capacity() + ls.b.capacity() + ls.alpha.capacity());
      if (bytes > (size_t{64} << 20)) ls = TrainWorkspace::Lockstep{};
    }
  } release{ls};
  return em_loop(jobs, settings, &ls);
}

Vector global_variance(const SeqList& sequences, const std::vector<double>& weights) {
  HMMOTION_CHECK_ARG(!sequences.empty(), "sequences", "expected at least one sequence");
  const Index d = sequences[0].cols();
  Vector s1 = Vector::Zero(d), s2 = Vector::Zero(d);
  double n = 0.0;
  for (size_t i = 0; i < sequences.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    const Eigen::Ref<const MatrixR> x = sequences[i];
    s1 += w * x.colwise().sum().transpose();
    n += w * static_cast<double>(x.rows());
  }
  const Vector mean = s1 / n;
  for (size_t i = 0; i < sequences.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    s2 += w * (sequences[i].rowwise() - mean.transpose()).array().square().colwise().sum().matrix().transpose();
  }
  const Vector var = s2 / n;
  if (!var.allFinite()) throw NumericalError("the data's variance overflows the double range; rescale the data");
  return var;
}

}  // namespace hmmotion::hmm
