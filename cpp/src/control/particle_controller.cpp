#include "hmmotion/control/particle_controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "hmmotion/core/check.hpp"
#include "hmmotion/core/error.hpp"
#include "hmmotion/robot/dynamics.hpp"

namespace hmmotion::control {

ParticleController::ParticleController(const hmm::GaussianHMM& hmm, const robot::Robot& robot,
                                       const ParticleSettings& settings, const CommandGains& gains,
                                       bool ramp_references)
    : model_(hmm, robot, settings.torque_noise),
      ws_(model_, settings),
      gains_(gains),
      ramp_(ramp_references),
      rws_(robot) {
  gains_.validate(model_.nv());
  theta_prev_ = tau_in_ = Vector::Zero(model_.nv());
  theta_from_ = tau_from_ = theta_to_ = tau_to_ = theta_cmd_ = tau_cmd_ = grav_ = Vector::Zero(model_.nv());
  // the states command() accepts and the torques it may send
  const Index nv = model_.nv();
  const robot::Robot& r = model_.robot();
  q_lo_ = Vector::Constant(nv, -kMaxAbsAngle);
  q_hi_ = Vector::Constant(nv, kMaxAbsAngle);
  if (r.nq() == nv && r.lower_position_limit().size() == nv && r.upper_position_limit().size() == nv) {
    constexpr double kTwoTurns = 4.0 * 3.14159265358979323846;
    for (Index i = 0; i < nv; ++i) {
      const double lo = r.lower_position_limit()(i), hi = r.upper_position_limit()(i);
      if (std::isfinite(lo) && std::isfinite(hi) && lo <= hi) {
        q_lo_(i) = std::max(q_lo_(i), lo - kTwoTurns);
        q_hi_(i) = std::min(q_hi_(i), hi + kTwoTurns);
      }
    }
  }
  effort_ = Vector::Constant(nv, std::numeric_limits<double>::infinity());
  if (r.effort_limit().size() == nv)
    for (Index i = 0; i < nv; ++i) {
      const double e = r.effort_limit()(i);
      if (std::isfinite(e) && e > 0.0) effort_(i) = e;
    }
}

void ParticleController::enable_contact_selection(const ContactSelectionSettings& selection) {
  const Vector3 f = ws_.settings().wrench.head<3>();
  HMMOTION_CHECK_ARG(f.allFinite() && f.norm() > 0, "settings.wrench",
                     "the contact-normal selection needs a desired force (F_des's first three values), got zero");
  selection_ = std::make_unique<ContactSelection>(model_.robot(), ws_.settings().frame, Vector3(-f), selection);
  press_force_ = f.norm();
  selection_->reset(0.0);
}

void ParticleController::reset(const Eigen::Ref<const Vector>& theta0, std::uint64_t seed) {
  HMMOTION_CHECK_ARG(theta0.size() == model_.nv(), "theta0", "expected ", model_.nv(), " values, got ", theta0.size());
  check_finite(theta0, "theta0");
  ws_.reset(seed);
  theta_prev_ = theta0;
  next_update_ = held_ = 0.0;
  n_updates_ = 0;
  phase_ = 0.0;
  if (selection_) selection_->reset(0.0);
}

const Vector& ParticleController::command(double t, const Eigen::Ref<const Vector>& theta,
                                          const Eigen::Ref<const Vector>& vel) {
  HMMOTION_CHECK_ARG(std::isfinite(t), "t", "expected a finite time, got ", t);
  const Index nv = model_.nv();
  HMMOTION_CHECK_ARG(theta.size() == nv, "q", "expected ", nv, " values, got ", theta.size());
  HMMOTION_CHECK_ARG(vel.size() == nv, "v", "expected ", nv, " values, got ", vel.size());
  for (Index i = 0; i < nv; ++i) {
    // (written so that NaN fails too)
    if (!(theta(i) >= q_lo_(i) && theta(i) <= q_hi_(i)))
      throw InvalidArgument("q",
                            detail::concat("joint ", i, " is at ", theta(i), ", outside [", q_lo_(i), ", ", q_hi_(i),
                                           "] (the joint limits widened by two turns, at most 1e3): not a state of "
                                           "this robot"));
    if (!(std::abs(vel(i)) <= kMaxAbsVelocity))
      throw InvalidArgument("v", detail::concat("joint ", i, " moves at ", vel(i), ", beyond +-", kMaxAbsVelocity,
                                                ": not a state of this robot"));
  }
  const double dt = ws_.settings().dt;
  // the contact-normal selection moves the measurement back to the reference depth along the normal
  const bool sel = selection_ != nullptr;
  if (sel) selection_->correct(t, phase_, theta, vel);
  using CRef = Eigen::Ref<const Vector>;
  const CRef th = sel ? CRef(selection_->corrected_theta()) : theta;
  const CRef vl = sel ? CRef(selection_->corrected_velocity()) : vel;
  // slow rate: one filter step per reference period (a tick within 1e-9 s of the instant counts)
  if (t + 1e-9 >= next_update_ && sel && selection_->holding()) {
    // the impact-aware approach holds the references until the pen touches (ContactSelectionSettings)
    theta_prev_ = th;
    held_ += dt;
    next_update_ += dt;
  } else if (t + 1e-9 >= next_update_) {
    particle_step(model_, ws_, th, theta_prev_, vl);
    theta_prev_ = th;
    // the ramp starts where the last one was heading (at the first step: the first references)
    theta_from_ = n_updates_ == 0 ? ws_.result.theta_ref : theta_to_;
    tau_from_ = n_updates_ == 0 ? ws_.result.tau_ref : tau_to_;
    theta_to_ = ws_.result.theta_ref;
    tau_to_ = ws_.result.tau_ref;
    ++n_updates_;
    next_update_ = static_cast<double>(n_updates_) * dt + held_;
    const Vector& prof = ws_.settings().wrench_profile;
    phase_ = 0.0;
    for (Index k = 0; k < ws_.settings().n_particles; ++k) phase_ += ws_.p[k] * prof[ws_.q[static_cast<size_t>(k)]];
    if (sel) selection_->set_anchor(ws_.result.theta_ref);
  }
  // fast rate: seed 001 eq. 11 with the references held or ramped over the period
  const double a = ramp_ ? std::min(1.0, std::max(0.0, 1.0 - (next_update_ - t) / dt)) : 1.0;
  theta_cmd_ = theta_from_ + a * (theta_to_ - theta_from_);
  tau_cmd_ = tau_from_ + a * (tau_to_ - tau_from_);
  command_torque(gains_, theta_cmd_, tau_cmd_, th, vl, tau_in_);
  if (pd_gravity_)
    tau_in_.array() += gains_.w_theta.array() * robot::gravity_torques(model_.robot(), rws_, theta).array();
  if (sel && selection_->settings().depth_gravity && selection_->correction_weight() > 0) {
    // W_τ (G(θ) - G(θ_c)): the reference torque's gravity moved from the reference depth to the measured pose
    grav_ = robot::gravity_torques(model_.robot(), rws_, theta);
    grav_ -= robot::gravity_torques(model_.robot(), rws_, selection_->corrected_theta());
    tau_in_.array() += (1.0 - gains_.w_theta.array()) * grav_.array();
  }
  if (sel) tau_in_ = selection_->apply(theta, vel, tau_in_, press_force_);
  if (!tau_in_.allFinite())
    throw NumericalError(detail::concat("ParticleController: the torque command is not finite at t = ", t,
                                        " (the references or gains overflow); not sent"));
  torque_limited_ = false;
  if (limit_torques_)
    for (Index i = 0; i < nv; ++i)
      if (std::abs(tau_in_(i)) > effort_(i)) {
        tau_in_(i) = std::copysign(effort_(i), tau_in_(i));
        torque_limited_ = true;
      }
  return tau_in_;
}

}  // namespace hmmotion::control
