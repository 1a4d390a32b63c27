// Forward kinematics, frame Jacobians and the centre of mass against finite differences of each other.
// Pinocchio against MuJoCo is tests/python/test_robot.py.
#define BOOST_TEST_MODULE robot_kinematics
#include <boost/test/unit_test.hpp>

#include <Eigen/Geometry>

#include "fixtures.hpp"
#include "hmmotion/robot/kinematics.hpp"

using namespace hmmotion;
using namespace hmmotion::robot;
using namespace hmmotion::robot::test;

namespace {
// the rotation vector of R (axis * angle)
Vector3 log3(const Matrix3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.axis() * aa.angle();
}
}  // namespace

BOOST_AUTO_TEST_CASE(frame_jacobian_matches_finite_differences) {
  for (const bool xarm : {false, true}) {
    Robot robot = xarm ? Robot(xarm7_urdf()) : Robot(panda_urdf(), panda_options());
    RobotWorkspace ws(robot);
    const Index f = robot.frame_id(xarm ? "link_eef" : "panda_hand_tcp");
    Rng rng(7);
    for (int trial = 0; trial < 10; ++trial) {
      const Vector q = random_q(robot, rng);
      const Matrix J = frame_jacobian(robot, ws, q, f);
      BOOST_TEST(J.rows() == 6);
      BOOST_TEST(J.cols() == robot.nv());
      const FramePose p0 = frame_pose(robot, ws, q, f);
      const double h = 1e-6;
      for (Index j = 0; j < robot.nv(); ++j) {
        Vector qp = q, qm = q;
        qp[j] += h;
        qm[j] -= h;
        const FramePose pp = frame_pose(robot, ws, qp, f);
        const FramePose pm = frame_pose(robot, ws, qm, f);
        const Vector3 dpos = (pp.position - pm.position) / (2 * h);
        // world-aligned angular velocity: R_plus R_minus^T = exp(omega 2h)
        const Vector3 drot = log3(pp.rotation * pm.rotation.transpose()) / (2 * h);
        BOOST_TEST((J.col(j).head<3>() - dpos).norm() < 1e-7);
        BOOST_TEST((J.col(j).tail<3>() - drot).norm() < 1e-7);
      }
      BOOST_TEST((p0.rotation.transpose() * p0.rotation - Matrix3::Identity()).norm() < 1e-12);
    }
  }
}

BOOST_AUTO_TEST_CASE(center_of_mass_jacobian_matches_finite_differences) {
  Robot robot(panda_urdf(), panda_options());
  RobotWorkspace ws(robot);
  Rng rng(8);
  const Vector q = random_q(robot, rng);
  const Matrix Jc = center_of_mass_jacobian(robot, ws, q);
  BOOST_TEST(Jc.rows() == 3);
  for (Index j = 0; j < robot.nv(); ++j) {
    Vector qp = q, qm = q;
    qp[j] += 1e-6;
    qm[j] -= 1e-6;
    const Vector3 cp = center_of_mass(robot, ws, qp);
    const Vector3 cm = center_of_mass(robot, ws, qm);
    BOOST_TEST((Jc.col(j) - (cp - cm) / 2e-6).norm() < 1e-8);
  }
}

BOOST_AUTO_TEST_CASE(panda_zero_pose_matches_the_urdf) {
  // at q = 0 the Panda's hand sits at x = 0.088, z = 0.333 + 0.316 + 0.384 - 0.107 - 0.1034 (from the URDF)
  Robot robot(panda_urdf(), panda_options());
  RobotWorkspace ws(robot);
  const Vector q = Vector::Zero(7);
  const FramePose link7 = frame_pose(robot, ws, q, robot.frame_id("panda_link7"));
  BOOST_TEST((link7.position - Vector3(0.088, 0.0, 0.333 + 0.316 + 0.384)).norm() < 1e-12);
}
