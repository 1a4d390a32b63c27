// The particle controller closed around a robot: the filter step (particle_filter.hpp) at the slow reference
// rate 1/Δt and the command law of seed 001 eq. 11 at every (fast) control tick, as on the paper's robot
// (references every 100 ms, torques every 125 µs).
#pragma once

#include <memory>

#include "hmmotion/control/contact_selection.hpp"
#include "hmmotion/control/particle_filter.hpp"

namespace hmmotion::control {

/// Owns a ParticleModel, its workspace and the seed 001 eq. 11 gains; call it at every control tick.
class ParticleController {
 public:
  /// `hmm` (D = 2 nv, [angles; torques]) and `robot` as ParticleModel; the robot must outlive the controller.
  /// `ramp_references`: between two filter steps, seed 001 eq. 11 sees the references moving linearly from the previous
  /// step's to the new one's (first-order hold) instead of jumping at the step (zero-order hold, the default; the
  /// paper does not say which; measurements: docs/notes/control.md).
  ParticleController(const hmm::GaussianHMM& hmm, const robot::Robot& robot, const ParticleSettings& settings,
                     const CommandGains& gains, bool ramp_references = false);

  /// Turn on the contact-normal selection of seed 001 eq. 11 (contact_selection.hpp, an hmmotion extension): the normal
  /// is the direction of -F_des's force part at settings.frame, the pressing force its magnitude, and the phase
  /// estimate the weighted fraction of particles in contact states, Σ_k p_k wrench_profile(q_k). Throws
  /// InvalidArgument naming "settings.wrench" if F_des has no force part.
  void enable_contact_selection(const ContactSelectionSettings& selection);
  /// The selection, or nullptr when it is off.
  const ContactSelection* contact_selection() const { return selection_.get(); }
  /// Gravity compensation of seed 001 eq. 11's PD term (an hmmotion option, off by default): τ_in = W_θ
  /// {PD + G(θ)} + W_τ τ_ref with G at the measured angles (seed 001 eq. 11 as printed leaves the PD to hold W_θ G(θ)
  /// through its error: docs/notes/control.md).
  void set_pd_gravity(bool on) { pd_gravity_ = on; }
  bool pd_gravity() const { return pd_gravity_; }
  /// Torque limits (on by default): every command is clamped to the URDF effort limits of the joints that have
  /// one (finite and positive in the URDF); torque_limited() says whether the last command was. Off: the command
  /// is seed 001 eq. 11's value unchanged (still checked finite).
  void set_torque_limits(bool on) { limit_torques_ = on; }
  bool torque_limits() const { return limit_torques_; }
  /// Whether the last command() clamped at least one joint to its effort limit.
  bool torque_limited() const { return torque_limited_; }
  /// The measured angles and velocities command() accepts: q within the joint limits widened by two turns (4 pi)
  /// and within +-1e3 either way, |v| <= 1e3 (nv each); outside them command() throws InvalidArgument naming "q"
  /// or "v" (a state no robot reaches: a unit or sign error upstream, or a simulation that diverged).
  const Vector& q_lower() const { return q_lo_; }
  const Vector& q_upper() const { return q_hi_; }
  static constexpr double kMaxAbsAngle = 1e3, kMaxAbsVelocity = 1e3;

  /// Σ_k p_k wrench_profile(q_k) after the last filter step: the filter's estimate of being in contact.
  double contact_phase() const { return phase_; }

  /// Start again at time 0 from the measured angles theta0 (nv), at rest; reseeds every RNG stream.
  void reset(const Eigen::Ref<const Vector>& theta0, std::uint64_t seed);

  /// The torque τ_in (nv) for the tick at time t (s, non-decreasing since reset) with measured angles theta and
  /// velocities vel (nv). When t reaches the next reference instant n Δt, the filter steps first with
  /// θ_{t-1} = theta, θ_{t-2} = the angles measured one period earlier, θd_{t-1} = vel. Allocation-free.
  /// Throws InvalidArgument naming "q" / "v" for states outside q_lower()..q_upper() / |v| > 1e3, and
  /// NumericalError if the command is not finite; the command is clamped to the effort limits (set_torque_limits).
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
  Vector grav_;  // (nv) scratch of the depth-corrected gravity (ContactSelectionSettings::depth_gravity)
  bool ramp_ = false;
  std::unique_ptr<ContactSelection> selection_;
  robot::RobotWorkspace rws_;
  bool pd_gravity_ = false;
  bool limit_torques_ = true, torque_limited_ = false;
  Vector q_lo_, q_hi_, effort_;  // (nv) accepted angles; effort limits (+inf where the URDF has none)
  double phase_ = 0.0, press_force_ = 0.0;
  double next_update_ = 0.0, held_ = 0.0;  // held_: s of reference periods skipped by hold_until_contact
  Index n_updates_ = 0;
};

}  // namespace hmmotion::control
