// The particle controller closed around a robot: the filter step (particle_controller.hpp) at the slow reference
// rate 1/Δt and the command law of eq. 11 at every (fast) control tick, as on the paper's robot (references every
// 100 ms, torques every 125 µs).
#pragma once

#include <memory>

#include "hmmotion/control/contact_selection.hpp"
#include "hmmotion/control/particle_controller.hpp"

namespace hmmotion::control {

/// Owns a ParticleModel, its workspace and the eq. 11 gains; call it at every control tick.
class SmcController {
 public:
  /// `hmm` (D = 2 nv, [angles; torques]) and `robot` as ParticleModel; the robot must outlive the controller.
  /// `ramp_references`: between two filter steps, eq. 11 sees the references moving linearly from the previous
  /// step's to the new one's over the period (first-order hold) instead of jumping at the step (zero-order hold);
  /// the paper does not say which. Measured in the drawing experiment: the hold kicks the contact force at every
  /// step (10 Hz spikes of a few N), the ramp's extra period of lag destabilises the loop (the eq. 4 torques pull
  /// towards the sampled angles with a stiffness M / Δt^2 that assumes the angles measured at the step), so the
  /// default is the hold.
  SmcController(const hmm::GaussianHMM& hmm, const robot::Robot& robot, const ParticleSettings& settings,
                const CommandGains& gains, bool ramp_references = false);

  /// Turn on the contact-normal selection of eq. 11 (contact_selection.hpp, an hmmotion extension): the normal
  /// is the direction of -F_des's force part at settings.frame, the pressing force its magnitude, and the phase
  /// estimate the weighted fraction of particles in contact states, Σ_k p_k wrench_profile(q_k). Throws
  /// InvalidArgument naming "settings.wrench" if F_des has no force part.
  void enable_contact_selection(const ContactSelectionSettings& selection);
  /// The selection, or nullptr when it is off.
  const ContactSelection* contact_selection() const { return selection_.get(); }
  /// Gravity compensation of eq. 11's PD term (an hmmotion option, off by default): τ_in = W_θ {PD + G(θ)} +
  /// W_τ τ_ref with G at the measured angles. Eq. 11 as printed applies only W_τ G(θ_ref) of the gravity torque, so
  /// the PD has to hold W_θ G(θ) through its error: a sag of G / (Kp + Kd / Δt) whatever W_θ (measured: ~2 cm at the
  /// pen of the drawing experiment), which also stalls the filter (the arm never reaches the reference, so every
  /// particle needs an acceleration). A PD with gravity compensation is the usual joint PD of a torque-controlled arm.
  void set_pd_gravity(bool on) { pd_gravity_ = on; }
  bool pd_gravity() const { return pd_gravity_; }
  /// Σ_k p_k wrench_profile(q_k) after the last filter step: the filter's estimate of being in contact.
  double contact_phase() const { return phase_; }

  /// Start again at time 0 from the measured angles theta0 (nv), at rest; reseeds every RNG stream.
  void reset(const Eigen::Ref<const Vector>& theta0, std::uint64_t seed);

  /// The torque τ_in (nv) for the tick at time t (s, non-decreasing since reset) with measured angles theta and
  /// velocities vel (nv). When t reaches the next reference instant n Δt, the filter steps first with
  /// θ_{t-1} = theta, θ_{t-2} = the angles measured one period earlier, θd_{t-1} = vel. Allocation-free.
  const Vector& command(double t, const Eigen::Ref<const Vector>& theta, const Eigen::Ref<const Vector>& vel);

  const ParticleModel& model() const { return model_; }
  ParticleWorkspace& workspace() { return ws_; }
  const ParticleResult& result() const { return ws_.result; }
  const CommandGains& gains() const { return gains_; }
  Index n_updates() const { return n_updates_; }

 private:
  ParticleModel model_;
  ParticleWorkspace ws_;
  CommandGains gains_;
  Vector theta_prev_, tau_in_;
  Vector theta_from_, tau_from_, theta_to_, tau_to_, theta_cmd_, tau_cmd_;  // (nv) the ramp's ends and value
  bool ramp_ = false;
  std::unique_ptr<ContactSelection> selection_;
  robot::RobotWorkspace rws_;
  bool pd_gravity_ = false;
  double phase_ = 0.0, press_force_ = 0.0;
  double next_update_ = 0.0;
  Index n_updates_ = 0;
};

}  // namespace hmmotion::control
