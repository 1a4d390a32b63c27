// Seeded random numbers. The same seed gives the same stream on every platform: the engine is
// std::mt19937_64 (fully specified by the standard) and the distributions below are our own, because the
// standard library's distributions differ between implementations.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

#include "hmmotion/core/types.hpp"

namespace hmmotion {

class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0) : engine_(seed) {}
  void seed(std::uint64_t s) {
    engine_.seed(s);
    has_spare_ = false;
  }
  /// Uniform on [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * (1.0 / 9007199254740992.0); }
  /// Standard normal (Marsaglia polar method, deterministic given the engine).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u, v, s;
    do {
      u = 2.0 * uniform() - 1.0;
      v = 2.0 * uniform() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double f = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * f;
    has_spare_ = true;
    return u * f;
  }
  /// Index drawn from unnormalised non-negative weights p (size n); p must have a positive sum.
  template <typename Derived>
  Index categorical(const Eigen::MatrixBase<Derived>& p) {
    const double total = p.sum();
    double u = uniform() * total;
    const Index n = p.size();
    for (Index i = 0; i < n; ++i) {
      u -= p(i);
      if (u < 0.0) return i;
    }
    for (Index i = n - 1; i >= 0; --i)
      if (p(i) > 0.0) return i;
    return n - 1;
  }
  std::uint64_t next_u64() { return engine_(); }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace hmmotion
