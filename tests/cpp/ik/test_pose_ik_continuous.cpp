// Pose IK on a robot with continuous joints (Kinova Jaco2 of example-robot-data: joints 1, 4 and 6 are
// continuous, (cos, sin) in q, so nq 9, nv 6): random reachable targets solved on the configuration manifold
// (checked by an independent forward kinematics call), bounded joints inside their limits, continuous pairs on the
// unit circle, the first-order model of the step through robot::integrate, and targets across the ±π seam.
#define BOOST_TEST_MODULE ik_pose_continuous
#include <boost/test/unit_test.hpp>

#include <cmath>

#include "../robot/alloc_counter.hpp"
#include "../robot/fixtures.hpp"
#include "hmmotion/ik/pose_ik.hpp"
#include "hmmotion/robot/kinematics.hpp"

using namespace hmmotion;
using namespace hmmotion::robot;
using namespace hmmotion::robot::test;
using hmmotion::ik::IKStatus;

namespace {

std::string jaco_urdf() { return robots_dir() + "/kinova_description/robots/kinova.urdf"; }
constexpr const char* kTip = "j2s6s200_end_effector";

// tangent coordinates drawn uniformly in the solver's sampling box, as a configuration (nq)
Vector random_configuration(const ik::PoseIK& solver, Rng& rng) {
  const Index nv = solver.robot().nv();
  Vector x(nv);
  for (Index j = 0; j < nv; ++j)
    x[j] = solver.sample_lower()[j] + rng.uniform() * (solver.sample_upper()[j] - solver.sample_lower()[j]);
  Vector q(solver.robot().nq());
  solver.configuration(x, q);
  return q;
}

// every bounded entry inside its limits and every continuous (cos, sin) pair of unit norm
void check_valid(const ik::PoseIK& solver, const Vector& q) {
  const Robot& robot = solver.robot();
  const auto& qi = robot.joint_q_index();
  for (std::size_t k = 0; k < qi.size(); ++k) {
    const Index nq_k = (k + 1 < qi.size() ? qi[k + 1] : robot.nq()) - qi[k];
    const Index i = qi[k];
    if (nq_k == 2) {
      BOOST_TEST(std::abs(std::hypot(q[i], q[i + 1]) - 1.0) < 1e-12);
    } else {
      BOOST_TEST(q[i] >= robot.lower_position_limit()[i]);
      BOOST_TEST(q[i] <= robot.upper_position_limit()[i]);
    }
  }
}

}  // namespace

BOOST_AUTO_TEST_CASE(jaco2_has_three_continuous_joints) {
  const Robot robot(jaco_urdf());
  BOOST_TEST(robot.nq() == 9);
  BOOST_TEST(robot.nv() == 6);
  const ik::PoseIK solver(robot, robot.frame_id(kTip));
  BOOST_TEST(!solver.flat());
  int continuous = 0;
  for (Index j = 0; j < robot.nv(); ++j) continuous += solver.bounded_q_index()[j] < 0;
  BOOST_TEST(continuous == 3);
  // the default start: continuous joints at angle 0, bounded ones at the middle of their range
  const Vector& mid = solver.midpoint();
  BOOST_TEST(mid.size() == 9);
  BOOST_TEST(mid[0] == 1.0);
  BOOST_TEST(mid[1] == 0.0);
  BOOST_TEST(std::abs(mid[2] - 0.5 * (robot.lower_position_limit()[2] + robot.upper_position_limit()[2])) < 1e-15);
  check_valid(solver, mid);
}

BOOST_AUTO_TEST_CASE(random_reachable_poses_are_solved_on_the_manifold) {
  const Robot robot(jaco_urdf());
  ik::PoseIKSettings s;
  s.budget_s = 0.05;  // generous: the sanitizer build is ~10x slower
  const ik::PoseIK solver(robot, robot.frame_id(kTip), s);
  ik::PoseIKWorkspace ws(solver);
  RobotWorkspace rws(robot);
  Rng rng(5);
  int solved = 0;
  double worst = 0.0;
  const int n = 200;
  for (int k = 0; k < n; ++k) {
    const FramePose target = frame_pose(robot, rws, random_configuration(solver, rng), solver.frame());
    const ik::PoseIKResult& r = ik::solve(solver, ws, target, solver.midpoint());
    check_valid(solver, r.q);
    // the reported error is the error of the returned q, by an independent forward kinematics call
    const ik::Vector6 e = ik::pose_error(target, frame_pose(robot, rws, r.q, solver.frame()));
    BOOST_TEST((e - r.error).cwiseAbs().maxCoeff() < 1e-12);
    if (r.status == IKStatus::solved) {
      ++solved;
      worst = std::max(worst, e.cwiseAbs().maxCoeff());
      BOOST_TEST(e.cwiseAbs().maxCoeff() <= s.tolerance);
    } else {
      BOOST_TEST(r.residual > s.tolerance);
    }
  }
  BOOST_TEST_MESSAGE("jaco2: " << solved << " / " << n << " solved, worst error " << worst);
  BOOST_TEST(solved >= n - 2);
}

