#include "hmmotion/hmm/init.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "hmmotion/core/error.hpp"
#include "hmmotion/core/interrupt.hpp"
#include "hmmotion/core/rng.hpp"
#include "hmmotion/hmm/batch.hpp"

namespace hmmotion::hmm {

namespace {

double mean_weight(const std::vector<double>& weights, size_t n) {
  if (weights.empty()) return 1.0;
  double s = 0.0;
  for (double w : weights) s += w;
  return s / static_cast<double>(n);
}

// global mean and floored variances as the fallback for states an alignment leaves empty
void set_global(GaussianHMM& model, const SeqList& sequences, const std::vector<double>& weights) {
  const Index d = model.n_dims();
  Vector mean = Vector::Zero(d);
  double n = 0.0;
  for (size_t i = 0; i < sequences.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    mean += w * sequences[i].colwise().sum().transpose();
    n += w * static_cast<double>(sequences[i].rows());
  }
  mean /= n;
  Matrix cov = Matrix::Zero(d, d);
  for (size_t i = 0; i < sequences.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    const MatrixR c = sequences[i].rowwise() - mean.transpose();
    cov.noalias() += w * (c.transpose() * c);
  }
  cov /= n;
  for (Index j = 0; j < d; ++j) cov(j, j) = std::max({cov(j, j), model.var_floor(j), 1e-12});
  if (model.covariance_type == CovarianceType::Full) floor_covariance(cov, model.var_floor);
  for (Index k = 0; k < model.n_states(); ++k) {
    model.means.row(k) = mean.transpose();
    if (model.covariance_type == CovarianceType::Diagonal)
      model.variances.row(k) = cov.diagonal().transpose();
    else
      model.covariances[static_cast<size_t>(k)] = cov;
  }
  model.touch();
}

// one frame's w x and w x x' (upper triangle, column-major (a, b) at a + b d) added to state sums f and c (the
// dimensions add_run does not cover)
inline void add_frame(const double* xt, double w, Index d, bool diag, double* f, double* q, double* c) {
  for (Index j = 0; j < d; ++j) f[j] += w * xt[j];
  if (diag) {
    for (Index j = 0; j < d; ++j) q[j] += w * (xt[j] * xt[j]);
  } else {
    for (Index b = 0; b < d; ++b)
      for (Index a = 0; a <= b; ++a) c[a + b * d] += w * (xt[a] * xt[b]);
  }
}

// the frames [t0, t1) of x, all aligned to state s, added to its sums: the run's sums in registers (fixed-size
// Eigen), then w times them into the statistics (one store per entry per run instead of per frame)
template <int DN>
inline void add_run(const SeqView& x, Index t0, Index t1, double w, bool diag, double* f, double* q, double* c) {
  using V = Eigen::Matrix<double, DN, 1>;
  using M = Eigen::Matrix<double, DN, DN>;
  // started from the run's first frame (zero-filled accumulators compiled to a slow `rep stos`)
  const Eigen::Map<const V> x0(x.data() + t0 * x.outerStride());
  V s1 = x0, s2 = x0.cwiseProduct(x0);
  M sx;
  if (!diag) sx.noalias() = x0 * x0.transpose();
  for (Index t = t0 + 1; t < t1; ++t) {
    const Eigen::Map<const V> xt(x.data() + t * x.outerStride());
    s1 += xt;
    if (diag)
      s2 += xt.cwiseProduct(xt);
    else
      sx.noalias() += xt * xt.transpose();
  }
  for (Index j = 0; j < DN; ++j) f[j] += w * s1(j);
  if (diag) {
    for (Index j = 0; j < DN; ++j) q[j] += w * s2(j);
  } else {
    for (Index b = 0; b < DN; ++b)
      for (Index a = 0; a <= b; ++a) c[a + b * DN] += w * sx(a, b);
  }
}

}  // namespace

void estimate_from_alignment(GaussianHMM& model, const SeqList& sequences, const std::vector<double>& weights,
                             const std::vector<VectorI>& paths, TrainWorkspace& ws) {
  Statistics& st = ws.stats;
  st.reset(model);
  // the sums of add_frame_moments with posterior 1 (seed 000 eqs. A.9-A.13 for a hard alignment), straight into
  // the statistics: w x and w x x' (upper triangle, mirrored at the end), the same sums to rounding without the
  // per-frame calls; for the common dimensions, run by run of frames aligned to one state
  const Index d = model.n_dims();
  const bool diag = model.covariance_type == CovarianceType::Diagonal;
  for (size_t n = 0; n < sequences.size(); ++n) {
    const double w = weights.empty() ? 1.0 : weights[n];
    if (w == 0.0) continue;
    const SeqView& x = sequences[n];
    const VectorI& p = paths[n];
    st.start(p(0)) += w;
    for (Index t0 = 0; t0 < x.rows();) {
      const Index s = p(t0);
      Index t1 = t0 + 1;
      while (t1 < x.rows() && p(t1) == s) ++t1;
      st.occupancy(s) += w * static_cast<double>(t1 - t0);
      double* f = st.first.data() + s * d;
      double* q = diag ? st.second_diag.data() + s * d : nullptr;
      double* c = diag ? nullptr : st.second_full[static_cast<size_t>(s)].data();
      switch (d) {
        case 2: add_run<2>(x, t0, t1, w, diag, f, q, c); break;
        case 3: add_run<3>(x, t0, t1, w, diag, f, q, c); break;
        case 6: add_run<6>(x, t0, t1, w, diag, f, q, c); break;
        default:
          for (Index t = t0; t < t1; ++t) add_frame(x.data() + t * x.outerStride(), w, d, diag, f, q, c);
      }
      // transitions: s -> s within the run, then s -> the next run's state
      if (model.topology.transitions(s, s) > 0) st.trans(s, s) += w * static_cast<double>(t1 - t0 - 1);
      if (t1 < x.rows() && model.topology.transitions(s, p(t1)) > 0) st.trans(s, p(t1)) += w;
      t0 = t1;
    }
  }
  if (!diag)
    for (auto& c : st.second_full)
      for (Index b = 0; b < d; ++b)
        for (Index a = b + 1; a < d; ++a) c(a, b) = c(b, a);
  // pseudo-counts keep every allowed transition and start state alive for Baum-Welch
  const double pseudo = 0.1 * mean_weight(weights, sequences.size());
  st.trans += pseudo * model.topology.transitions;
  st.start = st.start.cwiseProduct(model.topology.start) + pseudo * model.topology.start;
  TrainSettings all;
  m_step(model, st, all);
}

InitResult init_segmental(GaussianHMM& model, const SeqList& sequences, const std::vector<double>& weights,
                          int max_iter, TrainWorkspace& ws) {
  check_training_data(model, sequences, weights);
  const Index k = model.n_states();
  set_global(model, sequences, weights);
  // uniform segmentation: frame t of T goes to state floor(t K / T)
  std::vector<VectorI> paths(sequences.size()), next(sequences.size());
  for (size_t n = 0; n < sequences.size(); ++n) {
    const Index T = sequences[n].rows();
    paths[n].resize(T);
    for (Index t = 0; t < T; ++t) paths[n](t) = std::min<Index>(k - 1, (t * k) / T);
  }
  InitResult r;
  estimate_from_alignment(model, sequences, weights, paths, ws);
  Index max_len = 0;
  for (const auto& s : sequences) max_len = std::max(max_len, s.rows());
  std::vector<double> log_probs(sequences.size());
  // segmental k-means: Viterbi re-segmentation until the alignment stops changing; a state whose frames stayed
  // the same keeps its parameters bit for bit, so its densities are kept from the last pass (about half the
  // states of the LASA models in the later passes)
  DensityReuse& reuse = ws.viterbi_reuse;
  reuse.reset();
  const bool full = model.covariance_type == CovarianceType::Full;
  const Index d = model.n_dims();
  MatrixR kept_means;
  MatrixR kept_var;
  std::vector<Matrix> kept_cov;
  auto keep = [&]() {
    kept_means = model.means;
    if (full)
      kept_cov = model.covariances;
    else
      kept_var = model.variances;
  };
  auto mark_changed = [&]() {
    reuse.changed.assign(static_cast<size_t>(k), 0);
    for (Index j = 0; j < k; ++j) {
      bool same = std::memcmp(kept_means.row(j).data(), model.means.row(j).data(), sizeof(double) * d) == 0;
      if (full)
        same = same && std::memcmp(kept_cov[static_cast<size_t>(j)].data(),
                                   model.covariances[static_cast<size_t>(j)].data(), sizeof(double) * d * d) == 0;
      else
        same = same && std::memcmp(kept_var.row(j).data(), model.variances.row(j).data(), sizeof(double) * d) == 0;
      reuse.changed[static_cast<size_t>(j)] = same ? 0 : 1;
    }
  };
  for (int it = 0; it < max_iter; ++it) {
    poll_interrupt();
    ws.prepared.prepare(model);
    ws.fb.reserve(ws.prepared, max_len);
    bool changed = false;
    if (it > 0) mark_changed();
    viterbi_paths(model, ws.prepared, ws.fb, sequences, next, &log_probs,
                  &reuse);  // four sequences at a time where it can
    for (size_t n = 0; n < sequences.size(); ++n) {
      if (log_probs[n] == -std::numeric_limits<double>::infinity()) {
        next[n] = paths[n];  // keep the previous alignment for a sequence no path can emit
        continue;
      }
      if (next[n].size() != paths[n].size() || next[n] != paths[n]) changed = true;
    }
    ++r.n_iter;
    if (!changed) {
      r.converged = true;
      break;
    }
    std::swap(paths, next);
    keep();
    estimate_from_alignment(model, sequences, weights, paths, ws);
  }
  return r;
}

void init_random(GaussianHMM& model, const SeqList& sequences, const std::vector<double>& weights, std::uint64_t seed) {
  check_training_data(model, sequences, weights);
  Rng rng(seed);
  const Index k = model.n_states();
  set_global(model, sequences, weights);
  // means: frames drawn uniformly over all frames of all sequences
  Vector lengths(static_cast<Index>(sequences.size()));
  for (size_t n = 0; n < sequences.size(); ++n)
    lengths(static_cast<Index>(n)) = static_cast<double>(sequences[n].rows());
  for (Index i = 0; i < k; ++i) {
    const Index n = rng.categorical(lengths);
    const Index t = std::min<Index>(sequences[static_cast<size_t>(n)].rows() - 1,
                                    static_cast<Index>(rng.uniform() *
                                                       static_cast<double>(sequences[static_cast<size_t>(n)].rows())));
    model.means.row(i) = sequences[static_cast<size_t>(n)].row(t);
  }
  for (Index i = 0; i < k; ++i) {
    double s = 0.0;
    for (Index j = 0; j < k; ++j) {
      model.transmat(i, j) = model.topology.transitions(i, j) > 0 ? 0.1 + rng.uniform() : 0.0;
      s += model.transmat(i, j);
    }
    model.transmat.row(i) /= s;
  }
  double s = 0.0;
  for (Index i = 0; i < k; ++i) {
    model.startprob(i) = model.topology.start(i) > 0 ? 0.1 + rng.uniform() : 0.0;
    s += model.startprob(i);
  }
  model.startprob /= s;
  model.touch();
}

}  // namespace hmmotion::hmm
