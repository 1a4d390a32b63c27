#include "hmmotion/trajectory/resample.hpp"

#include <cmath>

#include "hmmotion/core/check.hpp"
#include "hmmotion/core/error.hpp"
#include "hmmotion/core/limits.hpp"

namespace hmmotion::trajectory {

MatrixR resample(const Eigen::Ref<const MatrixR>& x, Index n) {
  HMMOTION_CHECK_ARG(x.rows() >= 1, "x", "expected at least one frame, got ", x.rows());
  HMMOTION_CHECK_ARG(n >= 1, "n", "expected at least one output frame, got ", n);
  check_finite(x, "x");
  const Index T = x.rows();
  check_allocation("n", static_cast<double>(n), 8.0 * static_cast<double>(x.cols()), "output frames");
  MatrixR out(n, x.cols());
  if (n == 1 || T == 1) return x.row(0).replicate(n, 1);
  const double step = static_cast<double>(T - 1) / static_cast<double>(n - 1);
  for (Index k = 0; k < n; ++k) {
    const double u = k * step;
    Index i = static_cast<Index>(std::floor(u));
    if (i >= T - 1) i = T - 2;
    const double f = u - static_cast<double>(i);
    out.row(k) = (1.0 - f) * x.row(i) + f * x.row(i + 1);
  }
  out.row(n - 1) = x.row(T - 1);  // exact end point, free of rounding in k * step
  return out;
}

double generation_error(const Eigen::Ref<const MatrixR>& y, const Eigen::Ref<const MatrixR>& y_hat) {
  HMMOTION_CHECK_ARG(y.rows() >= 1, "y", "expected at least one frame, got ", y.rows());
  HMMOTION_CHECK_ARG(y_hat.cols() == y.cols(), "y_hat", "expected ", y.cols(), " columns like y, got ", y_hat.cols());
  check_finite(y, "y");
  const MatrixR r = resample(y_hat, y.rows());
  return (y - r).rowwise().norm().mean();
}

}  // namespace hmmotion::trajectory