BOOST_AUTO_TEST_CASE(the_step_is_first_order_through_integrate) {
  // the LM step assumes pose_error(target, pose(q ⊕ h v)) = pose_error(target, pose(q)) - h J(q) v + O(h²) with
  // J the 6 x nv world-aligned Jacobian: checked on the manifold (continuous joints move along the circle)
  const Robot robot(jaco_urdf());
  const ik::PoseIK solver(robot, robot.frame_id(kTip));
  RobotWorkspace rws(robot);
  Rng rng(9);
  for (int trial = 0; trial < 20; ++trial) {
    const Vector q = random_configuration(solver, rng);
    // the target at q itself: pose_error(target, pose(q ⊕ h v)) = -h J(q) v + O(h²) (away from it the rotation
    // error's derivative has the log map's Jacobian, which is not the identity)
    const FramePose target = frame_pose(robot, rws, q, solver.frame());
    Vector v(robot.nv());
    for (Index j = 0; j < robot.nv(); ++j) v[j] = rng.normal();
    FramePose p0;
    const Matrix J = frame_jacobian(robot, rws, q, solver.frame(), p0);
    const ik::Vector6 e0 = ik::pose_error(target, p0);
    double prev = 0.0;
    for (const double h : {1e-3, 1e-4}) {
      Vector qh(robot.nq());
      integrate(robot, q, h * v, qh);
      const ik::Vector6 eh = ik::pose_error(target, frame_pose(robot, rws, qh, solver.frame()));
      const double r = (eh - e0 + h * J * v).norm();
      if (prev > 0.0) BOOST_TEST(r < 0.02 * prev);  // second order: 100x smaller for 10x smaller h
      prev = r;
    }
  }
}

BOOST_AUTO_TEST_CASE(targets_across_the_seam_and_starts_off_the_circle) {
  // a continuous joint crosses ±π freely: a target at joint 1 angle π - 0.05 from a start at -π + 0.05
  const Robot robot(jaco_urdf());
  ik::PoseIKSettings s;
  s.budget_s = 0.0;
  s.max_iterations = 2000;
  const ik::PoseIK solver(robot, robot.frame_id(kTip), s);
  ik::PoseIKWorkspace ws(solver);
  RobotWorkspace rws(robot);
  Vector x = 0.5 * (solver.sample_lower() + solver.sample_upper());
  x[0] = M_PI - 0.05;
  Vector qt(robot.nq());
  solver.configuration(x, qt);
  const FramePose target = frame_pose(robot, rws, qt, solver.frame());
  x[0] = -M_PI + 0.05;
  Vector q0(robot.nq());
  solver.configuration(x, q0);
  q0.head<2>() *= 3.0;  // off the unit circle: projected back first
  const ik::PoseIKResult& r = ik::solve(solver, ws, target, q0);
  BOOST_TEST((r.status == IKStatus::solved));
  BOOST_TEST(r.restarts == 0);  // a short step across the seam, no restart needed
  check_valid(solver, r.q);
  // joint 1 went the short way, across the seam: its angle is within 0.1 rad of π - 0.05 (the 6-DOF arm has
  // other solutions nearby, so not exactly the target's)
  const double a1 = std::atan2(r.q[1], r.q[0]);
  BOOST_TEST(a1 > 0.0);
  BOOST_TEST(std::abs(a1 - (M_PI - 0.05)) < 0.1);
  // deterministic with an iteration budget: the same call gives the same bits
  const Vector q1 = r.q;
  BOOST_TEST((ik::solve(solver, ws, target, q0).q - q1).cwiseAbs().maxCoeff() == 0.0);
  // a (0, 0) pair cannot be projected
  Vector bad = q0;
  bad.head<2>().setZero();
  BOOST_TEST(arg_of([&] { ik::solve(solver, ws, target, bad); }) == "q0");
}

#ifdef HMMOTION_COUNT_MALLOC
BOOST_AUTO_TEST_CASE(solve_does_not_allocate_with_continuous_joints) {
  const Robot robot(jaco_urdf());
  const ik::PoseIK solver(robot, robot.frame_id(kTip));
  ik::PoseIKWorkspace ws(solver);
  RobotWorkspace rws(robot);
  Rng rng(2);
  const FramePose target = frame_pose(robot, rws, random_configuration(solver, rng), solver.frame());
  const Vector q0 = solver.midpoint();
  ik::solve(solver, ws, target, q0);
  BOOST_TEST(count_allocations([&] { ik::solve(solver, ws, target, q0); }) == 0);
}
#endif
