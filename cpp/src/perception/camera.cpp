// Pinhole cameras and midpoint triangulation (perception/camera.hpp).
#include "hmmotion/perception/camera.hpp"

#include <Eigen/LU>
#include <cmath>
#include <limits>
#include <string>

#include "hmmotion/core/error.hpp"

namespace hmmotion::perception {

void Camera::validate(const char* arg) const {
  const std::string a(arg);
  HMMOTION_CHECK_ARG(width > 0 && height > 0, a + ".width", "expected a positive image size, got ", width, " x ",
                     height);
  HMMOTION_CHECK_ARG(std::isfinite(fx) && std::isfinite(fy) && fx > 0 && fy > 0, a + ".fx",
                     "expected positive finite focal lengths, got ", fx, ", ", fy);
  HMMOTION_CHECK_ARG(std::isfinite(cx) && std::isfinite(cy), a + ".cx", "expected a finite principal point");
  HMMOTION_CHECK_ARG(R.allFinite() && t.allFinite(), a + ".R", "expected finite extrinsics");
  HMMOTION_CHECK_ARG((R * R.transpose() - Matrix3::Identity()).cwiseAbs().maxCoeff() < 1e-6 && R.determinant() > 0,
                     a + ".R", "expected a rotation matrix (orthonormal, det +1)");
}

Vector3 Camera::ray(double u, double v) const {
  const Vector3 d((u - cx) / fx, (v - cy) / fy, 1.0);
  return (R.transpose() * d).normalized();
}

void StereoCalibration::validate() const {
  left.validate("calibration.left");
  right.validate("calibration.right");
  HMMOTION_CHECK_ARG(left.width == right.width && left.height == right.height, "calibration",
                     "expected two cameras of the same image size, got ", left.width, " x ", left.height, " and ",
                     right.width, " x ", right.height);
  HMMOTION_CHECK_ARG((left.center() - right.center()).norm() > 1e-6, "calibration",
                     "the two optical centres coincide: no baseline to triangulate over");
}

Vector3 triangulate(const StereoCalibration& calib, double ul, double vl, double ur, double vr, double* gap) {
  const Vector3 o1 = calib.left.center(), o2 = calib.right.center();
  const Vector3 d1 = calib.left.ray(ul, vl), d2 = calib.right.ray(ur, vr);
  // closest points o1 + s d1, o2 + r d2 of the two rays (unit directions)
  const Vector3 w0 = o1 - o2;
  const double b = d1.dot(d2), d = d1.dot(w0), e = d2.dot(w0);
  const double den = 1.0 - b * b;
  if (den < 1e-12) {
    if (gap) *gap = std::numeric_limits<double>::infinity();
    return Vector3::Zero();
  }
  const double s = (b * e - d) / den, r = (e - b * d) / den;
  const Vector3 p1 = o1 + s * d1, p2 = o2 + r * d2;
  if (gap) *gap = (p1 - p2).norm();
  return 0.5 * (p1 + p2);
}

}  // namespace hmmotion::perception
