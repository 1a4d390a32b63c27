// Log-sum-exp without overflow or underflow.
#pragma once

#include <cmath>
#include <limits>

#include "hmmotion/core/types.hpp"

namespace hmmotion {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

/// log(sum(exp(v))) for any Eigen expression; -inf when every entry is -inf.
template <typename Derived>
double logsumexp(const Eigen::DenseBase<Derived>& v) {
  const double m = v.maxCoeff();
  if (!std::isfinite(m)) return m;
  return m + std::log((v.derived().array() - m).exp().sum());
}

/// log(exp(a) + exp(b)).
inline double logaddexp(double a, double b) {
  if (a == kNegInf) return b;
  if (b == kNegInf) return a;
  return a > b ? a + std::log1p(std::exp(b - a)) : b + std::log1p(std::exp(a - b));
}

}  // namespace hmmotion
