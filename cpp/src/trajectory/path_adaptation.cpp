// Adaptation relative to the linear start-end path (cpp/include/hmmotion/trajectory/path_adaptation.hpp).
#include "hmmotion/trajectory/path_adaptation.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "hmmotion/core/check.hpp"
#include "hmmotion/core/error.hpp"
#include "hmmotion/trajectory/resample.hpp"

namespace hmmotion::trajectory {

Matrix frame_of_direction(const Vector& u) {
  const Index D = u.size();
  HMMOTION_CHECK_ARG(D == 2 || D == 3, "u", "expected a 2-D or 3-D direction, got ", D, " dimensions");
  HMMOTION_CHECK_ARG(std::abs(u.norm() - 1.0) < 1e-9, "u", "expected a unit vector, got norm ", u.norm());
  Matrix R(D, D);
  if (D == 2) {
    R << u(0), -u(1), u(1), u(0);
    return R;
  }
  // Rodrigues: the rotation about e_1 x u by the angle between them; R e_1 = u
  const Eigen::Vector3d e1(1, 0, 0), v(u(0), u(1), u(2));
  const Eigen::Vector3d axis = e1.cross(v);
  const double s = axis.norm(), c = e1.dot(v);
  if (s < 1e-12) {
    R.setIdentity();
    if (c < 0) R.diagonal() << -1, -1, 1;  // pi about e_3
    return R;
  }
  const Eigen::Vector3d k = axis / s;
  Eigen::Matrix3d K;
  K << 0, -k(2), k(1), k(2), 0, -k(0), -k(1), k(0), 0;
  R = Eigen::Matrix3d::Identity() + s * K + (1 - c) * K * K;
  return R;
}

namespace {

double profile(ReferencePath p, double t) {
  if (p == ReferencePath::Linear) return t;
  const double t3 = t * t * t;
  return t3 * (10.0 - 15.0 * t + 6.0 * t * t);
}

}  // namespace

PathAdaptation::PathAdaptation(const SeqList& demos, const PathAdaptationSettings& settings) : settings_(settings) {
  HMMOTION_CHECK_ARG(settings.n_samples >= 2, "n_samples", "expected at least 2 samples, got ", settings.n_samples);
  HMMOTION_CHECK_ARG(!demos.empty(), "demonstrations", "expected at least one demonstration");
  dim_ = demos[0].cols();
  HMMOTION_CHECK_ARG(dim_ == 2 || dim_ == 3, "demonstrations", "expected 2-D or 3-D positions, got ", dim_, " columns");
  delta_ = MatrixR::Zero(settings.n_samples, dim_);
  for (size_t i = 0; i < demos.size(); ++i) {
    HMMOTION_CHECK_ARG(demos[i].cols() == dim_ && demos[i].rows() >= 2, "demonstrations",
                       detail::concat("expected at least 2 samples of ", dim_, " columns in demonstration ", i));
    check_finite(demos[i], "demonstrations");
    delta_ += normalise(demos[i]);
  }
  delta_ /= static_cast<double>(demos.size());
  delta_ -= reference();
}

PathAdaptation PathAdaptation::from_difference(const MatrixR& difference, const PathAdaptationSettings& settings) {
  HMMOTION_CHECK_ARG(difference.rows() >= 2 && (difference.cols() == 2 || difference.cols() == 3), "difference",
                     "expected n_samples >= 2 rows of 2 or 3 columns, got ", difference.rows(), " x ",
                     difference.cols());
  check_finite(difference, "difference");
  PathAdaptation out;
  out.settings_ = settings;
  out.settings_.n_samples = difference.rows();
  out.dim_ = difference.cols();
  out.delta_ = difference;
  return out;
}

MatrixR PathAdaptation::reference() const {
  MatrixR r = MatrixR::Zero(settings_.n_samples, dim_);
  for (Index s = 0; s < r.rows(); ++s)
    r(s, 0) = profile(settings_.reference, static_cast<double>(s) / static_cast<double>(r.rows() - 1));
  return r;
}

MatrixR PathAdaptation::normalise(const SeqView& y) const {
  const Vector a = y.row(0).transpose(), b = y.row(y.rows() - 1).transpose();
  const double L = (b - a).norm();
  HMMOTION_CHECK_ARG(L > 0.0, "demonstrations", "expected a demonstration whose start and end differ");
  const Matrix R = frame_of_direction((b - a) / L);
  MatrixR z = resample(y, settings_.n_samples);
  for (Index s = 0; s < z.rows(); ++s) z.row(s) = (R.transpose() * (z.row(s).transpose() - a)).transpose() / L;
  z.row(0).setZero();  // exactly 0 and e_1 at the ends
  z.row(z.rows() - 1).setZero();
  z(z.rows() - 1, 0) = 1.0;
  return z;
}

MatrixR PathAdaptation::reproduce(const Vector& x_start, const Vector& x_end, Index n) const {
  HMMOTION_CHECK_ARG(x_start.size() == dim_, "x_start", "expected ", dim_, " values, got ", x_start.size());
  HMMOTION_CHECK_ARG(x_end.size() == dim_, "x_end", "expected ", dim_, " values, got ", x_end.size());
  check_finite(x_start, "x_start");
  check_finite(x_end, "x_end");
  HMMOTION_CHECK_ARG(n >= 2, "n", "expected at least 2 samples, got ", n);
  const double L = (x_end - x_start).norm();
  HMMOTION_CHECK_ARG(L > 0.0, "x_end", "expected an end different from the start");
  const Matrix R = frame_of_direction((x_end - x_start) / L);
  const MatrixR z = resample(reference() + delta_, n);
  MatrixR out(n, dim_);
  for (Index s = 0; s < n; ++s) out.row(s) = (x_start + L * (R * z.row(s).transpose())).transpose();
  out.row(0) = x_start.transpose();
  out.row(n - 1) = x_end.transpose();
  return out;
}

}  // namespace hmmotion::trajectory
