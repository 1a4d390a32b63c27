// Contact-normal selection for the command law of eq. 11: an hmmotion extension of seed 001 (hybrid position /
// force control in the operational-space form of Khatib 1987, with Raibert and Craig's selection of a force
// direction), for a board that is not where it was during training.
//
// Why. Eq. 11 mixes a joint PD towards θ_ref with the reference torque τ_ref. The reference angles come from the
// HMM, i.e. from where the board was in the demonstrations; if the board is moved along its normal, the PD holds
// the pen at the old depth with a stiffness of several hundred N/m, and the contact force is set by the spring,
// not by F_des: measured, on a board moved 5 mm away the pen no longer touches it, on one moved 5 mm closer it
// presses with 20 N. The paper's text says what should happen: the torques of eq. 4 "are equivalent to the reaction
// force that should come from the board ... when the board is distant ... the computed joint torques move the end
// effector toward the board until it balances with the reaction force". That needs the pen to be free along the
// normal while the HMM keeps the motion in the board plane.
//
// What, with n the unit direction the robot presses in (minus the force part of F_des), J_n = n^T J_v(θ) (1 x nv,
// the contact frame's linear Jacobian), M(θ) the inertia, Λ_n = 1 / (J_n M^-1 J_n^T) the effective mass along n
// and J̄_n = M^-1 J_n^T Λ_n (the dynamically consistent inverse), and a selection weight σ in [0, 1]:
//   1. the measurement the filter and the PD see is moved back along the normal to the depth of the last
//      reference: θ_c = θ - σ d δ, θd_c = θd - σ d (J_n θd), where δ = n^T (x(θ) - x(θ_ref)) and d = J^#[n; 0]
//      is the joint motion that moves the contact frame along n alone (no tangential motion, no rotation;
//      J^# = M^-1 J^T (J M^-1 J^T)^-1 for the full 6 x nv Jacobian). The filter's accelerations (eqs. 3-4) and the
//      PD then see no spurious normal offset.
//   2. τ_11 from eq. 11 on (θ_c, θd_c), and
//         τ_in = τ_11 + σ J_n^T f,  f = J̄_n^T (h(θ, θd) - τ_11) + F - b (J_n θd) - Λ_n (dJ_n θd)
//      with h = C θd + G the non-linear effects at the measured state, F the pressing force and b a damping
//      (N s / m) that sets the approach speed F / b. With σ = 1, the contact frame's acceleration along n is
//      exactly (F - b ẋ_n) / Λ_n whatever τ_11 (free space), and on a frictionless board at rest the contact
//      force equals F: τ_11 acts only in the directions that do not accelerate the contact frame along n.
// σ follows the controller's phase estimate: it ramps (over `switch_time`) to 1 while the estimated fraction of
// contact (Σ_k p_k profile(q_k) for the particle filter) is at least 1/2 and to 0 below it.
//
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
  /// within switch_time), so the PD pulls the pen back to the reference depth smoothly instead of at once (measured:
  /// fading it over 0.5 s still let the torque reference yank the arm off a board 5 cm away at 1.5 rad/s and left it
  /// oscillating in the final state; 2 s returns it calmly).
  double release_time = 2.0;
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
  double sigma_ = 0.0, sigma_c_ = 0.0, t_ = 0.0, lambda_ = 0.0;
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
};

}  // namespace hmmotion::control
