// Calibrated pinhole cameras and stereo triangulation for seed 002 sec. 4.3.1's stereo motion capture.
//
// Convention (OpenCV's): a world point p has camera coordinates x = R p + t (x right, y down, z forward) and pixel
// coordinates u = fx x/z + cx, v = fy y/z + cy, continuous, with pixel (i, j) (column i, row j, row 0 at the top)
// covering [i, i+1) x [j, j+1). hmmotion.perception builds these from MuJoCo's cameras (docs/notes/perception.md).
#pragma once

#include <Eigen/Core>

#include "hmmotion/core/types.hpp"

namespace hmmotion::perception {

using Vector3 = Eigen::Vector3d;
using Matrix3 = Eigen::Matrix3d;

/// One calibrated camera: intrinsics (fx, fy, cx, cy in pixels), extrinsics (R, t: world -> camera) and image size.
struct Camera {
  int width = 0;   ///< image columns (pixels)
  int height = 0;  ///< image rows (pixels)
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;
  Matrix3 R = Matrix3::Identity();  ///< world -> camera rotation (3 x 3, orthonormal, det +1)
  Vector3 t = Vector3::Zero();      ///< world -> camera translation (3), m

  /// Throws InvalidArgument naming `arg` (e.g. "calibration.left") unless the size and focal lengths are positive,
  /// every value is finite and R is a rotation (to 1e-6).
  void validate(const char* arg) const;
  /// Pixel coordinates (u, v) of world point p (3); false (u, v untouched) if p is not in front (z <= 1e-6 m).
  bool project(const Vector3& p, double& u, double& v) const {
    const Vector3 x = R * p + t;
    if (x.z() <= 1e-6) return false;
    const double iz = 1.0 / x.z();
    u = fx * x.x() * iz + cx;
    v = fy * x.y() * iz + cy;
    return true;
  }
  /// The optical centre in world coordinates (3), m.
  Vector3 center() const { return -R.transpose() * t; }
  /// Unit direction (world, 3) of the ray through pixel coordinates (u, v).
  Vector3 ray(double u, double v) const;
};

/// A calibrated stereo pair (the two cameras share their image size).
struct StereoCalibration {
  Camera left, right;
  /// Throws InvalidArgument naming "calibration.left"/"calibration.right" (see Camera::validate), or "calibration"
  /// if the image sizes differ or the optical centres coincide.
  void validate() const;
};

/// The world point (3) nearest to the rays through (ul, vl) in the left image and (ur, vr) in the right one: the
/// midpoint of their common perpendicular. `gap` (if given) receives the rays' distance there (m). Parallel rays
/// (no finite point) give the zero vector and gap = +inf.
Vector3 triangulate(const StereoCalibration& calib, double ul, double vl, double ur, double vr, double* gap = nullptr);

}  // namespace hmmotion::perception
