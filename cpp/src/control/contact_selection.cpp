// Contact-normal selection for seed 001 eq. 11 (see contact_selection.hpp for the law and why).
#include "hmmotion/control/contact_selection.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "hmmotion/core/check.hpp"
#include "hmmotion/core/error.hpp"
#include "hmmotion/robot/dynamics.hpp"
#include "hmmotion/robot/kinematics.hpp"

namespace hmmotion::control {

void ContactSelectionSettings::validate() const {
  HMMOTION_CHECK_ARG(std::isfinite(damping) && damping >= 0, "settings.damping",
                     "expected a finite damping >= 0 in N s/m, got ", damping);
  HMMOTION_CHECK_ARG(std::isfinite(switch_time) && switch_time >= 0, "settings.switch_time",
                     "expected a finite time >= 0 in s, got ", switch_time);
  HMMOTION_CHECK_ARG(std::isfinite(release_time) && release_time >= 0, "settings.release_time",
                     "expected a finite time >= 0 in s, got ", release_time);
  HMMOTION_CHECK_ARG(std::isfinite(contact_stiffness) && contact_stiffness >= 0, "settings.contact_stiffness",
                     "expected a finite stiffness >= 0 in N/m (0: no impact-aware approach), got ", contact_stiffness);
  HMMOTION_CHECK_ARG(std::isfinite(damping_ratio) && damping_ratio >= 0, "settings.damping_ratio",
                     "expected a finite damping ratio >= 0, got ", damping_ratio);
  HMMOTION_CHECK_ARG(std::isfinite(release_force_time) && release_force_time >= 0, "settings.release_force_time",
                     "expected a finite time >= 0 in s (0: no gentle release), got ", release_force_time);
  HMMOTION_CHECK_ARG(std::isfinite(hold_timeout) && hold_timeout > 0, "settings.hold_timeout",
                     "expected a finite time > 0 in s, got ", hold_timeout);
  HMMOTION_CHECK_ARG(correction_iterations >= 0 && correction_iterations <= 10, "settings.correction_iterations",
                     "expected 0 (the linear depth correction) to 10 Newton steps, got ", correction_iterations);
}

bool ContactSelection::holding() const {
  return settings_.hold_until_contact && want_ && sigma_ >= 1.0 && !touched_ && t_full_ >= 0 &&
         t_ - t_full_ < settings_.hold_timeout;
}

ContactSelection::ContactSelection(const robot::Robot& robot, Index frame, const Vector3& normal,
                                   const ContactSelectionSettings& settings)
    : robot_(&robot), frame_(frame), settings_(settings), rws_(robot) {
  HMMOTION_CHECK_ARG(!robot.floating_base() && robot.nq() == robot.nv(), "robot",
                     "expected a fixed-base robot with nq == nv, got nq ", robot.nq(), ", nv ", robot.nv());
  robot.check_frame(frame);
  HMMOTION_CHECK_ARG(normal.allFinite() && normal.norm() > 1e-12, "normal",
                     "expected a finite non-zero direction (3), got norm ", normal.norm());
  settings_.validate();
  n_ = normal.normalized();
  nv_ = robot.nv();
  j6_ = Matrix::Zero(6, nv_);
  minv_j6t_ = Matrix::Zero(nv_, 6);
  m_llt_.compute(Matrix::Identity(nv_, nv_));  // sizes the factor and sets its info (LLT(n) leaves info unset: UBSan)
  jn_ = jbar_ = dir_ = theta_c_ = vel_c_ = tmp_ = theta_eps_ = tau_ = Vector::Zero(nv_);
  e6_.setZero();
  jc_ = Matrix::Zero(6, nv_);
  minv_jct_ = Matrix::Zero(nv_, 6);
  opc_.setIdentity();
  opc_ldlt_.compute(opc_);
  ec_.setZero();
}

void ContactSelection::reset(double t0) {
  sigma_ = sigma_c_ = 0.0;
  press_ = 1.0;
  b_ = 0.0;
  f_hat_ = vn_prev_ = depth_ = 0.0;
  release_t_ = -1.0;
  t_prev_ = t0;
  t_full_ = -1.0;
  touched_ = want_ = obs_ready_ = false;
  t_ = t0;
  has_anchor_ = false;
  fresh_ = false;
}

void ContactSelection::set_anchor(const Eigen::Ref<const Vector>& theta_ref) {
  HMMOTION_CHECK_ARG(theta_ref.size() == nv_, "theta_ref", "expected ", nv_, " values, got ", theta_ref.size());
  check_finite(theta_ref, "theta_ref");
  anchor_ = robot::frame_pose(*robot_, rws_, theta_ref, frame_).position;
  has_anchor_ = true;
}

void ContactSelection::kinematics(const Eigen::Ref<const Vector>& theta, const Eigen::Ref<const Vector>& vel) {
  // J (6 x nv), M^-1 J^T, J_n, J̄_n, Λ_n and d = J^# [n; 0] at the measured state
  j6_ = robot::frame_jacobian(*robot_, rws_, theta, frame_);
  m_llt_.compute(robot::mass_matrix(*robot_, rws_, theta));
  if (m_llt_.info() != Eigen::Success)
    throw NumericalError("ContactSelection: the inertia matrix is not positive definite");
  minv_j6t_ = m_llt_.solve(j6_.transpose());
  jn_.noalias() = j6_.topRows<3>().transpose() * n_;  // J_n^T (nv)
  jbar_.noalias() = minv_j6t_.leftCols<3>() * n_;     // M^-1 J_n^T
  const double inv_lambda = jn_.dot(jbar_);
  lambda_ = inv_lambda > 1e-12 ? 1.0 / inv_lambda : 0.0;  // a singular direction: no selection along it
  jbar_ *= lambda_;
  op_.noalias() = j6_ * minv_j6t_;
  op_ldlt_.compute(op_);
  e6_.head<3>() = n_;
  e6_.tail<3>().setZero();
  e6_ = op_ldlt_.solve(e6_);
  dir_.noalias() = minv_j6t_ * e6_;
  if (!dir_.allFinite()) dir_.setZero();
  (void)vel;
  fresh_ = true;
}

void ContactSelection::correct(double t, double phase, const Eigen::Ref<const Vector>& theta,
                               const Eigen::Ref<const Vector>& vel) {
  HMMOTION_CHECK_ARG(theta.size() == nv_ && vel.size() == nv_, "theta", "expected theta and vel of size ", nv_);
  HMMOTION_CHECK_ARG(std::isfinite(t), "t", "expected a finite time, got ", t);
  HMMOTION_CHECK_ARG(std::isfinite(phase), "phase", "expected a finite contact-phase estimate, got ", phase);
  const double elapsed = std::max(0.0, t - t_);
  t_ = t;
  double target = phase >= 0.5 ? 1.0 : 0.0;
  want_ = target > 0;
  depth_ = has_anchor_ && settings_.release_force_time > 0
               ? n_.dot(robot::frame_pose(*robot_, rws_, theta, frame_).position - anchor_)
               : 0.0;
  if (settings_.release_force_time > 0) {
    // the gentle release: the force ramps down first, then the force channel draws the pen back to the
    // reference depth (retract()), σ follows only once it is there
    if (target > 0) {
      press_ = 1.0;
      release_t_ = -1.0;
    } else if (sigma_ > 0) {
      if (release_t_ < 0) release_t_ = t;
      press_ = std::max(0.0, press_ - elapsed / settings_.release_force_time);
      const bool retracting = depth_ > kRetracted && t - release_t_ < settings_.hold_timeout;
      if (press_ > 0 || retracting) target = 1.0;
    }
    if (sigma_ <= 0) {
      press_ = 1.0;
      release_t_ = -1.0;
    }
  }
  if (settings_.switch_time <= 0)
    sigma_ = target;
  else if (target > sigma_)
    sigma_ = std::min(target, sigma_ + elapsed / settings_.switch_time);
  else
    sigma_ = std::max(target, sigma_ - elapsed / settings_.switch_time);
  if (sigma_ >= 1.0 && t_full_ < 0) t_full_ = t;
  if (sigma_ < 1.0) obs_ready_ = false;
  if (sigma_ <= 0) {
    t_full_ = -1.0;
    touched_ = false;
    f_hat_ = 0.0;
  }
  if (sigma_ >= sigma_c_ || settings_.release_time <= 0)
    sigma_c_ = sigma_;
  else
    sigma_c_ = std::max(sigma_, sigma_c_ - elapsed / settings_.release_time);
  fresh_ = false;
  theta_c_ = theta;
  vel_c_ = vel;
  if (sigma_c_ <= 0) return;
  kinematics(theta, vel);
  if (!has_anchor_) return;
  const robot::FramePose& pose = robot::frame_pose(*robot_, rws_, theta, frame_);
  const double delta = n_.dot(pose.position - anchor_);
  theta_c_.noalias() -= (sigma_c_ * delta) * dir_;
  vel_c_.noalias() -= (sigma_ * jn_.dot(vel)) * dir_;
  if (settings_.correction_iterations > 0) {
    // the exact depth correction: Newton steps to the measured pose moved σ_c δ back along n (M^-1-weighted, as d)
    const Vector3 target = pose.position - (sigma_c_ * delta) * n_;
    const robot::Matrix3 rot = pose.rotation;
    for (int it = 0; it < settings_.correction_iterations; ++it) {
      jc_ = robot::frame_jacobian(*robot_, rws_, theta_c_, frame_, pose_c_);
      ec_.head<3>() = target - pose_c_.position;
      ec_.tail<3>() = 0.5 * (pose_c_.rotation.col(0).cross(rot.col(0)) + pose_c_.rotation.col(1).cross(rot.col(1)) +
                             pose_c_.rotation.col(2).cross(rot.col(2)));
      minv_jct_ = m_llt_.solve(jc_.transpose());
      opc_.noalias() = jc_ * minv_jct_;
      opc_ldlt_.compute(opc_);
      ec_ = opc_ldlt_.solve(ec_);
      tmp_.noalias() = minv_jct_ * ec_;
      if (!tmp_.allFinite()) break;
      theta_c_ += tmp_;
    }
  }
}

const Vector& ContactSelection::apply(const Eigen::Ref<const Vector>& theta, const Eigen::Ref<const Vector>& vel,
                                      const Eigen::Ref<const Vector>& tau_11, double force) {
  HMMOTION_CHECK_ARG(tau_11.size() == nv_, "tau_11", "expected ", nv_, " values, got ", tau_11.size());
  HMMOTION_CHECK_ARG(std::isfinite(force), "force", "expected a finite force in N, got ", force);
  tau_ = tau_11;
  if (sigma_ <= 0) return tau_;
  if (!fresh_) kinematics(theta, vel);
  if (lambda_ <= 0) return tau_;
  // dJ_n θd by a forward difference of J_n along θd (exact to O(eps |θd|^2))
  const double vn = vel.norm();
  double jdot_v = 0.0;
  if (vn > 0) {
    const double eps = 1e-6 / std::max(1.0, vn);
    theta_eps_ = theta + eps * vel;
    const Matrix& j2 = robot::frame_jacobian(*robot_, rws_, theta_eps_, frame_);
    tmp_.noalias() = j2.topRows<3>().transpose() * n_;
    jdot_v = (tmp_ - jn_).dot(vel) / eps;
  }
  const Vector& h = robot::nonlinear_effects(*robot_, rws_, theta, vel);
  b_ = settings_.damping;
  if (settings_.contact_stiffness > 0)
    b_ = std::max(b_, settings_.damping_ratio * 2.0 * std::sqrt(settings_.contact_stiffness * lambda_));
  const double xdn = jn_.dot(vel);
  // the gentle release's retraction: back to the reference depth with a stiffness 2 b (time constant 0.5 s),
  // pulling at most |F|, so the pen leaves at most at |F| / b
  const double pull =
      release_t_ >= 0 ? (1.0 - press_) * std::min(std::abs(force), 2.0 * b_ * std::max(0.0, depth_)) : 0.0;
  const double f = jbar_.dot(h - tau_11) + press_ * force - pull - b_ * xdn - lambda_ * jdot_v;
  // the contact observer: what the environment adds to the law's normal dynamics Λ_n ẍ_n = ρ F - b ẋ_n (σ = 1)
  if (sigma_ >= 1.0) {
    const double step = t_ - t_prev_;
    if (obs_ready_ && step > 0) {
      const double raw = press_ * force - pull - b_ * vn_prev_ - lambda_ * (xdn - vn_prev_) / step;
      const double a = std::min(1.0, step / 0.005);
      f_hat_ += a * (raw - f_hat_);
      if (f_hat_ >= 0.5 * std::abs(force) && std::abs(force) > 0) touched_ = true;
    }
    obs_ready_ = true;
  }
  vn_prev_ = xdn;
  t_prev_ = t_;
  tau_.noalias() += (sigma_ * f) * jn_;
  return tau_;
}

}  // namespace hmmotion::control
