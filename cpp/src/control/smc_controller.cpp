#include "hmmotion/control/smc_controller.hpp"

#include "hmmotion/core/check.hpp"
#include "hmmotion/core/error.hpp"

namespace hmmotion::control {

SmcController::SmcController(const hmm::GaussianHMM& hmm, const robot::Robot& robot, const ParticleSettings& settings,
                             const CommandGains& gains)
    : model_(hmm, robot), ws_(model_, settings), gains_(gains) {
  gains_.validate(model_.nv());
  theta_prev_ = Vector::Zero(model_.nv());
  tau_in_ = Vector::Zero(model_.nv());
}

void SmcController::reset(const Eigen::Ref<const Vector>& theta0, std::uint64_t seed) {
  HMMOTION_CHECK_ARG(theta0.size() == model_.nv(), "theta0", "expected ", model_.nv(), " values, got ", theta0.size());
  check_finite(theta0, "theta0");
  ws_.reset(seed);
  theta_prev_ = theta0;
  next_update_ = 0.0;
  n_updates_ = 0;
}

const Vector& SmcController::command(double t, const Eigen::Ref<const Vector>& theta,
                                     const Eigen::Ref<const Vector>& vel) {
  HMMOTION_CHECK_ARG(std::isfinite(t), "t", "expected a finite time, got ", t);
  const double dt = ws_.settings().dt;
  // slow rate: one filter step per reference period (a tick within 1e-9 s of the instant counts)
  if (t + 1e-9 >= next_update_) {
    particle_step(model_, ws_, theta, theta_prev_, vel);
    theta_prev_ = theta;
    ++n_updates_;
    next_update_ = static_cast<double>(n_updates_) * dt;
  }
  // fast rate: eq. 11
  command_torque(gains_, ws_.result.theta_ref, ws_.result.tau_ref, theta, vel, tau_in_);
  return tau_in_;
}

}  // namespace hmmotion::control
