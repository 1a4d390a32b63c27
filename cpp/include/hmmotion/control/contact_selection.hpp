// Contact-normal selection for the command law of seed 001 eq. 11: an hmmotion extension (hybrid position /
// force control in Khatib's operational-space form) for a contact surface that is not where it was in training.
//
// With n the unit pressing direction, J_n = n^T J_v(θ) (1 x nv), Λ_n = 1 / (J_n M^-1 J_n^T) and a selection
// weight σ in [0, 1] that follows the filter's contact-phase estimate (ramped over settings.switch_time):
//   1. correct(): the measurement moves back along n to the last reference's depth,
//      θ_c = θ - σ d δ, θd_c = θd - σ d (J_n θd), with δ = n^T (x(θ) - x(θ_ref)) and d = J^# [n; 0];
//   2. apply(): τ_in = τ_11 + σ J_n^T f, f = J̄_n^T (h(θ, θd) - τ_11) + ρ F - b (J_n θd) - Λ_n (dJ_n θd),
//      with τ_11 seed 001 eq. 11 on (θ_c, θd_c), h = C θd + G, F the pressing force, b settings.damping (or, with
//      the impact-aware approach, max(damping, ζ 2 sqrt(k Λ_n))) and ρ = 1 (or the gentle release's ramp to 0).
// Why, the derivation and the measurements behind the defaults: docs/notes/control.md.
// Allocation-free after construction; one instance per controller (not shareable between threads).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "hmmotion/core/types.hpp"
#include "hmmotion/robot/robot.hpp"

namespace hmmotion::control {

using robot::Vector3;

struct ContactSelectionSettings {
  double damping = 100.0;     ///< b (N s / m) along the normal while selected: approach speed F / b
  double switch_time = 0.05;  ///< s: σ ramps between 0 and 1 over this time; 0 switches at once
  /// s: after the contact phase the depth correction of step 1 fades out over this time (the force channel stops
  /// within switch_time), so the PD pulls the pen back to the reference depth smoothly (docs/notes/control.md).
  double release_time = 2.0;
  // The impact-aware approach and the gentle release (an hmmotion extension; all off by default, which is the
  // selection above unchanged; derivation and measurements: docs/notes/control.md, "The impact-aware approach").
  /// k (N/m), the contact stiffness the pen will meet; > 0 turns the impact-aware approach on: while selected the
  /// normal damping is b = max(damping, damping_ratio 2 sqrt(k Λ_n)), so the pen approaches at F / b and the
  /// contact (pen mass Λ_n on the spring k, the controller's damping b) is at least critically damped: the force
  /// rises to F without overshoot instead of ringing up to F (1 + sqrt(k Λ_n) / b). 0: off.
  double contact_stiffness = 0.0;
  /// ζ of the impact-aware approach's damping (used only when contact_stiffness > 0).
  double damping_ratio = 1.0;
  /// s: the gentle release. When the contact phase ends, the pressing force ramps from F to 0 over this time
  /// while σ stays 1; meanwhile the force channel pulls the pen back towards the reference depth (the anchor) with
  /// min(|F|, 2 b δ) (1 - ρ), so it lifts off at most at |F| / b, and σ ramps to 0 once δ < 5 mm (or after
  /// hold_timeout). When the phase comes back, the force steps back to F. 0: off (σ ramps off at once, the force
  /// with it, and seed 001 eq. 11's reference torque, which still holds part of F_des, meets an undamped pen).
  double release_force_time = 0.0;
  /// Hold the references while approaching (read by ParticleController): from σ = 1 until the contact observer
  /// says the board is touched (or hold_timeout s have passed), the filter does not step, so the motion waits for
  /// the pen instead of drawing in the air while it approaches slowly. false: off.
  bool hold_until_contact = false;
  /// s: the longest hold (a board that is not there must not stop the motion) and the longest retraction; > 0.
  double hold_timeout = 5.0;
  /// The exact depth correction (an hmmotion extension, issue 21): after the linear step θ_c = θ - σ_c d δ of
  /// step 1, this many Newton steps θ_c += M^-1 J_c^T (J_c M^-1 J_c^T)^-1 e with J_c = J(θ_c) and e the 6-D error
  /// from the pose at θ_c to the measured pose moved σ_c δ back along n (orientation unchanged), so θ_c is the
  /// moved pose itself and not its first-order extrapolation, whose curvature term (∂d/∂θ) δ stiffens the PD
  /// negatively near an outstretched arm when δ is several cm (docs/notes/control.md, "The exact depth
  /// correction"). 0: off (step 1 as printed above); at most 10.
  int correction_iterations = 0;
  /// The depth-corrected gravity (an hmmotion extension, issue 21; read by ParticleController): seed 001 eq. 11's
  /// reference torque W_τ τ_ref carries the gravity of the reference pose, at the training depth; with this on the
  /// controller adds W_τ (G(θ) - G(θ_c)) to τ_11 (before the selection's force channel, which keeps it off the
  /// normal), so the in-plane gravity is that of the measured pose: without it an arm reaching a board 10 cm beyond
  /// the demonstrations' sags 1-2 cm in the plane (docs/notes/control.md). false: off.
  bool depth_gravity = false;
  /// Throws InvalidArgument naming the field unless all are finite and >= 0.
  void validate() const;
};

class ContactSelection {
 public:
  /// `frame` (Robot::frame_id) is the contact frame, `normal` (3, world, any non-zero length) the direction the
  /// robot presses in. Throws InvalidArgument naming "robot" (floating base), "normal" or "settings.*".
  ContactSelection(const robot::Robot& robot, Index frame, const Vector3& normal,
                   const ContactSelectionSettings& settings = {});

