#include "hmmotion/hmm/batch.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "hmmotion/core/logsumexp.hpp"
#include "hmmotion/hmm/emission.hpp"
#include "hmmotion/hmm/viterbi.hpp"
#include "simd/kernels.hpp"

namespace hmmotion::hmm {

namespace {

// n doubles of v from a 32-byte boundary (v grown to n + 4)
double* aligned(std::vector<double>& v, size_t n) {
  if (v.size() < n + 4) v.resize(n + 4);
  const auto p = reinterpret_cast<std::uintptr_t>(v.data());
  return reinterpret_cast<double*>((p + 31) / 32 * 32);
}

// par4 (the emission parameters replicated in four lanes, emissions_lanes_avx2) from the emission cache
void replicate(Workspace::Lanes& lanes, const EmissionCache& c, Index k) {
  const Index d = c.n_dims, np = c.full ? d * (d + 1) / 2 : d, stride = 4 * (d + np + 1);
  lanes.par4 = aligned(lanes.par4_raw, static_cast<size_t>(k * stride));
  auto put = [](double* out, double v) { out[0] = out[1] = out[2] = out[3] = v; };
  for (Index i = 0; i < k; ++i) {
    double* q = lanes.par4 + i * stride;
    for (Index j = 0; j < d; ++j) put(q + 4 * j, c.mean_t(j, i));
    for (Index r = 0; r < np; ++r) put(q + 4 * (d + r), c.full ? c.whiten_t(r, i) : c.half_precision_t(r, i));
    put(q + 4 * (d + np), c.log_norm_t(i));
  }
}
// the kernels' work (16 K doubles), 32-byte aligned
double* lane_work(Workspace::Lanes& lanes, Index k) { return aligned(lanes.work_raw, static_cast<size_t>(16 * k)); }

// the lockstep kernels run on a left-to-right band without skips (width 2, nothing below the diagonal)
bool lockstep(const PreparedModel& pm, Kernels kernels) {
  return pm.banded && pm.band_lo == 0 && pm.log_band.rows() == 2 && use_avx2(kernels);
}

// the states that can lie on a complete path at frame t of a T-frame sequence under a left-to-right band without
// skips, [lo, hi) (possibly empty): reachable from a start state in t steps, able to reach an end state (hull
// [e_lo, e_hi)) in the T - 1 - t steps left. Only their densities matter: the other cells are -inf (no path
// reaches them) or feed only cells that cannot end (no complete path leaves them), so a density of 0 there
// changes neither the Viterbi path nor its value nor the likelihood.
void live_states(const PreparedModel& pm, Index k, Index e_lo, Index e_hi, Index T, Index t, Index& lo, Index& hi) {
  lo = std::max<Index>({pm.start_lo, e_lo - (T - 1 - t), 0});
  hi = std::min<Index>({pm.start_hi + t, e_hi, k});
}

// log densities of up to four sequences (first + l, l < n; lanes n..3 repeat the last one) interleaved into lb4,
// zero outside the live states (live_states); lengths into T. Returns the longest length. With `reuse`, group
// `group`'s frames, ranges and densities live there: kept frames are not interleaved again, and kept densities
// are recomputed for the changed states only (for every state where the ranges differ from the kept ones).
Index interleave(const GaussianHMM& model, const PreparedModel& pm, Workspace& ws, const SeqList& seqs, size_t first,
                 int n, Index* T, double*& lb4_out, DensityReuse* reuse = nullptr, size_t group = 0) {
  const Index k = model.n_states(), d = model.n_dims();
  Index tmax = 0;
  for (int l = 0; l < 4; ++l) {
    T[l] = seqs[first + static_cast<size_t>(std::min(l, n - 1))].rows();
    tmax = std::max(tmax, T[l]);
  }
  Index e_lo = k, e_hi = 0;
  for (Index j = 0; j < k; ++j)
    if (model.topology.end(j) > 0.0) {
      e_lo = std::min(e_lo, j);
      e_hi = j + 1;
    }
  auto& lb4 = ws.lanes.lb4;
  const size_t need = static_cast<size_t>(4 * tmax * k);
  if (lb4.size() < need) lb4.resize(need);
  lb4_out = lb4.data();
  const EmissionCache& c = pm.emission;
  if (!c.full || d <= 16) {
    // the frames interleaved (zeros past a lane's end), then the densities straight into the lane layout over the
    // union of the lanes' live states
    double* x4 = nullptr;
    Index* range = nullptr;
    bool keep_x = false;
    const char* states = nullptr;
    if (reuse) {
      const size_t f = reuse->frames_before[group];
      x4 = reuse->x4.data() + f * static_cast<size_t>(reuse->stride_x);
      range = reuse->range.data() + f * static_cast<size_t>(reuse->stride_range);
      lb4_out = reuse->lb4.data() + f * static_cast<size_t>(reuse->stride_lb);
      keep_x = reuse->filled;
    } else {
      auto& xv = ws.lanes.x4;
      if (xv.size() < static_cast<size_t>(4 * tmax * d)) xv.resize(static_cast<size_t>(4 * tmax * d));
      auto& rv = ws.lanes.range;
      if (rv.size() < static_cast<size_t>(2 * tmax)) rv.resize(static_cast<size_t>(2 * tmax));
      x4 = xv.data();
      range = rv.data();
    }
    bool same_range = keep_x;
    for (Index t = 0; t < tmax; ++t) {
      Index lo = k, hi = 0;
      for (int l = 0; l < 4; ++l) {
        if (t >= T[l]) continue;
        Index a, b;
        live_states(pm, k, e_lo, e_hi, T[l], t, a, b);
        if (a < b) {
          lo = std::min(lo, a);
          hi = std::max(hi, b);
        }
      }
      same_range = same_range && range[2 * t] == lo && range[2 * t + 1] == std::max(lo, hi);
      range[2 * t] = lo;
      range[2 * t + 1] = std::max(lo, hi);
    }
    if (!keep_x)
      for (int l = 0; l < 4; ++l) {
        const SeqView& x = seqs[first + static_cast<size_t>(std::min(l, n - 1))];
        double* dst = x4 + l;
        for (Index t = 0; t < T[l]; ++t)
          for (Index p = 0; p < d; ++p) dst[4 * (t * d + p)] = x(t, p);
        for (Index t = T[l]; t < tmax; ++t)
          for (Index p = 0; p < d; ++p) dst[4 * (t * d + p)] = 0.0;
      }
    if (reuse && same_range) states = reuse->changed.data();
    kernels::emissions_lanes_avx2(x4, tmax, d, k, c.full, ws.lanes.par4, range, lb4_out, states);
    return tmax;
  }
  // full covariances beyond 16 dimensions: sequence by sequence with the per-sequence kernels, over each frame's live
  // states (from a multiple of 4: the kernel's chunks), then interleaved (once the sequence is done: reading a frame's
  // densities right after the kernel's vector stores stalls on store forwarding)
  auto& range = ws.lanes.range;
  if (range.size() < static_cast<size_t>(2 * tmax)) range.resize(static_cast<size_t>(2 * tmax));
  for (int l = 0; l < 4; ++l) {
    const SeqView& x = seqs[first + static_cast<size_t>(std::min(l, n - 1))];
    const Index ld = ws.log_b.cols();
    for (Index t = 0; t < T[l]; ++t) {
      Index lo, hi;
      live_states(pm, k, e_lo, e_hi, T[l], t, lo, hi);
      hi = std::max(lo, hi);
      range[static_cast<size_t>(2 * t)] = lo;
      range[static_cast<size_t>(2 * t + 1)] = hi;
      if (l < n) log_emissions_frame(c, x.data() + t * x.outerStride(), lo / 4 * 4, hi, ws.log_b.data() + t * ld);
      // (a repeated lane reuses the densities still in ws.log_b)
    }
    double* dst = lb4.data() + l;
    for (Index t = 0; t < T[l]; ++t) {
      const double* src = ws.log_b.data() + t * ld;
      const Index lo = range[static_cast<size_t>(2 * t)], hi = range[static_cast<size_t>(2 * t + 1)];
      double* out = dst + 4 * t * k;
      Index j = 0;
      for (; j < lo; ++j) out[4 * j] = 0.0;
      for (; j < hi; ++j) out[4 * j] = src[j];
      for (; j < k; ++j) out[4 * j] = 0.0;
    }
    for (Index t = T[l]; t < tmax; ++t)
      for (Index j = 0; j < k; ++j) dst[4 * (t * k + j)] = 0.0;
  }
  return tmax;
}

// kernels::lanes_pay for the group of m sequences from `first`
bool lanes_pay(const SeqList& seqs, size_t first, int m, Index k) {
  Index tmax = 0, sum = 0;
  for (int l = 0; l < m; ++l) {
    const Index r = seqs[first + static_cast<size_t>(l)].rows();
    tmax = std::max(tmax, r);
    sum += r;
  }
  return kernels::lanes_pay(tmax, sum, k);
}

// ready the workspace and the lanes' scratch for sequences (as long as the longest); returns the kernels' work
double* begin_lanes(const GaussianHMM& model, const PreparedModel& pm, Workspace& ws, const SeqList& sequences) {
  const Index k = model.n_states();
  Index max_len = 0;
  for (const auto& s : sequences) max_len = std::max(max_len, s.rows());
  ws.reserve(pm, max_len);
  if (!pm.emission.full || model.n_dims() <= 16) replicate(ws.lanes, pm.emission, k);
  return lane_work(ws.lanes, k);
}

}  // namespace

void forward_log_likelihoods(const GaussianHMM& model, const PreparedModel& pm, Workspace& ws, const SeqList& sequences,
                             double* out, Index stride, Algorithm algorithm, Kernels kernels) {
  pm.check(model);
  const size_t n = sequences.size();
  size_t done = 0;
  if (lockstep(pm, kernels)) {
    const Index k = model.n_states();
    double* work = begin_lanes(model, pm, ws, sequences);
    // alphas as mantissa and binary exponent per state (no exp/log chain) unless a probability of the band or of
    // the start is below 1e-300 (then the log domain, which takes any)
    auto& as = ws.lanes.a_stay;
    auto& am = ws.lanes.a_move;
    as.resize(static_cast<size_t>(k));
    am.resize(static_cast<size_t>(k));
    bool exponents = true;
    auto usable = [](double p) { return p == 0.0 || (p >= 1e-300 && p <= 1.0); };
    for (Index j = 0; j < k; ++j) {
      as[static_cast<size_t>(j)] = pm.band_in(0, j);
      am[static_cast<size_t>(j)] = pm.band_in(1, j);
      exponents = exponents && usable(pm.band_in(0, j)) && usable(pm.band_in(1, j)) && usable(model.startprob(j));
    }
    // groups of four; a group of two or three still beats as many single passes (measured), one does not
    for (; done + 2 <= n; done += 4) {
      const int m = static_cast<int>(std::min<size_t>(4, n - done));
      if (!lanes_pay(sequences, done, m, k)) {
        for (int l = 0; l < m; ++l)
          out[static_cast<Index>(done + static_cast<size_t>(l)) * stride] =
              forward_log_likelihood(model, pm, ws, sequences[done + static_cast<size_t>(l)], algorithm, kernels);
        continue;
      }
      Index T[4];
      double* lb4 = nullptr;
      const Index tmax = interleave(model, pm, ws, sequences, done, m, T, lb4);
      double ll[4];
      if (ws.lanes.split.size() < static_cast<size_t>(8 * tmax * k))
        ws.lanes.split.resize(static_cast<size_t>(8 * tmax * k));
      if (!exponents ||
          !kernels::scaled_forward_ltr2_lanes_avx2(lb4, T, k, model.startprob.data(), model.topology.end.data(),
                                                   ws.lanes.a_stay.data(), ws.lanes.a_move.data(), work,
                                                   ws.lanes.split.data(), ll))
        kernels::log_forward_ltr2_lanes_avx2(lb4, T, k, pm.log_startprob.data(), pm.log_end.data(), pm.log_band.data(),
                                             pm.log_band.cols(), work, ll);
      for (int l = 0; l < m; ++l) {
        const size_t i = done + static_cast<size_t>(l);
        // a NaN (densities outside the double range): the per-sequence pass reports it with its remedy
        out[static_cast<Index>(i) * stride] =
            std::isnan(ll[l]) ? forward_log_likelihood(model, pm, ws, sequences[i], algorithm, kernels) : ll[l];
      }
    }
    done = std::min(done, n);
  }
  for (; done < n; ++done)
    out[static_cast<Index>(done) * stride] = forward_log_likelihood(model, pm, ws, sequences[done], algorithm, kernels);
}

void viterbi_paths(const GaussianHMM& model, const PreparedModel& pm, Workspace& ws, const SeqList& sequences,
                   std::vector<VectorI>& paths, std::vector<double>* log_probs, DensityReuse* reuse, Kernels kernels) {
  pm.check(model);
  const size_t n = sequences.size();
  if (paths.size() != n) paths.resize(n);
  if (log_probs) log_probs->resize(n);
  size_t done = 0;
  if (lockstep(pm, kernels)) {
    const Index k = model.n_states(), d = model.n_dims();
    double* work = begin_lanes(model, pm, ws, sequences);
    double* last4 = work + 4 * k;
    if (reuse && pm.emission.full && d > 16) reuse = nullptr;  // (that path interleaves sequence by sequence)
    if (reuse && reuse->filled && reuse->changed.size() != static_cast<size_t>(k)) reuse->filled = false;
    if (reuse && !reuse->filled) {
      // each group of the loop below keeps its own longest length of frames (not the longest of all: one long
      // sequence among short ones would make every group that long), and a lone last sequence none
      reuse->frames_before.assign(n / 4 + 1, 0);
      size_t frames = 0;
      for (size_t g0 = 0; g0 + 2 <= n; g0 += 4) {
        reuse->frames_before[g0 / 4] = frames;
        if (!lanes_pay(sequences, g0, static_cast<int>(std::min<size_t>(4, n - g0)), k)) continue;
        Index tmax = 0;
        for (size_t s = g0; s < std::min(n, g0 + 4); ++s) tmax = std::max(tmax, sequences[s].rows());
        frames += static_cast<size_t>(tmax);
      }
      reuse->stride_x = 4 * d;
      reuse->stride_range = 2;
      reuse->stride_lb = 4 * k;
      reuse->x4.resize(frames * static_cast<size_t>(reuse->stride_x));
      reuse->range.resize(frames * static_cast<size_t>(reuse->stride_range));
      reuse->lb4.resize(frames * static_cast<size_t>(reuse->stride_lb));
    }
    for (; done + 2 <= n; done += 4) {
      const int m = static_cast<int>(std::min<size_t>(4, n - done));
      if (!lanes_pay(sequences, done, m, k)) {  // (its own pass; kept densities are not used)
        for (int l = 0; l < m; ++l) {
          const size_t s = done + static_cast<size_t>(l);
          const double lp = viterbi(model, pm, ws, sequences[s], paths[s], kernels);
          if (log_probs) (*log_probs)[s] = lp;
        }
        continue;
      }
      Index T[4];
      double* lb4 = nullptr;
      const Index tmax = interleave(model, pm, ws, sequences, done, m, T, lb4, reuse, done / 4);
      auto& moves = ws.lanes.moves;
      if (moves.size() < static_cast<size_t>(tmax * k)) moves.resize(static_cast<size_t>(tmax * k));
      kernels::viterbi_ltr2_lanes_avx2(lb4, T, k, pm.log_startprob.data(), pm.log_band.data(), pm.log_band.cols(), work,
                                       moves.data(), last4);
      for (int l = 0; l < m; ++l) {
        const size_t s = done + static_cast<size_t>(l);
        VectorI& path = paths[s];
        const Index len = T[l];
        if (path.size() != len) path.resize(len);
        // termination over the allowed end states (Rabiner (1989) eq. 34), then backtracking (eq. 35), as
        // viterbi_from_log_b
        double best = kNegInf;
        Index last = -1;
        for (Index i = 0; i < k; ++i) {
          const double v = last4[4 * i + l] + pm.log_end(i);
          if (v > best) {
            best = v;
            last = i;
          }
        }
        if (last < 0) {
          path.setConstant(-1);
        } else {
          path(len - 1) = last;
          for (Index t = len - 1; t > 0; --t)
            path(t - 1) = path(t) - ((moves[static_cast<size_t>(t * k + path(t))] >> l) & 1);
        }
        if (log_probs) (*log_probs)[s] = last < 0 ? kNegInf : best;
      }
    }
    if (reuse) {
      reuse->filled = true;
      reuse->changed.assign(static_cast<size_t>(k), 0);
    }
    done = std::min(done, n);
  }
  for (; done < n; ++done) {
    const double lp = viterbi(model, pm, ws, sequences[done], paths[done], kernels);
    if (log_probs) (*log_probs)[done] = lp;
  }
}

}  // namespace hmmotion::hmm
