// Dense reference solutions for the trajectory tests: W as a full matrix and MLPG as a dense KKT solve.
// Only for small T; the library itself never forms these matrices.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "hmmotion/core/rng.hpp"
#include "hmmotion/trajectory/mlpg.hpp"

namespace hmmotion::trajectory::testing {

/// Dense W, (T J D) x (T D): row t J D + j D + d is window j at frame t on dimension d; unknown s D + d.
inline Matrix dense_w(const DeltaWindows& w, Index T, Index D) {
  const Index J = w.size();
  Matrix W = Matrix::Zero(T * J * D, T * D);
  for (Index t = 0; t < T; ++t)
    for (Index j = 0; j < J; ++j) {
      const Index h = w.half_width(j);
      for (Index i = -h; i <= h; ++i)
        for (Index d = 0; d < D; ++d) W(t * J * D + j * D + d, clamp_frame(t + i, T) * D + d) += w.scaled(j)[i + h];
    }
  return W;
}

/// argmin (o - W c)' P (o - W c) subject to the constraints, by a dense KKT system (full-pivot LU).
/// `means`: T x (D J); `frame_precisions`: T blocks of (D J) x (D J). Returns T x D.
inline MatrixR dense_mlpg(const DeltaWindows& w, const MatrixR& means, const std::vector<Matrix>& frame_precisions,
                          const std::vector<PointConstraint>& constraints) {
  const Index T = means.rows(), J = w.size(), D = means.cols() / J, DJ = D * J, n = T * D;
  const Matrix W = dense_w(w, T, D);
  Matrix P = Matrix::Zero(T * DJ, T * DJ);
  Vector o(T * DJ);
  for (Index t = 0; t < T; ++t) {
    P.block(t * DJ, t * DJ, DJ, DJ) = frame_precisions[t];
    o.segment(t * DJ, DJ) = means.row(t).transpose();
  }
  const Index m = static_cast<Index>(constraints.size()) * D;
  Matrix K = Matrix::Zero(n + m, n + m);
  Vector r = Vector::Zero(n + m);
  K.topLeftCorner(n, n) = W.transpose() * P * W;
  r.head(n) = W.transpose() * P * o;
  for (size_t k = 0; k < constraints.size(); ++k) {
    const Index f = constraints[k].frame < 0 ? T + constraints[k].frame : constraints[k].frame;
    for (Index d = 0; d < D; ++d) {
      const Index row = n + static_cast<Index>(k) * D + d;
      K(row, f * D + d) = K(f * D + d, row) = 1.0;
      r(row) = constraints[k].value(d);
    }
  }
  const Vector x = K.fullPivLu().solve(r);
  MatrixR c(T, D);
  for (Index t = 0; t < T; ++t) c.row(t) = x.segment(t * D, D).transpose();
  return c;
}

/// Diagonal precisions T x (D J) as (D J) x (D J) blocks.
inline std::vector<Matrix> diag_blocks(const MatrixR& precisions) {
  std::vector<Matrix> out;
  for (Index t = 0; t < precisions.rows(); ++t) out.push_back(precisions.row(t).transpose().asDiagonal());
  return out;
}

inline MatrixR random_matrix(Rng& rng, Index rows, Index cols, double lo = -1.0, double hi = 1.0) {
  MatrixR m(rows, cols);
  for (Index i = 0; i < m.size(); ++i) m.data()[i] = lo + (hi - lo) * rng.uniform();
  return m;
}

}  // namespace hmmotion::trajectory::testing
