// Forward kinematics, frame Jacobians and the centre of mass over Pinocchio.
#include "hmmotion/robot/kinematics.hpp"

#include "pinocchio_impl.hpp"

namespace hmmotion::robot {

const FramePose& frame_pose(const Robot& robot, RobotWorkspace& ws, const ConstVectorRef& q, Index frame) {
  detail::check_q(robot, ws, q);
  robot.check_frame(frame);
  const auto& model = robot.impl().model;
  auto& w = ws.impl();
  // joint placements, then the one frame asked for
  pinocchio::forwardKinematics(model, w.data, q);
  const auto& oMf = pinocchio::updateFramePlacement(model, w.data, static_cast<pinocchio::FrameIndex>(frame));
  w.pose.position = oMf.translation();
  w.pose.rotation = oMf.rotation();
  return w.pose;
}

const Matrix& frame_jacobian(const Robot& robot, RobotWorkspace& ws, const ConstVectorRef& q, Index frame) {
  detail::check_q(robot, ws, q);
  robot.check_frame(frame);
  auto& w = ws.impl();
  // joint Jacobians along the frame's support, expressed at the frame origin in world axes; Pinocchio writes
  // only the support's columns, so clear the others (left from a previous frame)
  w.J.setZero();
  pinocchio::computeFrameJacobian(robot.impl().model, w.data, q, static_cast<pinocchio::FrameIndex>(frame),
                                  pinocchio::LOCAL_WORLD_ALIGNED, w.J);
  return w.J;
}

const Vector3& center_of_mass(const Robot& robot, RobotWorkspace& ws, const ConstVectorRef& q) {
  detail::check_q(robot, ws, q);
  auto& w = ws.impl();
  w.com = pinocchio::centerOfMass(robot.impl().model, w.data, q, false);
  return w.com;
}

const Matrix& center_of_mass_jacobian(const Robot& robot, RobotWorkspace& ws, const ConstVectorRef& q) {
  detail::check_q(robot, ws, q);
  auto& w = ws.impl();
  w.Jcom = pinocchio::jacobianCenterOfMass(robot.impl().model, w.data, q, false);
  return w.Jcom;
}

}  // namespace hmmotion::robot
