// Forward kinematics, frame Jacobians and the centre of mass over Pinocchio.
#include "hmmotion/robot/kinematics.hpp"

#include <pinocchio/algorithm/joint-configuration.hpp>

#include <limits>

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

const Matrix& frame_jacobian(const Robot& robot, RobotWorkspace& ws, const ConstVectorRef& q, Index frame,
                             FramePose& pose) {
  const Matrix& J = frame_jacobian(robot, ws, q, frame);
  // computeFrameJacobian(LOCAL_WORLD_ALIGNED) has placed the joints on the support and this frame on the way
  const auto& oMf = ws.impl().data.oMf[static_cast<std::size_t>(frame)];
  pose.position = oMf.translation();
  pose.rotation = oMf.rotation();
  return J;
}

void integrate(const Robot& robot, const ConstVectorRef& q, const ConstVectorRef& v, Eigen::Ref<Vector> q_out) {
  robot.check_size(q, robot.nq(), "q");
  robot.check_size(v, robot.nv(), "v");
  HMMOTION_CHECK_ARG(q_out.size() == robot.nq(), "q_out", "expected size ", robot.nq(), ", got ", q_out.size());
  pinocchio::integrate(robot.impl().model, q, v, q_out);
}

void difference(const Robot& robot, const ConstVectorRef& q0, const ConstVectorRef& q1, Eigen::Ref<Vector> v_out) {
  robot.check_size(q0, robot.nq(), "q0");
  robot.check_size(q1, robot.nq(), "q1");
  HMMOTION_CHECK_ARG(v_out.size() == robot.nv(), "v_out", "expected size ", robot.nv(), ", got ", v_out.size());
  pinocchio::difference(robot.impl().model, q0, q1, v_out);
}

FrameReach frame_reach(const Robot& robot, Index frame) {
  robot.check_frame(frame);
  const auto& model = robot.impl().model;
  const auto& f = model.frames[static_cast<std::size_t>(frame)];
  const auto& support = model.supports[f.parentJoint];  // universe first, then root to the frame's joint
  FrameReach out;
  constexpr double inf = std::numeric_limits<double>::infinity();
  if (support.size() <= 1) {  // a frame on the fixed world: it does not move
    out.center = f.placement.translation();
    return out;
  }
  // the first joint's origin does not move (its parent is the world); every later joint origin and the frame sit
  // at fixed distances from the previous joint's origin, lengthened by a prismatic joint's travel
  const auto j1 = support[1];
  out.center = model.jointPlacements[j1].translation();
  for (std::size_t k = 1; k < support.size(); ++k) {
    const auto j = support[k];
    const auto& jm = model.joints[j];
    const std::string type = jm.shortname();
    if (k > 1) out.radius += model.jointPlacements[j].translation().norm();
    const bool revolute = type.find("JointModelR") == 0;  // RX/RY/RZ, RevoluteUnaligned, RUB* (continuous)
    const bool prismatic = type.find("JointModelP") == 0 && type.find("Planar") == std::string::npos;
    if (prismatic) {
      const double lo = model.lowerPositionLimit[jm.idx_q()], hi = model.upperPositionLimit[jm.idx_q()];
      const double travel = std::max(std::abs(lo), std::abs(hi));
      out.radius += travel < 1e300 ? travel : inf;
    } else if (!revolute) {
      out.radius = inf;  // free-flyer, planar: unbounded (spherical and others: treated as unbounded too)
    }
  }
  out.radius += f.placement.translation().norm();
  return out;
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
