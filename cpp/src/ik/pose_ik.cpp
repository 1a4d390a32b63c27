// Pose IK: Levenberg-Marquardt with a box active set and random restarts inside a time budget (pose_ik.hpp).
#include "hmmotion/ik/pose_ik.hpp"

#include <Eigen/Cholesky>
#include <chrono>
#include <cmath>
#include <limits>
#include <vector>

#include "hmmotion/core/error.hpp"

namespace hmmotion::ik {

namespace {

using Clock = std::chrono::steady_clock;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
constexpr double kPi = 3.14159265358979323846;

bool finite_bound(double x) { return std::isfinite(x) && std::abs(x) < 1e300; }

void check_settings(const PoseIKSettings& s) {
  HMMOTION_CHECK_ARG(std::isfinite(s.tolerance) && s.tolerance > 0.0, "settings.tolerance",
                     "expected a positive finite tolerance, got ", s.tolerance);
  HMMOTION_CHECK_ARG(std::isfinite(s.budget_s), "settings.budget_s", "expected a finite budget, got ", s.budget_s);
  HMMOTION_CHECK_ARG(s.budget_s > 0.0 || s.max_iterations > 0, "settings.max_iterations",
                     "with no time budget (budget_s <= 0) give a positive max_iterations");
  HMMOTION_CHECK_ARG(s.max_iterations >= 0, "settings.max_iterations", "expected >= 0, got ", s.max_iterations);
  HMMOTION_CHECK_ARG(s.weights.allFinite() && (s.weights.array() >= 0.0).all() && s.weights.maxCoeff() > 0.0,
                     "settings.weights", "expected 6 finite non-negative weights, at least one positive");
  HMMOTION_CHECK_ARG(std::isfinite(s.error_damping) && s.error_damping >= 0.0, "settings.error_damping",
                     "expected a finite non-negative factor, got ", s.error_damping);
  HMMOTION_CHECK_ARG(std::isfinite(s.damping) && s.damping >= 0.0, "settings.damping",
                     "expected a finite non-negative damping, got ", s.damping);
  HMMOTION_CHECK_ARG(s.attempt_iterations > 0, "settings.attempt_iterations", "expected > 0, got ",
                     s.attempt_iterations);
  HMMOTION_CHECK_ARG(s.stall_iterations > 0, "settings.stall_iterations", "expected > 0, got ", s.stall_iterations);
}

// max |e_i| over the components with a positive weight
double residual_of(const Vector6& e, const Vector6& w) {
  double r = 0.0;
  for (int i = 0; i < 6; ++i)
    if (w[i] > 0.0) r = std::max(r, std::abs(e[i]));
  return r;
}

}  // namespace

const char* to_string(IKStatus s) {
  switch (s) {
    case IKStatus::solved: return "solved";
    case IKStatus::budget_exhausted: return "budget_exhausted";
    case IKStatus::infeasible: return "infeasible";
  }
  return "unknown";
}

PoseIK::PoseIK(const robot::Robot& robot, Index frame, const PoseIKSettings& settings)
    : robot_(&robot), frame_(frame), settings_(settings) {
  robot.check_frame(frame);
  check_settings(settings);
  const Index nq = robot.nq(), nv = robot.nv();
  const auto& names = robot.joint_names();
  const auto& qi = robot.joint_q_index();
  const auto& vi = robot.joint_v_index();
  const Index nj = static_cast<Index>(names.size());
  lower_ = robot.lower_position_limit();
  upper_ = robot.upper_position_limit();
  sample_lo_.resize(nv);
  sample_hi_.resize(nv);
  v_to_q_.resize(nv);
  constexpr double inf = std::numeric_limits<double>::infinity();
  for (Index k = 0; k < nj; ++k) {
    const auto ku = static_cast<std::size_t>(k);
    const Index nq_k = (k + 1 < nj ? qi[ku + 1] : nq) - qi[ku];
    const Index nv_k = (k + 1 < nj ? vi[ku + 1] : nv) - vi[ku];
    const Index iq = qi[ku], iv = vi[ku];
    if (nq_k == 1 && nv_k == 1) {  // revolute or prismatic: q = x
      HMMOTION_CHECK_ARG(!(lower_[iq] > upper_[iq]), "robot", "joint limits of q[", iq, "] are empty: [", lower_[iq],
                         ", ", upper_[iq], "]");
      v_to_q_[iv] = iq;
      sample_lo_[iv] = finite_bound(lower_[iq]) ? lower_[iq] : -kPi;
      sample_hi_[iv] = finite_bound(upper_[iq]) ? upper_[iq] : kPi;
    } else if (nq_k == 2 && nv_k == 1) {  // continuous: q = (cos x, sin x), no limits
      v_to_q_[iv] = -1;
      continuous_q_.push_back(iq);
      lower_.segment(iq, 2).setConstant(-inf);
      upper_.segment(iq, 2).setConstant(inf);
      sample_lo_[iv] = -kPi;
      sample_hi_[iv] = kPi;
    } else {
      HMMOTION_CHECK_ARG(false, "robot", "PoseIK takes revolute, prismatic and continuous joints; joint '", names[ku],
                         "' of '", robot.name(), "' has nq ", nq_k, ", nv ", nv_k,
                         " (a floating base, spherical or planar joint): use DifferentialIK");
    }
  }
  flat_ = continuous_q_.empty();
  midpoint_.resize(nq);
  configuration(0.5 * (sample_lo_ + sample_hi_), midpoint_);
  reach_ = robot::frame_reach(robot, frame);
}

void PoseIK::configuration(const robot::ConstVectorRef& x, Eigen::Ref<Vector> q_out) const {
  const Index nv = robot_->nv();
  const auto& qi = robot_->joint_q_index();
  const auto& vi = robot_->joint_v_index();
  for (Index j = 0; j < nv; ++j)
    if (v_to_q_[j] >= 0) q_out[v_to_q_[j]] = x[j];
  for (std::size_t k = 0; k < vi.size(); ++k) {
    const Index nq_k = (k + 1 < vi.size() ? qi[k + 1] : robot_->nq()) - qi[k];
    if (nq_k == 2) {
      q_out[qi[k]] = std::cos(x[vi[k]]);
      q_out[qi[k] + 1] = std::sin(x[vi[k]]);
    }
  }
}

void PoseIK::project(Eigen::Ref<Vector> q, const char* arg) const {
  q = q.cwiseMax(lower_).cwiseMin(upper_);
  for (const Index i : continuous_q_) {
    const double n = std::hypot(q[i], q[i + 1]);
    HMMOTION_CHECK_ARG(n > 1e-12, arg, "the (cos, sin) entries q[", i, "], q[", i + 1,
                       "] of a continuous joint are (0, 0): expected a unit pair");
    q[i] /= n;
    q[i + 1] /= n;
  }
}

void PoseIK::set_settings(const PoseIKSettings& settings) {
  check_settings(settings);
  settings_ = settings;
}

PoseIKWorkspace::PoseIKWorkspace(const PoseIK& ik)
    : robot_ws(ik.robot()),
      q(ik.robot().nq()),
      q_try(ik.robot().nq()),
      dq(ik.robot().nv()),
      x(ik.robot().nv()),
      Jw(6, ik.robot().nv()),
      frozen(ik.robot().nv()) {
  result.q = Vector::Zero(ik.robot().nq());
}

const PoseIKResult& solve(const PoseIK& ik, PoseIKWorkspace& ws, const FramePose& target,
                          const robot::ConstVectorRef& q0) {
  const auto t0 = Clock::now();
  const robot::Robot& robot = ik.robot();
  const PoseIKSettings& s = ik.settings();
  const Index n = robot.nq(), nv = robot.nv();
  HMMOTION_CHECK_ARG(ws.q.size() == n && ws.robot_ws.built_for(robot), "ws",
                     "this PoseIKWorkspace was built for another solver");
  robot.check_size(q0, n, "q0");
  check_pose(target, "target");

  PoseIKResult& res = ws.result;
  res.iterations = 0;
  res.restarts = 0;
  const Vector6& w = s.weights;
  const Vector& lo = ik.lower();
  const Vector& hi = ik.upper();
  const bool flat = ik.flat();
  const VectorI& bq = ik.bounded_q_index();
  const auto clamp_into = [&](Vector& q) { q = q.cwiseMax(lo).cwiseMin(hi); };

  ws.q = q0;
  ik.project(ws.q, "q0");
  res.q = ws.q;

  // a position outside the reach ball cannot be attained by any configuration
  const bool uses_position = w.head<3>().maxCoeff() > 0.0;
  if (uses_position && std::isfinite(ik.reach().radius)) {
    Vector3 d = target.position - ik.reach().center;
    for (int i = 0; i < 3; ++i)
      if (w[i] == 0.0) d[i] = 0.0;
    if (d.norm() > ik.reach().radius + s.tolerance) {
      FramePose p;
      robot::frame_jacobian(robot, ws.robot_ws, ws.q, ik.frame(), p);
      res.error = pose_error(target, p);
      res.residual = residual_of(res.error, w);
      res.status = IKStatus::infeasible;
      res.time_s = std::chrono::duration<double>(Clock::now() - t0).count();
      return res;
    }
  }

  const bool timed = s.budget_s > 0.0;
  const auto deadline =
      t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(std::max(s.budget_s, 0.0)));
  const Vector6 sw = w.cwiseSqrt();
  ws.rng.seed(s.seed);

