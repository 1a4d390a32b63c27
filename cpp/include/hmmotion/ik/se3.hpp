// Small SE(3) helpers shared by the IK solvers: the rotation logarithm and the 6-D pose error whose first-order
// model is the world-aligned frame Jacobian of robot/kinematics.hpp.
#pragma once

#include <Eigen/Geometry>
#include <cmath>

#include "hmmotion/core/error.hpp"
#include "hmmotion/robot/robot.hpp"

namespace hmmotion::ik {

using robot::FramePose;
using robot::Matrix3;
using robot::Vector3;
using Vector6 = Eigen::Matrix<double, 6, 1>;

/// log(R) (3): the rotation vector θ u of the rotation matrix R (3 x 3), θ in [0, π]; accurate near 0 and π
/// (through the unit quaternion, Shepperd's method in Eigen).
inline Vector3 log3(const Matrix3& R) {
  Eigen::Quaterniond q(R);
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const double n = q.vec().norm();
  if (n < 1e-12) return 2.0 * q.vec();  // θ = 2 asin(n) ~ 2 n: first order is exact to 1e-24
  const double theta = 2.0 * std::atan2(n, q.w());
  return (theta / n) * q.vec();
}

/// The error that takes `current` to `target` (6): position target - current (m, world axes), then the rotation
/// vector log(R_target R_current^T) (rad, world axes). To first order it is J(q) dq, with J the world-aligned
/// Jacobian (linear velocity of the frame origin, then angular velocity): the twist of seed 003 sec. IV-D's IK.
inline Vector6 pose_error(const FramePose& target, const FramePose& current) {
  Vector6 e;
  e.head<3>() = target.position - current.position;
  e.tail<3>() = log3(target.rotation * current.rotation.transpose());
  return e;
}

/// Throws InvalidArgument naming `arg` unless `p` has a finite position and a rotation matrix (orthonormal to
/// 1e-6, det +1).
inline void check_pose(const FramePose& p, const char* arg) {
  HMMOTION_CHECK_ARG(p.position.allFinite() && p.rotation.allFinite(), arg, "expected a finite position and rotation");
  HMMOTION_CHECK_ARG((p.rotation.transpose() * p.rotation - Matrix3::Identity()).cwiseAbs().maxCoeff() < 1e-6 &&
                         p.rotation.determinant() > 0.0,
                     arg, "the rotation must be a rotation matrix (orthonormal, det +1)");
}

}  // namespace hmmotion::ik
