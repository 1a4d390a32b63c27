#include "hmmotion/hmm/viterbi.hpp"

#include "hmmotion/core/logsumexp.hpp"
#include "hmmotion/hmm/emission.hpp"
#include "hmmotion/hmm/reference.hpp"
#include "simd/kernels.hpp"

namespace hmmotion::hmm {

namespace {
// viterbi_from_log_b on a checked PreparedModel and a reserved workspace
double viterbi_on_log_b(const GaussianHMM& model, const PreparedModel& pm, Workspace& ws, Index T, VectorI& path,
                        Kernels kernels) {
  const Index k = model.n_states();
  if (path.size() != T) path.resize(T);
  auto& delta = ws.alpha;  // reuse the forward buffer
  // delta_0 = log pi + log b_0 (Rabiner (1989) eq. 32a)
  delta.row(0) = pm.log_startprob.transpose() + ws.log_b.row(0);
  ws.psi.row(0).setConstant(-1);
  if (pm.banded && pm.band_lo == 0 && pm.band_in.rows() == 2 && k <= 64 && T > 1 && use_avx2(kernels)) {
    // left-to-right without skips: the recursion vectorised over states (same maxima, same tie rule)
    kernels::viterbi_ltr2_avx2(ws.log_b.data(), ws.log_b.cols(), T, k, delta.data(), pm.log_band.data(),
                               pm.log_band.cols(), ws.psi.data(), ws.psi.cols(), delta.data() + (T - 1) * delta.cols());
  } else if (pm.banded) {
    // banded transitions: the candidates of state j are i = j - o for the band's diagonals o, visited in
    // increasing i so that ties go to the smallest i as in the edge-list loop below
    const Index width = pm.band_in.rows(), blo = pm.band_lo, ld = delta.cols();
    const double* lt = pm.log_transmat.data();  // column-major: log a_ij at i + j k
    for (Index t = 1; t < T; ++t) {
      const double* dp = delta.data() + (t - 1) * ld;
      double* dn = delta.data() + t * ld;
      const double* lb = ws.log_b.data() + t * ws.log_b.cols();
      int* ps = ws.psi.data() + t * ws.psi.cols();
      for (Index j = 0; j < k; ++j) {
        double best = kNegInf;
        Index arg = -1;
        for (Index w = width - 1; w >= 0; --w) {
          const Index i = j - (w - blo);
          if (i < 0 || i >= k) continue;
          const double v = dp[i] + lt[i + j * k];
          if (v > best) {
            best = v;
            arg = i;
          }
        }
        dn[j] = best + lb[j];
        ps[j] = static_cast<int>(arg);
      }
    }
  } else {
    for (Index t = 1; t < T; ++t) {
      // delta_t(j) = max_i [delta_{t-1}(i) + log a_ij] + log b_t(j) (Rabiner (1989) eq. 33a); psi keeps the argmax (eq.
      // 33b)
      for (Index j = 0; j < k; ++j) {
        double best = kNegInf;
        Index arg = -1;
        for (Index e = pm.in_offsets[j]; e < pm.in_offsets[j + 1]; ++e) {
          const double v = delta(t - 1, pm.in_from[e]) + pm.in_logp[e];
          if (v > best) {
            best = v;
            arg = pm.in_from[e];
          }
        }
        delta(t, j) = best + ws.log_b(t, j);
        ws.psi(t, j) = static_cast<int>(arg);
      }
    }
  }
  // termination over the allowed end states (Rabiner (1989) eq. 34), then backtracking (eq. 35)
  double best = kNegInf;
  Index last = -1;
  for (Index i = 0; i < k; ++i) {
    const double v = delta(T - 1, i) + pm.log_end(i);
    if (v > best) {
      best = v;
      last = i;
    }
  }
  if (last < 0) {
    path.setConstant(-1);
    return kNegInf;
  }
  path(T - 1) = last;
  for (Index t = T - 1; t > 0; --t) path(t - 1) = ws.psi(t, path(t));
  return best;
}

}  // namespace

double viterbi_from_log_b(const GaussianHMM& model, const PreparedModel& pm, Workspace& ws, Index T, VectorI& path,
                          Kernels kernels) {
  pm.check(model);
  ws.reserve(pm, T);
  return viterbi_on_log_b(model, pm, ws, T, path, kernels);
}

double viterbi(const GaussianHMM& model, const PreparedModel& pm, Workspace& ws, const Eigen::Ref<const MatrixR>& x,
               VectorI& path, Kernels kernels) {
  pm.check(model);
  if (kernels == Kernels::Reference) return reference::viterbi(model, x, path);
  ws.reserve(pm, x.rows());
  log_emissions(model, pm.emission, x, ws.log_b, kernels);
  return viterbi_on_log_b(model, pm, ws, x.rows(), path, kernels);
}

}  // namespace hmmotion::hmm
