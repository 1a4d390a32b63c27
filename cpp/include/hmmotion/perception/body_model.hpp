// The articulated upper-body model that seed 002 sec. 4.3.1's tracker fits: a fixed torso and head, two arms of
// two capsules (upper arm, forearm) and a hand sphere. n = kBodyDof = 8 degrees of freedom, per arm (left first):
//   0 shoulder elevation  e: forward flexion, rotation about the body's -y axis (0 = arm hanging)
//   1 shoulder abduction  a: sideways, outward positive (about +x for the left arm, -x for the right)
//   2 upper-arm twist     t: about the upper arm's long axis (about +z for the left arm, -z for the right)
//   3 elbow flexion       f: about the upper arm's -y axis (0 = straight, positive brings the forearm forward)
// so the upper arm's orientation is R_s = Ry(-e) Rx(σ a) Rz(σ t) (σ = +1 left, -1 right), the forearm's R_s Ry(-f),
// and both segments hang along -z at s = 0. Body axes: x forward, y to the person's left, z up. The forward
// kinematics f_i(s) of seed 002 eq. 4.1 are the two hand centres (and the fixed head). The same chain is the MJCF
// that hmmotion.perception renders (tests/python/test_perception.py checks them against each other). Own chain, not
// robot::Robot (perception sits below robot in the layer order; two 4-hinge chains on a fixed torso are a few
// rotations each): hmmotion.perception.upper_body_urdf writes the same body as a URDF, and the robot layer's FK on it
// equals this function to 1e-9 m at random configurations (tests/python/test_perception.py; docs/notes/perception.md).
#pragma once

#include <Eigen/Core>

#include "hmmotion/core/types.hpp"
#include "hmmotion/perception/camera.hpp"

namespace hmmotion::perception {

inline constexpr int kBodyDof = 8;
using BodyVector = Eigen::Matrix<double, kBodyDof, 1>;

/// Geometry and joint limits of the upper body (world coordinates: the torso does not move).
struct UpperBodyModel {
  Vector3 shoulder_left = Vector3(-0.024, 0.183, 1.48);    ///< left shoulder joint centre (3), m
  Vector3 shoulder_right = Vector3(-0.024, -0.183, 1.48);  ///< right shoulder joint centre (3), m
  Vector3 head = Vector3(0.0, 0.0, 1.635);                 ///< head sphere centre (3), m
  double head_radius = 0.1025;                             ///< m
  double upper_arm_length = 0.2748;                        ///< shoulder -> elbow, m
  double forearm_length = 0.2589;                          ///< elbow -> hand centre, m
  double upper_arm_radius = 0.045;                         ///< capsule radius, m
  double forearm_radius = 0.04;                            ///< capsule radius, m
  double hand_radius = 0.04;                               ///< hand sphere radius, m
  BodyVector lower;                                        ///< joint lower limits (8), rad
  BodyVector upper;                                        ///< joint upper limits (8), rad
  UpperBodyModel();
  /// Throws InvalidArgument naming the field unless lengths and radii are positive, positions finite and
  /// lower <= upper.
  void validate() const;
};

/// Positions computed by forward_kinematics (world, m). Index 0 = left arm, 1 = right arm.
struct BodyPose {
  Vector3 shoulder[2] = {Vector3::Zero(), Vector3::Zero()};
  Vector3 elbow[2] = {Vector3::Zero(), Vector3::Zero()};
  Vector3 hand[2] = {Vector3::Zero(), Vector3::Zero()};
  Vector3 head = Vector3::Zero();
};

/// Forward kinematics of configuration s (kBodyDof values, the order above) into `pose`. Allocation-free.
void forward_kinematics(const UpperBodyModel& model, const double* s, BodyPose& pose);

/// s clamped into [model.lower, model.upper] (kBodyDof values, in place).
void clamp_to_limits(const UpperBodyModel& model, double* s);

/// s reflected at the limits (a value past a limit by d becomes the limit minus d), then clamped (in place): the
/// diffusion's boundary, which keeps the particles off the limits instead of piling them up there.
void reflect_into_limits(const UpperBodyModel& model, double* s);

}  // namespace hmmotion::perception
