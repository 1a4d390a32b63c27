// Key points and interpolation through them (cpp/include/hmmotion/trajectory/key_points.hpp).
#include "hmmotion/trajectory/key_points.hpp"

#include <algorithm>
#include <cmath>

#include "hmmotion/core/check.hpp"
#include "hmmotion/core/error.hpp"

namespace hmmotion::trajectory {

KeyPoints detect_key_points(const Eigen::Ref<const MatrixR>& y, double dt, const KeyPointSettings& st) {
  const Index T = y.rows();
  HMMOTION_CHECK_ARG(T >= 2, "y", "expected at least 2 samples, got ", T);
  check_finite(y, "y");
  HMMOTION_CHECK_ARG(std::isfinite(dt) && dt > 0, "dt", "expected a sample interval > 0, got ", dt);
  HMMOTION_CHECK_ARG(st.velocity_fraction > 0 && st.velocity_fraction <= 1, "velocity_fraction",
                     "expected a fraction in (0, 1], got ", st.velocity_fraction);
  HMMOTION_CHECK_ARG(st.angle_deg > 0 && st.angle_deg < 180, "angle_deg", "expected an angle in (0, 180), got ",
                     st.angle_deg);
  HMMOTION_CHECK_ARG(st.window >= 1, "window", "expected at least 1 sample, got ", st.window);
  HMMOTION_CHECK_ARG(st.min_separation >= 1, "min_separation", "expected at least 1 sample, got ", st.min_separation);
  Vector v(T);
  for (Index s = 0; s < T; ++s) {
    const Index a = std::max<Index>(0, s - 1), b = std::min<Index>(T - 1, s + 1);
    v(s) = (y.row(b) - y.row(a)).norm() / (static_cast<double>(b - a) * dt);
  }
  const double vmax = v.maxCoeff();
  const Index w = st.window;
  Vector angle = Vector::Zero(T);
  for (Index s = w; s + w < T; ++s) {
    const Vector in = (y.row(s) - y.row(s - w)).transpose(), out = (y.row(s + w) - y.row(s)).transpose();
    const double ni = in.norm(), no = out.norm();
    if (ni > 0 && no > 0)
      angle(s) = std::acos(std::clamp(in.dot(out) / (ni * no), -1.0, 1.0)) * (180.0 / 3.14159265358979323846);
  }
  std::vector<int> kind(static_cast<size_t>(T), 0);
  kind[0] |= kStart;
  kind[T - 1] |= kEnd;
  // the first sample of a plateau that is the extreme of its +-window neighbourhood
  for (Index s = 1; s + 1 < T; ++s) {
    const Index a = std::max<Index>(0, s - w), b = std::min<Index>(T - 1, s + w), len = b - a + 1;
    const bool first_min = (s == a || v.segment(a, s - a).minCoeff() > v(s));
    if (vmax > 0 && v(s) < st.velocity_fraction * vmax && v(s) <= v.segment(a, len).minCoeff() && first_min)
      kind[s] |= kVelocityMinimum;
    const bool first_max = (s == a || angle.segment(a, s - a).maxCoeff() < angle(s));
    if (angle(s) > st.angle_deg && angle(s) >= angle.segment(a, len).maxCoeff() && first_max)
      kind[s] |= kDirectionChange;
  }
  KeyPoints kp;
  for (Index s = 0; s < T; ++s) {
    if (kind[s] == 0) continue;
    if (!kp.index.empty() && s - kp.index.back() < st.min_separation && s != T - 1) continue;
    if (s == T - 1 && !kp.index.empty() && s - kp.index.back() < st.min_separation && kp.index.back() != 0) {
      kp.index.back() = s;  // the end replaces a key point just before it
      kp.kind.back() = kind[s];
      continue;
    }
    kp.index.push_back(s);
    kp.kind.push_back(kind[s]);
  }
  return kp;
}

MatrixR key_point_sequence(const Eigen::Ref<const MatrixR>& y, const KeyPoints& kp) {
  const Index D = y.cols(), T = y.rows();
  MatrixR out(static_cast<Index>(kp.index.size()), D + 1);
  for (Index j = 0; j < out.rows(); ++j) {
    const Index s = kp.index[j];
    HMMOTION_CHECK_ARG(s >= 0 && s < T, "kp", "key point index ", s, " outside [0, ", T, ")");
    out.row(j).head(D) = y.row(s);
    out(j, D) = T > 1 ? static_cast<double>(s) / static_cast<double>(T - 1) : 0.0;
  }
  return out;
}

MatrixR interpolate_through(const MatrixR& p, const Vector& t, Index n_out) {
  const Index n = p.rows(), D = p.cols();
  HMMOTION_CHECK_ARG(n >= 2 && t.size() == n, "points", "expected at least 2 points with one time each, got ", n,
                     " points and ", t.size(), " times");
  for (Index j = 1; j < n; ++j)
    HMMOTION_CHECK_ARG(t(j) > t(j - 1), "times", "expected increasing times, got ", t(j - 1), " then ", t(j));
  HMMOTION_CHECK_ARG(n_out >= 2, "n_out", "expected at least 2 samples, got ", n_out);
  // Fritsch-Carlson tangents per dimension
  MatrixR m(n, D);
  for (Index d = 0; d < D; ++d) {
    Vector delta(n - 1);
    for (Index j = 0; j + 1 < n; ++j) delta(j) = (p(j + 1, d) - p(j, d)) / (t(j + 1) - t(j));
    m(0, d) = delta(0);
    m(n - 1, d) = delta(n - 2);
    for (Index j = 1; j + 1 < n; ++j) m(j, d) = delta(j - 1) * delta(j) <= 0 ? 0.0 : 0.5 * (delta(j - 1) + delta(j));
    for (Index j = 0; j + 1 < n; ++j) {
      if (delta(j) == 0) {
        m(j, d) = m(j + 1, d) = 0;
        continue;
      }
      const double a = m(j, d) / delta(j), b = m(j + 1, d) / delta(j), r = a * a + b * b;
      if (r > 9) {
        const double tau = 3 / std::sqrt(r);
        m(j, d) = tau * a * delta(j);
        m(j + 1, d) = tau * b * delta(j);
      }
    }
  }
  MatrixR out(n_out, D);
  Index j = 0;
  for (Index s = 0; s < n_out; ++s) {
    const double u = t(0) + (t(n - 1) - t(0)) * static_cast<double>(s) / static_cast<double>(n_out - 1);
    while (j + 2 < n && u > t(j + 1)) ++j;
    const double h = t(j + 1) - t(j), x = std::clamp((u - t(j)) / h, 0.0, 1.0), x2 = x * x, x3 = x2 * x;
    const double h00 = 2 * x3 - 3 * x2 + 1, h10 = x3 - 2 * x2 + x, h01 = -2 * x3 + 3 * x2, h11 = x3 - x2;
    out.row(s) = h00 * p.row(j) + h10 * h * m.row(j) + h01 * p.row(j + 1) + h11 * h * m.row(j + 1);
  }
  out.row(0) = p.row(0);
  out.row(n_out - 1) = p.row(n - 1);
  return out;
}

}  // namespace hmmotion::trajectory
