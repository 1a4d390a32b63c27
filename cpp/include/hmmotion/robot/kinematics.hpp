// Forward kinematics, frame Jacobians and the centre of mass (Pinocchio backend).
//
// Every function takes the read-only Robot and the caller's RobotWorkspace, recomputes what it needs from q
// (no hidden state between calls) and returns a reference into the workspace, valid until the next call that
// writes the same result. Bad sizes, NaN and unknown frames throw InvalidArgument naming the argument.
#pragma once

#include "hmmotion/robot/robot.hpp"

namespace hmmotion::robot {

using ConstVectorRef = Eigen::Ref<const Vector>;

/// Placement of frame `frame` (from Robot::frame_id) in the world at configuration q (nq).
/// Used for the end-effector position x(θ) whose Jacobian appears in seed 001 eq. 2 and 4.
const FramePose& frame_pose(const Robot& robot, RobotWorkspace& ws, const ConstVectorRef& q, Index frame);

/// World-aligned Jacobian of frame `frame` at configuration q (nq): a 6 x nv matrix J whose rows are the linear
/// velocity of the frame origin (3) then the angular velocity (3), both in world axes: [v; ω] = J(q) qd.
/// This is the J of seed 001 eq. 2 and 4 (Pinocchio's LOCAL_WORLD_ALIGNED).
const Matrix& frame_jacobian(const Robot& robot, RobotWorkspace& ws, const ConstVectorRef& q, Index frame);

/// Centre of mass of the whole robot in the world (3) at configuration q (nq).
const Vector3& center_of_mass(const Robot& robot, RobotWorkspace& ws, const ConstVectorRef& q);

/// Jacobian of the centre of mass (3 x nv) at configuration q (nq): c_dot = J_com(q) qd (balance, seed 003).
const Matrix& center_of_mass_jacobian(const Robot& robot, RobotWorkspace& ws, const ConstVectorRef& q);

}  // namespace hmmotion::robot
