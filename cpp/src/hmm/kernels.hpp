// Raw-array kernels of the banded E-step (emissions of a range of states, posterior-weighted moments), in
// an AVX2+FMA build chosen at run time (cpp/src/hmm/kernels_avx2.cpp, compiled for AVX2 by target
// attributes only, no Eigen types: the pattern of core/fast_exp.cpp, so the Eigen alignment ABI shared
// with Pinocchio's wheel is unaffected). Rows are padded with zeros to a stride `ld`, a multiple of 4.
#pragma once

#include "hmmotion/core/types.hpp"

namespace hmmotion::hmm::kernels {

/// Row stride padded to a multiple of 4 doubles.
constexpr Index padded(Index n) { return (n + 3) / 4 * 4; }

/// out[i] = ln[i] - sum_j (x_j - mu(i, j))^2 hp(i, j) for i in [k0, k1); x, and rows of mu and hp (stride
/// ld), zero-padded.
void diag_emissions_avx2(const double* x, const double* mu, const double* hp, const double* ln, Index ld, Index k0,
                         Index k1, double* out);

/// out[i] = ln[i] - |z|^2 / 2 with z_q = sum_{p <= q} (x_p - mu(i, p)) U_i(p, q), U_i stored as d rows of stride
/// ld at u + i d ld (zero below the diagonal and in the padding). Needs ld <= 16.
void full_emissions_avx2(const double* x, const double* mu, const double* u, const double* ln, Index d, Index ld,
                         Index k0, Index k1, double* out);

/// For k in [lo, hi) with w g[k] != 0: occ[k] += w g[k], m(k, :) += w g[k] v (rows of stride ld, v padded).
void moments_avx2(const double* v, Index ld, Index lo, Index hi, const double* g, double w, double* occ, double* m);

}  // namespace hmmotion::hmm::kernels