  /// Back to σ = 0 and no anchor, at time t0.
  void reset(double t0 = 0.0);

  /// Step σ to time t towards 1 if `phase` >= 0.5, else towards 0, and write the corrected measurement
  /// (corrected_theta(), corrected_velocity()) for theta, vel (nv). Call once per tick, before the command.
  void correct(double t, double phase, const Eigen::Ref<const Vector>& theta, const Eigen::Ref<const Vector>& vel);

  /// The anchor depth: the contact frame's position at the reference angles theta_ref (nv). Call after each new
  /// reference; until the first call there is no correction.
  void set_anchor(const Eigen::Ref<const Vector>& theta_ref);

  /// τ_in (nv) from τ_11 (nv) at the measured theta, vel (the same as given to correct()) with pressing force
  /// `force` (N, along the normal). Returns tau_11 unchanged while σ = 0.
  const Vector& apply(const Eigen::Ref<const Vector>& theta, const Eigen::Ref<const Vector>& vel,
                      const Eigen::Ref<const Vector>& tau_11, double force);

  double sigma() const { return sigma_; }
  /// The pressing force's weight in [0, 1]: 1 unless the gentle release (settings.release_force_time) ramps it down.
  double press_weight() const { return press_; }
  /// The normal damping b (N s / m) of the last apply() with σ > 0 (settings.damping, or the impact-aware value).
  double normal_damping() const { return b_; }
  /// The contact observer (σ = 1 only, else 0): the normal force the environment applies, estimated from the law's
  /// own normal dynamics, f̂ = ρ F - b ẋ_n - Λ_n ẍ_n (ẍ_n by a difference of ẋ_n over the tick), low-passed
  /// over 5 ms. In free space it is zero by construction; at rest on a board it is the contact force.
  double contact_estimate() const { return f_hat_; }
  /// Whether f̂ has reached half the pressing force since σ last rose (latched until σ falls to 0).
  bool touched() const { return touched_; }
  /// Whether the references should be held now (settings.hold_until_contact): σ = 1, the phase asks for contact,
  /// not touched() yet and held for less than settings.hold_timeout.
  bool holding() const;
  /// The weight of the depth correction: σ while it rises, then fading over settings.release_time.
  double correction_weight() const { return sigma_c_; }
  const Vector& corrected_theta() const { return theta_c_; }
  const Vector& corrected_velocity() const { return vel_c_; }
  const Vector3& normal() const { return n_; }
  const ContactSelectionSettings& settings() const { return settings_; }
  /// Λ_n (kg) at the last correct() with σ > 0.
  double effective_mass() const { return lambda_; }

 private:
  void kinematics(const Eigen::Ref<const Vector>& theta, const Eigen::Ref<const Vector>& vel);

  const robot::Robot* robot_;
  Index frame_;
  Vector3 n_;
  ContactSelectionSettings settings_;
  robot::RobotWorkspace rws_;
  double sigma_ = 0.0, sigma_c_ = 0.0, t_ = 0.0, lambda_ = 0.0, press_ = 1.0, b_ = 0.0;
  double f_hat_ = 0.0, vn_prev_ = 0.0, t_prev_ = 0.0, t_full_ = -1.0;  // observer state; t_full_: when σ reached 1
  bool touched_ = false, want_ = false, obs_ready_ = false;
  double depth_ = 0.0, release_t_ = -1.0;      // δ at the last correct(); when the gentle release began (-1: not)
  static constexpr double kRetracted = 0.005;  // m: the release's retraction ends this close to the reference depth
  bool has_anchor_ = false, fresh_ = false;
  Vector3 anchor_ = Vector3::Zero();
  Index nv_;
  // scratch (nv or 6 x nv), preallocated
  Matrix j6_, minv_j6t_;
  Eigen::Matrix<double, 6, 6> op_;
  Eigen::LDLT<Eigen::Matrix<double, 6, 6>> op_ldlt_;
  Eigen::LLT<Matrix> m_llt_;
  Vector jn_, jbar_, dir_, theta_c_, vel_c_, tmp_, theta_eps_, tau_;
  Eigen::Matrix<double, 6, 1> e6_;
  // the exact depth correction's scratch (settings.correction_iterations)
  Matrix jc_, minv_jct_;
  Eigen::Matrix<double, 6, 6> opc_;
  Eigen::LDLT<Eigen::Matrix<double, 6, 6>> opc_ldlt_;
  Eigen::Matrix<double, 6, 1> ec_;
  robot::FramePose pose_c_;
};

}  // namespace hmmotion::control