  double best = std::numeric_limits<double>::infinity();
  FramePose pose;
  Index attempt_it = 0, stall = 0;
  double prev_cost = std::numeric_limits<double>::infinity();
  res.status = IKStatus::budget_exhausted;
  for (;;) {
    // error and Jacobian at q
    const Matrix& J = robot::frame_jacobian(robot, ws.robot_ws, ws.q, ik.frame(), pose);
    const Vector6 e = pose_error(target, pose);
    const double r = residual_of(e, w);
    if (r < best) {
      best = r;
      res.q = ws.q;
      res.error = e;
      res.residual = r;
    }
    if (r <= s.tolerance) {
      res.status = IKStatus::solved;
      break;
    }
    if (s.max_iterations > 0 && res.iterations >= s.max_iterations) break;
    if (timed && Clock::now() >= deadline) break;
    ++res.iterations;

    // progress of this attempt: restart from a random joint vector when it stalls or runs long
    const Vector6 ew = sw.cwiseProduct(e);
    const double cost = ew.squaredNorm();
    stall = cost > 0.99 * prev_cost ? stall + 1 : 0;
    prev_cost = cost;
    if (++attempt_it > s.attempt_iterations || stall >= s.stall_iterations) {
      if (flat) {
        for (Index i = 0; i < n; ++i)
          ws.q[i] = ik.sample_lower()[i] + ws.rng.uniform() * (ik.sample_upper()[i] - ik.sample_lower()[i]);
      } else {
        for (Index i = 0; i < nv; ++i)
          ws.x[i] = ik.sample_lower()[i] + ws.rng.uniform() * (ik.sample_upper()[i] - ik.sample_lower()[i]);
        ik.configuration(ws.x, ws.q);
      }
      ++res.restarts;
      attempt_it = 0;
      stall = 0;
      prev_cost = std::numeric_limits<double>::infinity();
      continue;
    }

    // Levenberg-Marquardt step dq = Jw' (Jw Jw' + λ I)^-1 ew over the joints not frozen at a bound
    ws.Jw = sw.asDiagonal() * J;
    const double lambda = s.error_damping * cost + s.damping;
    ws.frozen.setConstant(false);
    for (int pass = 0; pass < 3; ++pass) {
      Matrix6 A = Matrix6::Zero();
      for (Index j = 0; j < nv; ++j)
        if (!ws.frozen[j]) A.noalias() += ws.Jw.col(j) * ws.Jw.col(j).transpose();
      A.diagonal().array() += lambda;
      const Vector6 y = A.llt().solve(ew);
      bool changed = false;
      for (Index j = 0; j < nv; ++j) {
        ws.dq[j] = ws.frozen[j] ? 0.0 : ws.Jw.col(j).dot(y);
        // a joint at its bound whose step points out of the box is frozen and the step recomputed (a
        // continuous joint has no bound)
        const Index i = bq[j];
        if (i < 0) continue;
        if (!ws.frozen[j] && ((ws.q[i] <= lo[i] && ws.dq[j] < 0.0) || (ws.q[i] >= hi[i] && ws.dq[j] > 0.0))) {
          ws.frozen[j] = true;
          changed = true;
        }
      }
      if (!changed) break;
      if (pass == 2)
        for (Index j = 0; j < nv; ++j)
          if (ws.frozen[j]) ws.dq[j] = 0.0;
    }
    // q ⊕ dq on the configuration manifold (q + dq when every joint is revolute or prismatic)
    if (flat)
      ws.q += ws.dq;
    else
      robot::integrate(robot, ws.q, ws.dq, ws.q);
    clamp_into(ws.q);
  }
  res.time_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return res;
}

}  // namespace hmmotion::ik
