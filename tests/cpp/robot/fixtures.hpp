// Shared by the robot tests: example-robot-data URDF paths and seeded random states within joint limits.
#pragma once

#include <cmath>
#include <string>

#include "hmmotion/core/error.hpp"
#include "hmmotion/core/rng.hpp"
#include "hmmotion/robot/robot.hpp"

namespace hmmotion::robot::test {

inline std::string robots_dir() { return std::string(HMMOTION_CMEEL_PREFIX) + "/share/example-robot-data/robots"; }
inline std::string panda_urdf() { return robots_dir() + "/panda_description/urdf/panda.urdf"; }
inline std::string xarm7_urdf() { return robots_dir() + "/xarm_description/urdf/xarm7.urdf"; }
inline std::string g1_urdf() { return robots_dir() + "/g1_description/urdf/g1_29dof_rev_1_0.urdf"; }

/// The 7-DOF Panda arm: fingers locked at 0.
inline RobotOptions panda_options() {
  RobotOptions o;
  o.locked_joints = {"panda_finger_joint1", "panda_finger_joint2"};
  return o;
}

/// A configuration (nq) drawn uniformly within the joint limits (+-pi where a limit is infinite).
inline Vector random_q(const Robot& robot, Rng& rng) {
  Vector q = robot.neutral();
  const Vector& lo = robot.lower_position_limit();
  const Vector& hi = robot.upper_position_limit();
  const Index start = robot.floating_base() ? 7 : 0;
  for (Index i = start; i < robot.nq(); ++i) {
    const double l = std::isfinite(lo[i]) && lo[i] > -1e10 ? lo[i] : -M_PI;
    const double h = std::isfinite(hi[i]) && hi[i] < 1e10 ? hi[i] : M_PI;
    q[i] = l + (h - l) * rng.uniform();
  }
  if (robot.floating_base()) {
    for (Index i = 0; i < 3; ++i) q[i] = rng.normal();
    Eigen::Vector4d quat(rng.normal(), rng.normal(), rng.normal(), rng.normal());
    q.segment<4>(3) = quat.normalized();
  }
  return q;
}

inline Vector random_vector(Index n, Rng& rng, double scale = 1.0) {
  Vector x(n);
  for (Index i = 0; i < n; ++i) x[i] = scale * rng.normal();
  return x;
}

/// The argument named by the InvalidArgument that f() throws, or "<no error>".
template <typename F>
std::string arg_of(F&& f) {
  try {
    f();
  } catch (const InvalidArgument& e) {
    return e.argument();
  }
  return "<no error>";
}

/// The message of the InvalidArgument that f() throws, or "<no error>".
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "<no error>";
}

}  // namespace hmmotion::robot::test
