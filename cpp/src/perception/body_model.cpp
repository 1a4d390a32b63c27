// Forward kinematics of the upper-body model (perception/body_model.hpp).
#include "hmmotion/perception/body_model.hpp"

#include <algorithm>
#include <cmath>

#include "hmmotion/core/error.hpp"

namespace hmmotion::perception {

UpperBodyModel::UpperBodyModel() {
  // per arm: elevation, abduction, twist, elbow (rad); the ranges a human arm reaches, the abduction kept off its
  // +-90 deg gimbal lock (docs/notes/perception.md)
  BodyVector lo, hi;
  lo << -1.0, -0.6, -1.6, 0.0, -1.0, -0.6, -1.6, 0.0;
  hi << 3.1, 1.5, 1.6, 2.6, 3.1, 1.5, 1.6, 2.6;
  lower = lo;
  upper = hi;
}

void UpperBodyModel::validate() const {
  HMMOTION_CHECK_ARG(shoulder_left.allFinite() && shoulder_right.allFinite() && head.allFinite(), "model.shoulder_left",
                     "expected finite positions");
  const double v[] = {head_radius, upper_arm_length, forearm_length, upper_arm_radius, forearm_radius, hand_radius};
  const char* names[] = {"model.head_radius",      "model.upper_arm_length", "model.forearm_length",
                         "model.upper_arm_radius", "model.forearm_radius",   "model.hand_radius"};
  for (int i = 0; i < 6; ++i) HMMOTION_CHECK_ARG(std::isfinite(v[i]) && v[i] > 0, names[i], "expected > 0, got ", v[i]);
  HMMOTION_CHECK_ARG(lower.allFinite() && upper.allFinite() && (lower.array() <= upper.array()).all(), "model.lower",
                     "expected finite limits with lower <= upper");
}

namespace {
// the columns of Ry(-e) Rx(σ a) Rz(σ t) Ry(-f) applied to -z: the upper arm's and the forearm's directions
inline void arm(const double* q, double sg, const Vector3& shoulder, double lu, double lf, BodyPose& pose, int i) {
  const double ce = std::cos(q[0]), se = std::sin(q[0]);
  const double ca = std::cos(q[1]), sa = sg * std::sin(q[1]);
  const double ct = std::cos(q[2]), st = sg * std::sin(q[2]);
  const double cf = std::cos(q[3]), sf = std::sin(q[3]);
  // Ry(-e) = [[ce, 0, -se], [0, 1, 0], [se, 0, ce]]; Rx(A) = [[1, 0, 0], [0, ca, -sa], [0, sa, ca]];
  // Rz(T) = [[ct, -st, 0], [st, ct, 0], [0, 0, 1]]
  Eigen::Matrix3d ry, rx, rz;
  ry << ce, 0, -se, 0, 1, 0, se, 0, ce;
  rx << 1, 0, 0, 0, ca, -sa, 0, sa, ca;
  rz << ct, -st, 0, st, ct, 0, 0, 0, 1;
  const Eigen::Matrix3d rs = ry * rx * rz;
  const Vector3 down_u = -rs.col(2);
  // forearm: Rs Ry(-f) (-z) = Rs (sf, 0, -cf)
  const Vector3 down_f = rs.col(0) * sf - rs.col(2) * cf;
  pose.shoulder[i] = shoulder;
  pose.elbow[i] = shoulder + lu * down_u;
  pose.hand[i] = pose.elbow[i] + lf * down_f;
}
}  // namespace

void forward_kinematics(const UpperBodyModel& m, const double* s, BodyPose& pose) {
  arm(s, 1.0, m.shoulder_left, m.upper_arm_length, m.forearm_length, pose, 0);
  arm(s + 4, -1.0, m.shoulder_right, m.upper_arm_length, m.forearm_length, pose, 1);
  pose.head = m.head;
}

void clamp_to_limits(const UpperBodyModel& m, double* s) {
  for (int i = 0; i < kBodyDof; ++i) s[i] = std::min(std::max(s[i], m.lower[i]), m.upper[i]);
}

void reflect_into_limits(const UpperBodyModel& m, double* s) {
  for (int i = 0; i < kBodyDof; ++i) {
    if (s[i] > m.upper[i]) s[i] = 2 * m.upper[i] - s[i];
    if (s[i] < m.lower[i]) s[i] = 2 * m.lower[i] - s[i];
  }
  clamp_to_limits(m, s);
}

}  // namespace hmmotion::perception
