// Pose inverse kinematics for one frame (seed 003 sec. IV-D, one frame at a time): the joint vector q that puts a
// frame at a target position, orientation or both (weighted), with the joint limits as hard bounds, within a time
// budget. A damped Levenberg-Marquardt iteration with a box active set and random restarts inside the limits
// (the method and its choices: docs/notes/ik.md). A returned q satisfies the limits exactly.
//
// Joints: revolute and prismatic (one entry of q, one of v) and continuous ones (unbounded revolute, two entries
// (cos θ, sin θ) of q, one of v). The step dq (nv) is taken on the configuration manifold, q ⊕ dq
// (robot::integrate); only bounded joints are clamped and frozen at their limits.
//
// Usage: PoseIK ik(robot, robot.frame_id("panda_hand_tcp")); PoseIKWorkspace ws(ik);
//        const PoseIKResult& r = solve(ik, ws, target, q0);   // no allocation per call
#pragma once

#include <cstdint>
#include <vector>

#include "hmmotion/core/rng.hpp"
#include "hmmotion/ik/se3.hpp"
#include "hmmotion/robot/kinematics.hpp"

namespace hmmotion::ik {

/// How a solve ended. solved: every weighted error component is within the tolerance; budget_exhausted: time or
/// iterations ran out first (the result holds the best q found); infeasible: the target is provably out of
/// reach (its position lies outside robot::frame_reach's ball) and no iteration was run.
enum class IKStatus { solved = 0, budget_exhausted = 1, infeasible = 2 };

const char* to_string(IKStatus s);

struct PoseIKSettings {
  /// Largest accepted |error| per component: m for the position, rad for the rotation vector (TRAC-IK's
  /// convention of a per-component bound on the twist error).
  double tolerance = 1e-5;
  /// Wall-clock budget in seconds (restarts included); <= 0 means no time limit (then max_iterations bounds it).
  double budget_s = 0.005;
  /// Upper bound on the total number of iterations over all attempts (0 = none). Deterministic, unlike the time.
  Index max_iterations = 0;
  /// Per-component weights (6): position x y z then rotation x y z (world axes). 0 drops a component (position
  /// only: (1,1,1,0,0,0)); the weights shape the least-squares step, the tolerance applies to the unweighted
  /// error of every component with a positive weight.
  Vector6 weights = Vector6::Ones();
  /// The damping λ = error_damping e'We + damping (units of the squared weighted error): Sugihara's
  /// error-dependent term keeps far-away steps short, the constant one keeps the 6 x 6 system definite.
  double error_damping = 0.1;
  double damping = 1e-10;
  /// An attempt restarts after this many iterations, or after `stall_iterations` in a row that reduce the
  /// weighted error by less than 1 %.
  Index attempt_iterations = 30;
  Index stall_iterations = 4;
  /// Seed of the restarts' random joint vectors; each solve() reseeds, so the same call gives the same sequence.
  std::uint64_t seed = 0;
};

/// The result of a solve, owned by the workspace (valid until its next solve).
struct PoseIKResult {
  Vector q;  ///< (nq) the solution, or the best joint vector found; inside the limits
  IKStatus status = IKStatus::budget_exhausted;
  double residual = 0.0;            ///< max |error component| over the weighted components (m or rad)
  Vector6 error = Vector6::Zero();  ///< pose_error(target, pose(q)) (6)
  Index iterations = 0;             ///< over all attempts
  Index restarts = 0;               ///< attempts after the first
  double time_s = 0.0;              ///< wall clock of the solve
};

/// The solver model: robot, frame, settings and the limits it samples restarts in. Read-only, shareable.
class PoseIK {
 public:
  /// Throws InvalidArgument("robot", ...) for a robot with a joint that is neither revolute, prismatic nor
  /// continuous (a floating base, spherical or planar joint: use DifferentialIK), "frame" for an unknown frame,
  /// "settings.*" for a non-finite or negative setting.
  PoseIK(const robot::Robot& robot, Index frame, const PoseIKSettings& settings = PoseIKSettings());

  const robot::Robot& robot() const { return *robot_; }
  Index frame() const { return frame_; }
  const PoseIKSettings& settings() const { return settings_; }
  /// Bounds used for q (nq): the URDF limits; joints without limits get [-π, π] for sampling only and are not
  /// clamped; the (cos, sin) entries of a continuous joint are -inf / +inf (never clamped).
  const Vector& lower() const { return lower_; }
  const Vector& upper() const { return upper_; }
  /// The box restarts are drawn from, per velocity coordinate (nv): the limits, [-π, π] where a joint has none
  /// and for the angle of a continuous joint.
  const Vector& sample_lower() const { return sample_lo_; }
  const Vector& sample_upper() const { return sample_hi_; }
  /// The midpoint of the sampling box as a configuration (nq), TRAC-IK's benchmark start (the default q0): a
  /// continuous joint at the angle midway in [-π, π], i.e. (cos, sin) = (1, 0).
  const Vector& midpoint() const { return midpoint_; }
  /// Per velocity coordinate (nv): the index in q of its joint's single entry (revolute, prismatic), or -1 for a
  /// continuous joint (two entries, no limits).
  const VectorI& bounded_q_index() const { return v_to_q_; }
  /// True when nq == nv (no continuous joint): q ⊕ dq is q + dq.
  bool flat() const { return flat_; }
  /// The configuration (nq) of tangent coordinates x (nv) inside the sampling box: bounded joints q = x,
  /// continuous ones (cos x, sin x). q_out (nq) may not alias x.
  void configuration(const robot::ConstVectorRef& x, Eigen::Ref<Vector> q_out) const;
  /// q (nq) made a valid start: bounded joints clamped into their limits, a continuous joint's (cos, sin) pair
  /// normalised. Throws InvalidArgument(arg) when a pair is (0, 0).
  void project(Eigen::Ref<Vector> q, const char* arg) const;
  const robot::FrameReach& reach() const { return reach_; }
  void set_settings(const PoseIKSettings& settings);

 private:
  const robot::Robot* robot_;
  Index frame_;
  PoseIKSettings settings_;
  Vector lower_, upper_, sample_lo_, sample_hi_, midpoint_;
  VectorI v_to_q_;                   // (nv) q index of a bounded joint's coordinate, -1 for a continuous joint
  std::vector<Index> continuous_q_;  // q index of the cos entry of each continuous joint
  bool flat_ = true;
  robot::FrameReach reach_;
};

/// Scratch memory of one solver; one per thread. Built once, reused: solve() allocates nothing.
struct PoseIKWorkspace {
  explicit PoseIKWorkspace(const PoseIK& ik);
  robot::RobotWorkspace robot_ws;
  Vector q, q_try;                               // (nq)
  Vector dq, x;                                  // (nv) the step; a restart's tangent coordinates
  Matrix Jw;                                     // (6 x nv) weighted Jacobian
  Eigen::Array<bool, Eigen::Dynamic, 1> frozen;  // (nv)
  Rng rng;
  PoseIKResult result;
};

/// Solves for q (nq) with frame pose == target, starting from the joint vector `q0` (nq; it is projected first:
/// clamped into the limits, a continuous joint's (cos, sin) normalised). Throws InvalidArgument("q0" / "target" / "ws",
/// ...) for bad input; never throws for a target that cannot be reached: that is result.status.
const PoseIKResult& solve(const PoseIK& ik, PoseIKWorkspace& ws, const FramePose& target,
                          const robot::ConstVectorRef& q0);

}  // namespace hmmotion::ik
