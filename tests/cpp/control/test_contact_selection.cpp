// The contact-normal selection of seed 001 eq. 11 (contact_selection.hpp) on the 7-DOF Panda, checked against
// Pinocchio's forward dynamics: with the selection on, the contact frame accelerates along the normal as (F - b ẋ_n) /
// Λ_n whatever the seed 001 eq. 11 torque (free space); on a rigid frictionless contact at rest the contact force is F;
// the corrected measurement sits at the anchor's depth without moving the frame tangentially or rotating it; the
// selection ramps with the phase estimate; σ = 0 leaves seed 001 eq. 11 alone; bad input names the argument; the
// ParticleController with the selection allocates nothing per tick.
#define BOOST_TEST_MODULE control_contact_selection
#include <boost/test/unit_test.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "fixtures.hpp"
#include "hmmotion/control/contact_selection.hpp"
#include "hmmotion/control/particle_controller.hpp"
#include "hmmotion/robot/dynamics.hpp"
#include "hmmotion/robot/kinematics.hpp"

using namespace hmmotion;
using namespace hmmotion::control;
using namespace hmmotion::robot;
using namespace hmmotion::robot::test;
using namespace hmmotion::control::test;

#include "../robot/alloc_counter.hpp"

namespace {

Vector random_vec(std::mt19937& g, Index n, double s) {
  std::normal_distribution<double> d(0.0, s);
  Vector v(n);
  for (Index i = 0; i < n; ++i) v[i] = d(g);
  return v;
}

// J_n(θ) (nv): the normal row of the contact frame's linear Jacobian
Vector normal_row(Panda& p, const Vector& q, const Vector3& n) {
  return frame_jacobian(p.robot, p.ws, q, p.tcp).topRows<3>().transpose() * n;
}

ContactSelectionSettings instant(double damping) {
  ContactSelectionSettings s;
  s.damping = damping;
  s.switch_time = 0.0;
  return s;
}

}  // namespace

BOOST_AUTO_TEST_CASE(free_space_normal_acceleration_is_the_commanded_force_over_the_effective_mass) {
  Panda p;
  std::mt19937 g(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Vector3 n = random_vec(g, 3, 1.0).normalized();
    const Vector q = q_ready() + random_vec(g, 7, 0.2), v = random_vec(g, 7, 0.5), tau11 = random_vec(g, 7, 5.0);
    const double F = 10.0, b = 80.0;
    ContactSelection sel(p.robot, p.tcp, n, instant(b));
    sel.correct(0.0, 1.0, q, v);
    BOOST_TEST(sel.sigma() == 1.0);
    const Vector tau = sel.apply(q, v, tau11, F);
    const Vector a = forward_dynamics(p.robot, p.ws, q, v, tau);
    // the normal acceleration of the frame: J_n a + dJ_n v (central difference)
    const double eps = 1e-6;
    const Vector jn = normal_row(p, q, n);
    const double jdot_v = (normal_row(p, q + eps * v, n) - normal_row(p, q - eps * v, n)).dot(v) / (2 * eps);
    const double acc = jn.dot(a) + jdot_v;
    const Eigen::LLT<Matrix> llt(mass_matrix(p.robot, p.ws, q));
    const double lambda = 1.0 / jn.dot(llt.solve(jn));
    const double expected = (F - b * jn.dot(v)) / lambda;
    BOOST_TEST(std::abs(sel.effective_mass() - lambda) < 1e-9 * lambda);
    BOOST_TEST(std::abs(acc - expected) < 1e-4 * (1.0 + std::abs(expected)), "acc " << acc << " expected " << expected);
  }
}

BOOST_AUTO_TEST_CASE(rigid_contact_at_rest_presses_with_the_commanded_force_whatever_tau_11) {
  Panda p;
  std::mt19937 g(5);
  const Vector3 n(1.0, 0.0, 0.0);
  const Vector v = Vector::Zero(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Vector q = q_ready() + random_vec(g, 7, 0.2), tau11 = random_vec(g, 7, 20.0);
    ContactSelection sel(p.robot, p.tcp, n, instant(100.0));
    sel.correct(0.0, 0.9, q, v);
    const Vector tau = sel.apply(q, v, tau11, 10.0);
    // a rigid contact along n keeps J_n a = 0: M a = τ - h - J_n^T λ gives λ = Λ_n J_n M^-1 (τ - h)
    const Vector jn = normal_row(p, q, n);
    const Vector h = nonlinear_effects(p.robot, p.ws, q, v);
    const Eigen::LLT<Matrix> llt(mass_matrix(p.robot, p.ws, q));
    const double lambda = 1.0 / jn.dot(llt.solve(jn));
    const double pressing = lambda * jn.dot(llt.solve(tau - h));
    BOOST_TEST(std::abs(pressing - 10.0) < 1e-8, "pressing " << pressing);
  }
}

BOOST_AUTO_TEST_CASE(the_corrected_measurement_sits_at_the_anchor_depth_without_tangential_motion) {
  Panda p;
  const Vector3 n(1.0, 0.0, 0.0);
  ContactSelection sel(p.robot, p.tcp, n, instant(100.0));
  const Vector q_ref = q_ready();
  sel.set_anchor(q_ref);
  const FramePose ref = frame_pose(p.robot, p.ws, q_ref, p.tcp);
  // the measurement: the reference moved 1 mm along the normal and 2 mm sideways
  Matrix j = frame_jacobian(p.robot, p.ws, q_ref, p.tcp);
  Vector6 dx = Vector6::Zero();
  dx << 0.001, 0.002, 0.0, 0.0, 0.0, 0.0;
  const Vector q = q_ref + j.transpose() * (j * j.transpose()).ldlt().solve(dx);
  const FramePose meas = frame_pose(p.robot, p.ws, q, p.tcp);
  sel.correct(0.0, 1.0, q, Vector::Zero(7));
  const FramePose corr = frame_pose(p.robot, p.ws, sel.corrected_theta(), p.tcp);
  // depth back at the anchor's, the sideways offset and the orientation of the measurement kept (to second order)
  BOOST_TEST(std::abs(n.dot(corr.position - ref.position)) < 2e-6);
  BOOST_TEST(std::abs((corr.position - meas.position)[1]) < 2e-6);
  BOOST_TEST(std::abs((corr.position - meas.position)[2]) < 2e-6);
  BOOST_TEST((corr.rotation - meas.rotation).cwiseAbs().maxCoeff() < 1e-5);
  // the corrected velocity has no normal component
  const Vector v = (Vector(7) << 0.1, -0.2, 0.3, 0.1, 0.0, -0.1, 0.2).finished();
  sel.correct(0.001, 1.0, q, v);
  BOOST_TEST(std::abs(normal_row(p, q, n).dot(sel.corrected_velocity())) < 1e-10);
}

BOOST_AUTO_TEST_CASE(the_exact_depth_correction_reaches_the_moved_pose_10_cm_deep) {
  // issue 21: the measurement 10 cm beyond the anchor along the normal (and 2 cm sideways). The linear correction
  // θ - d δ misses the anchor depth and the measured orientation by its second-order term; with Newton steps the
  // corrected pose is the measured one moved δ back along n
  Panda p;
  const Vector3 n(1.0, 0.0, 0.0);
  const Vector q_ref = q_ready();
  const FramePose ref = frame_pose(p.robot, p.ws, q_ref, p.tcp);
  // walk the reference 10 cm along n and 2 cm along y by small least-squares IK steps (orientation kept)
  Vector q = q_ref;
  for (int k = 0; k < 200; ++k) {
    const FramePose now = frame_pose(p.robot, p.ws, q, p.tcp);
    Vector6 e = Vector6::Zero();
    e.head<3>() = ref.position + Vector3(0.10, 0.02, 0.0) - now.position;
    for (int c = 0; c < 3; ++c) e.tail<3>() += 0.5 * now.rotation.col(c).cross(ref.rotation.col(c));
    const Matrix j = frame_jacobian(p.robot, p.ws, q, p.tcp);
    q += j.transpose() * (j * j.transpose() + 1e-9 * Matrix::Identity(6, 6)).ldlt().solve(e);
  }
  const FramePose meas = frame_pose(p.robot, p.ws, q, p.tcp);
  BOOST_REQUIRE(std::abs(n.dot(meas.position - ref.position) - 0.10) < 1e-6);
  double linear_error = 0.0;
  for (int iterations : {0, 3}) {
    ContactSelectionSettings s = instant(100.0);
    s.correction_iterations = iterations;
    ContactSelection sel(p.robot, p.tcp, n, s);
    sel.set_anchor(q_ref);
    sel.correct(0.0, 1.0, q, Vector::Zero(7));
    const FramePose corr = frame_pose(p.robot, p.ws, sel.corrected_theta(), p.tcp);
    const Vector3 target = meas.position - 0.10 * n;
    const double err =
        std::max((corr.position - target).cwiseAbs().maxCoeff(), (corr.rotation - meas.rotation).cwiseAbs().maxCoeff());
    if (iterations == 0) {
      linear_error = err;
      BOOST_TEST(err > 1e-3, "the linear correction's error " << err);  // what the Newton steps remove
    } else {
      BOOST_TEST(err < 1e-8, "exact correction error " << err << " (linear " << linear_error << ")");
    }
  }
  ContactSelectionSettings bad;
  bad.correction_iterations = 11;
  BOOST_TEST(arg_of([&] { bad.validate(); }) == "settings.correction_iterations");
}

BOOST_AUTO_TEST_CASE(sigma_ramps_with_the_phase_and_zero_leaves_eq11_alone) {
  Panda p;
  ContactSelectionSettings s;
  s.switch_time = 0.05;
  ContactSelection sel(p.robot, p.tcp, Vector3(1, 0, 0), s);
  const Vector q = q_ready(), v = Vector::Constant(7, 0.1), tau11 = Vector::Constant(7, 3.0);
  sel.correct(0.0, 0.2, q, v);
  BOOST_TEST(sel.sigma() == 0.0);
  BOOST_TEST((sel.apply(q, v, tau11, 10.0) - tau11).cwiseAbs().maxCoeff() == 0.0);
  BOOST_TEST((sel.corrected_theta() - q).cwiseAbs().maxCoeff() == 0.0);
  for (int k = 1; k <= 10; ++k) sel.correct(k * 0.001, 0.7, q, v);
  BOOST_TEST(std::abs(sel.sigma() - 0.2) < 1e-12);
  for (int k = 11; k <= 100; ++k) sel.correct(k * 0.001, 0.7, q, v);
  BOOST_TEST(sel.sigma() == 1.0);
  BOOST_TEST(sel.correction_weight() == 1.0);
  for (int k = 101; k <= 120; ++k) sel.correct(k * 0.001, 0.3, q, v);
  BOOST_TEST(std::abs(sel.sigma() - 0.6) < 1e-9);
  // the depth correction fades over release_time (2 s by default), not with σ
  BOOST_TEST(std::abs(sel.correction_weight() - (1.0 - 0.02 / s.release_time)) < 1e-9);
  for (int k = 121; k <= 1120; ++k) sel.correct(k * 0.001, 0.3, q, v);
  BOOST_TEST(sel.sigma() == 0.0);
  BOOST_TEST(std::abs(sel.correction_weight() - (1.0 - 1.02 / s.release_time)) < 1e-9);
  sel.reset(0.0);
  BOOST_TEST(sel.sigma() == 0.0);
}

BOOST_AUTO_TEST_CASE(bad_input_names_the_argument) {
  Panda p;
  BOOST_TEST(arg_of([&] { ContactSelection s(p.robot, p.tcp, Vector3::Zero()); }) == "normal");
  ContactSelectionSettings bad;
  bad.damping = -1;
  BOOST_TEST(arg_of([&] { ContactSelection s(p.robot, p.tcp, Vector3(1, 0, 0), bad); }) == "settings.damping");
  bad = ContactSelectionSettings();
  bad.switch_time = std::nan("");
  BOOST_TEST(arg_of([&] { ContactSelection s(p.robot, p.tcp, Vector3(1, 0, 0), bad); }) == "settings.switch_time");
  bad = ContactSelectionSettings();
  bad.release_time = -0.1;
  BOOST_TEST(arg_of([&] { ContactSelection s(p.robot, p.tcp, Vector3(1, 0, 0), bad); }) == "settings.release_time");
  BOOST_TEST(arg_of([&] { ContactSelection s(p.robot, 100000, Vector3(1, 0, 0)); }) == "frame");
  ContactSelection sel(p.robot, p.tcp, Vector3(1, 0, 0));
  BOOST_TEST(arg_of([&] { sel.correct(0.0, std::nan(""), q_ready(), Vector::Zero(7)); }) == "phase");
  BOOST_TEST(arg_of([&] { sel.correct(0.0, 1.0, Vector::Zero(6), Vector::Zero(7)); }) == "theta");
  BOOST_TEST(arg_of([&] { sel.apply(q_ready(), Vector::Zero(7), Vector::Zero(7), std::nan("")); }) == "force");
  Vector nan = q_ready();
  nan[2] = std::nan("");
  BOOST_TEST(arg_of([&] { sel.set_anchor(nan); }) == "theta_ref");
  // the ParticleController needs a desired force to select along
  hmm::GaussianHMM m = hmm::GaussianHMM::make(hmm::Topology::left_to_right(2), 14, hmm::CovarianceType::Full);
  for (Index s = 0; s < 2; ++s) {
    m.means.row(s).head(7) = q_ready().transpose();
    m.covariances[static_cast<size_t>(s)] = Matrix::Identity(14, 14);
  }
  ParticleSettings ps;
  ps.n_particles = 10;
  ps.frame = p.tcp;
  CommandGains gains;
  gains.kp = gains.kd = Vector::Constant(7, 10.0);
  gains.w_theta = Vector::Constant(7, 0.5);
  ParticleController ctl(m, p.robot, ps, gains);
  BOOST_TEST(arg_of([&] { ctl.enable_contact_selection(ContactSelectionSettings()); }) == "settings.wrench");
}

namespace {

// The pen approaches a board of known stiffness: a spring k along n at the pen tip with no damping of its own (the
// rigid board), its face `distance` m ahead of the pen at rest at q_ready(). The selection is on from the start
// (phase 1, no anchor: no depth correction), τ_11 holds the posture (gravity and a joint PD, which the selection
// must keep off the normal), Pinocchio's forward dynamics with the contact wrench at 1 kHz (semi-implicit Euler).
// Returns the largest force in the first 0.3 s of contact (NaN without contact within 10 s) and the force 0.3 s in.
struct Approach {
  double peak = std::nan(""), settled = std::nan("");
};

Approach approach(Panda& p, const ContactSelectionSettings& s, double distance, double k) {
  const Vector3 n(1.0, 0.0, 0.0);
  const double F = 10.0, h = 1e-3;
  Vector q = q_ready(), v = Vector::Zero(7);
  const double face = frame_pose(p.robot, p.ws, q, p.tcp).position.x() + distance;
  ContactSelection sel(p.robot, p.tcp, n, s);
  Approach out;
  int first = -1;
  for (int i = 0; i < 10000; ++i) {
    sel.correct(i * h, 1.0, q, v);
    const Vector tau11 = gravity_torques(p.robot, p.ws, q) + 50.0 * (q_ready() - q) - 5.0 * v;
    const Vector tau = sel.apply(q, v, tau11, F);
    const double pen = frame_pose(p.robot, p.ws, q, p.tcp).position.x() - face;
    const double f = pen > 0 ? k * pen : 0.0;
    if (f > 0 && first < 0) first = i;
    if (first >= 0) {
      out.peak = std::isnan(out.peak) ? f : std::max(out.peak, f);
      if (i - first == 300) {
        out.settled = f;
        return out;
      }
    }
    Vector6 w = Vector6::Zero();
    w.head<3>() = -f * n;  // the board pushes the pen back
    v += h * forward_dynamics(p.robot, p.ws, q, v, tau, p.tcp, w);
    q += h * v;
  }
  return out;
}

}  // namespace

BOOST_AUTO_TEST_CASE(impact_aware_approach_stays_under_the_bound_from_0_to_10_cm) {
  // issue 21: a pen meeting a 2e4 N/m board (the C++ demo's) presses at most 15 N in the first 0.3 s of contact
  // for approach distances 0 to 10 cm; the selection without the extension rings up far beyond it
  Panda p;
  const double k = 2e4;
  ContactSelectionSettings on = instant(100.0), off = instant(100.0);
  on.contact_stiffness = k;
  for (const double d : {0.0, 0.01, 0.025, 0.05, 0.075, 0.10}) {
    const Approach a = approach(p, on, d, k);
    BOOST_TEST(a.peak <= 15.0, "distance " << d << " m: peak " << a.peak << " N");
    BOOST_TEST(a.peak >= 9.0, "distance " << d << " m: peak " << a.peak << " N (it must press)");
    BOOST_TEST(std::abs(a.settled - 10.0) < 1.0, "distance " << d << " m: force after 0.3 s " << a.settled);
    if (d >= 0.025) {
      const Approach b = approach(p, off, d, k);
      BOOST_TEST(b.peak > 15.0, "distance " << d << " m without the extension: peak " << b.peak << " N");
    }
  }
}

BOOST_AUTO_TEST_CASE(with_the_extension_off_the_law_is_unchanged) {
  // the defaults are the selection as before issue 21: normal damping = settings.damping whatever the stiffness
  // the extension would assume, full force until σ falls, σ falling at once when the phase ends
  Panda p;
  std::mt19937 g(11);
  const Vector3 n(1.0, 0.0, 0.0);
  const ContactSelectionSettings def;
  BOOST_TEST(def.contact_stiffness == 0.0);
  BOOST_TEST(def.release_force_time == 0.0);
  BOOST_TEST(def.correction_iterations == 0);
  BOOST_TEST(!def.depth_gravity);
  for (int trial = 0; trial < 10; ++trial) {
    const Vector q = q_ready() + random_vec(g, 7, 0.2), v = random_vec(g, 7, 0.5), tau11 = random_vec(g, 7, 5.0);
    ContactSelectionSettings s = instant(100.0);
    ContactSelection a(p.robot, p.tcp, n, s);
    s.damping_ratio = 3.0;  // ignored while contact_stiffness is 0
    ContactSelection b(p.robot, p.tcp, n, s);
    a.correct(0.0, 1.0, q, v);
    b.correct(0.0, 1.0, q, v);
    const Vector ta = a.apply(q, v, tau11, 10.0), tb = b.apply(q, v, tau11, 10.0);
    BOOST_TEST((ta - tb).cwiseAbs().maxCoeff() == 0.0);
    BOOST_TEST(a.normal_damping() == 100.0);
    // σ = 0 at once when the phase ends (switch_time 0), eq. 11 unchanged
    a.correct(0.001, 0.2, q, v);
    BOOST_TEST(a.sigma() == 0.0);
    BOOST_TEST((a.apply(q, v, tau11, 10.0) - tau11).cwiseAbs().maxCoeff() == 0.0);
  }
  // the old approach, pinned: on the 2e4 N/m board 5 cm away the pen still rings past the 15 N bound (measured
  // 17.6 N) and settles at F
  const Approach old = approach(p, instant(100.0), 0.05, 2e4);
  BOOST_TEST(old.peak > 15.0, "peak " << old.peak);
  BOOST_TEST(old.peak < 20.0, "peak " << old.peak);
  BOOST_TEST(std::abs(old.settled - 10.0) < 2.0, "settled " << old.settled);
}

BOOST_AUTO_TEST_CASE(gentle_release_ramps_the_force_down_before_sigma_falls) {
  Panda p;
  ContactSelectionSettings s;
  s.switch_time = 0.05;
  s.release_force_time = 0.3;
  s.contact_stiffness = 2e4;
  ContactSelection sel(p.robot, p.tcp, Vector3(1, 0, 0), s);
  const Vector q = q_ready(), v = Vector::Zero(7), tau11 = Vector::Zero(7);
  for (int k = 0; k <= 100; ++k) sel.correct(k * 0.001, 0.9, q, v);
  BOOST_TEST(sel.sigma() == 1.0);
  BOOST_TEST(sel.press_weight() == 1.0);
  // the phase ends at 0.1 s: the force ramps to zero over 0.3 s while σ stays 1
  for (int k = 101; k <= 250; ++k) sel.correct(k * 0.001, 0.1, q, v);
  BOOST_TEST(std::abs(sel.press_weight() - 0.5) < 1e-9);
  BOOST_TEST(sel.sigma() == 1.0);
  // the pressing force applied is the ramped one: at rest the normal share of the command is press_weight F
  const Vector jn = normal_row(p, q, Vector3(1, 0, 0));
  const Vector tau = sel.apply(q, v, tau11, 10.0);
  const Vector h = nonlinear_effects(p.robot, p.ws, q, v);
  const Eigen::LLT<Matrix> llt(mass_matrix(p.robot, p.ws, q));
  const double lambda = 1.0 / jn.dot(llt.solve(jn));
  BOOST_TEST(std::abs(lambda * jn.dot(llt.solve(tau - h)) - 5.0) < 1e-8);
  BOOST_TEST(sel.normal_damping() >= 2.0 * std::sqrt(2e4 * lambda) - 1e-9);
  for (int k = 251; k <= 402; ++k) sel.correct(k * 0.001, 0.1, q, v);
  BOOST_TEST(sel.press_weight() == 0.0);
  for (int k = 401; k <= 460; ++k) sel.correct(k * 0.001, 0.1, q, v);
  BOOST_TEST(sel.sigma() == 0.0);
  BOOST_TEST(sel.press_weight() == 1.0);  // ready for the next contact
  // the phase back during a release: the force steps back at once
  for (int k = 461; k <= 600; ++k) sel.correct(k * 0.001, 0.9, q, v);
  for (int k = 601; k <= 700; ++k) sel.correct(k * 0.001, 0.1, q, v);
  BOOST_TEST(sel.press_weight() < 1.0);
  sel.correct(0.701, 0.9, q, v);
  BOOST_TEST(sel.press_weight() == 1.0);
  BOOST_TEST(sel.sigma() == 1.0);
  ContactSelectionSettings bad;
  bad.contact_stiffness = -1;
  BOOST_TEST(arg_of([&] { ContactSelection x(p.robot, p.tcp, Vector3(1, 0, 0), bad); }) ==
             "settings.contact_stiffness");
  bad = ContactSelectionSettings();
  bad.damping_ratio = std::nan("");
  BOOST_TEST(arg_of([&] { ContactSelection x(p.robot, p.tcp, Vector3(1, 0, 0), bad); }) == "settings.damping_ratio");
  bad = ContactSelectionSettings();
  bad.release_force_time = -0.5;
  BOOST_TEST(arg_of([&] { ContactSelection x(p.robot, p.tcp, Vector3(1, 0, 0), bad); }) ==
             "settings.release_force_time");
}

#ifdef HMMOTION_COUNT_MALLOC
BOOST_AUTO_TEST_CASE(the_controller_with_the_selection_allocates_nothing_per_tick) {
  Panda p;
  hmm::GaussianHMM m = hmm::GaussianHMM::make(hmm::Topology::left_to_right(3), 14, hmm::CovarianceType::Full);
  const Vector z = Vector::Zero(7);
  for (Index s = 0; s < 3; ++s) {
    m.means.row(s).head(7) = q_ready().transpose();
    m.means.row(s).tail(7) = gravity_torques(p.robot, p.ws, q_ready()).transpose();
    Matrix c = Matrix::Identity(14, 14);
    c.topLeftCorner(7, 7) *= 1e-4;
    m.covariances[static_cast<size_t>(s)] = c;
  }
  ParticleSettings ps;
  ps.n_particles = 50;
  ps.frame = p.tcp;
  ps.wrench[0] = -10.0;
  CommandGains gains;
  gains.kp = Vector::Constant(7, 100.0);
  gains.kd = Vector::Constant(7, 10.0);
  gains.w_theta = Vector::Constant(7, 0.1);
  ParticleController ctl(m, p.robot, ps, gains);
  ctl.enable_contact_selection(ContactSelectionSettings());
  ctl.reset(q_ready(), 1);
  const Vector v = Vector::Constant(7, 0.05);
  ctl.command(0.0, q_ready(), v);
  const long n = count_allocations([&] {
    for (int tick = 1; tick < 300; ++tick) ctl.command(tick * 1e-3, q_ready(), v);
  });
  BOOST_TEST(n == 0);
  BOOST_TEST(std::abs(ctl.contact_phase() - 1.0) < 1e-12);  // the default profile: every state in contact
  BOOST_TEST(ctl.contact_selection()->sigma() == 1.0);
}
#endif

// two states at rest at q_ready() over [angles, torques], the torques holding gravity
hmm::GaussianHMM resting_model(Panda& p) {
  hmm::GaussianHMM m = hmm::GaussianHMM::make(hmm::Topology::left_to_right(2), 14, hmm::CovarianceType::Full);
  for (Index s = 0; s < 2; ++s) {
    m.means.row(s).head(7) = q_ready().transpose();
    m.means.row(s).tail(7) = gravity_torques(p.robot, p.ws, q_ready()).transpose();
    m.covariances[static_cast<size_t>(s)] = Matrix::Identity(14, 14) * 1e-2;
  }
  return m;
}

BOOST_AUTO_TEST_CASE(pd_gravity_adds_w_theta_times_gravity_at_the_measured_angles) {
  Panda p;
  const hmm::GaussianHMM m = resting_model(p);
  ParticleSettings ps;
  ps.n_particles = 20;
  ps.frame = p.tcp;
  CommandGains gains;
  gains.kp = Vector::Constant(7, 100.0);
  gains.kd = Vector::Constant(7, 10.0);
  gains.w_theta = (Vector(7) << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7).finished();
  ParticleController plain(m, p.robot, ps, gains), grav(m, p.robot, ps, gains);
  grav.set_pd_gravity(true);
  BOOST_TEST(grav.pd_gravity());
  // seed 001 eq. 11's arithmetic itself: without the clamp to the effort limits (on by default, tested in Python)
  plain.set_torque_limits(false);
  grav.set_torque_limits(false);
  plain.reset(q_ready(), 4);
  grav.reset(q_ready(), 4);
  const Vector q = q_ready().array() + 0.05, v = Vector::Constant(7, 0.1);
  for (int tick = 0; tick < 150; ++tick) {
    const Vector a = plain.command(tick * 1e-3, q, v), b = grav.command(tick * 1e-3, q, v);
    const Vector expected = gains.w_theta.cwiseProduct(gravity_torques(p.robot, p.ws, q));
    BOOST_TEST(((b - a) - expected).cwiseAbs().maxCoeff() < 1e-10);
  }
}

BOOST_AUTO_TEST_CASE(depth_gravity_adds_w_tau_times_the_gravity_change_off_the_normal) {
  // issue 21: with the selection on and the pen 3 cm beyond the reference depth, depth_gravity adds
  // W_τ (G(θ) - G(θ_c)) to τ_11; the selection's force channel removes its normal part (J̄_n^T Δτ = 0); off by
  // default, and nothing changes while σ = 0
  Panda p;
  const hmm::GaussianHMM m = resting_model(p);
  ParticleSettings ps;
  ps.n_particles = 20;
  ps.frame = p.tcp;
  ps.wrench = Vector6::Zero();
  ps.wrench[0] = -10.0;
  ps.wrench_profile = Vector::Ones(2);
  CommandGains gains;
  gains.kp = Vector::Constant(7, 100.0);
  gains.kd = Vector::Constant(7, 10.0);
  gains.w_theta = Vector::Constant(7, 0.3);
  ContactSelectionSettings s = instant(100.0);
  ParticleController plain(m, p.robot, ps, gains), grav(m, p.robot, ps, gains);
  plain.enable_contact_selection(s);
  s.depth_gravity = true;
  grav.enable_contact_selection(s);
  plain.set_torque_limits(false);
  grav.set_torque_limits(false);
  plain.reset(q_ready(), 4);
  grav.reset(q_ready(), 4);
  // the measurement: q_ready moved 3 cm along the pressing direction (+x) by least squares
  const Matrix j = frame_jacobian(p.robot, p.ws, q_ready(), p.tcp);
  Vector6 dx = Vector6::Zero();
  dx[0] = 0.03;
  const Vector q = q_ready() + j.transpose() * (j * j.transpose()).ldlt().solve(dx), v = Vector::Zero(7);
  const Vector a0 = plain.command(0.0, q, v), b0 = grav.command(0.0, q, v);  // σ = 0 before the first phase
  BOOST_TEST((a0 - b0).cwiseAbs().maxCoeff() == 0.0);
  for (int tick = 1; tick < 150; ++tick) {
    const Vector a = plain.command(tick * 1e-3, q, v), b = grav.command(tick * 1e-3, q, v);
    if (grav.contact_selection()->correction_weight() < 1.0) continue;
    const Vector d = b - a;
    const Vector g_meas = gravity_torques(p.robot, p.ws, q);  // (a copy: the workspace's buffer is reused)
    const Vector g_corr = gravity_torques(p.robot, p.ws, grav.contact_selection()->corrected_theta());
    const Vector dg = (Vector::Ones(7) - gains.w_theta).cwiseProduct(g_meas - g_corr);
    BOOST_TEST(dg.norm() > 1e-2);
    // the normal channel: J̄_n^T Δτ_in = Λ_n J_n M^-1 Δτ_in = 0
    const Matrix mm = mass_matrix(p.robot, p.ws, q);
    const Vector jn = normal_row(p, q, Vector3(1, 0, 0));
    BOOST_TEST(std::abs(jn.dot(mm.llt().solve(d))) < 1e-9 * std::max(1.0, d.norm()));
    // off the normal the added torque is the gravity change: Δτ_in - W_τ ΔG is along J_n^T
    const Vector rest = d - dg;
    BOOST_TEST((rest - jn * (jn.dot(rest) / jn.squaredNorm())).norm() < 1e-9 * std::max(1.0, dg.norm()));
  }
}

BOOST_AUTO_TEST_CASE(commands_refuse_absurd_states_and_stay_within_the_effort_limits) {
  Panda p;
  const hmm::GaussianHMM m = resting_model(p);
  ParticleSettings ps;
  ps.n_particles = 20;
  ps.frame = p.tcp;
  CommandGains gains;
  gains.kp = Vector::Constant(7, 1e6);  // a stiff PD: seed 001 eq. 11 asks for far more than the arm's limits
  gains.kd = Vector::Constant(7, 10.0);
  gains.w_theta = Vector::Constant(7, 0.5);
  ParticleController c(m, p.robot, ps, gains);
  c.reset(q_ready(), 1);
  const Vector v0 = Vector::Zero(7);
  auto refused = [&](const Vector& q, const Vector& v) {
    try {
      c.command(0.0, q, v);
    } catch (const InvalidArgument& e) {
      return e.argument();
    }
    return std::string("(not refused)");
  };
  BOOST_TEST(refused(q_ready().array() + 1e200, v0) == "q");
  BOOST_TEST(refused(q_ready().array() + 1e6, v0) == "q");
  BOOST_TEST(refused(q_ready().array() + 50.0, v0) == "q");  // beyond the joint limits + two turns
  BOOST_TEST(refused(q_ready(), Vector::Constant(7, 1e6)) == "v");
  Vector nan_q = q_ready();
  nan_q(2) = std::nan("");
  BOOST_TEST(refused(nan_q, v0) == "q");
  BOOST_TEST(c.torque_limits());
  const Vector tau = c.command(0.0, q_ready().array() + 0.5, v0);
  const Vector& effort = p.robot.effort_limit();
  BOOST_TEST(c.torque_limited());
  for (Index i = 0; i < 7; ++i) BOOST_TEST(std::abs(tau(i)) <= effort(i));
  c.set_torque_limits(false);
  const Vector raw = c.command(1e-3, q_ready().array() + 0.5, v0);
  BOOST_TEST(!c.torque_limited());
  BOOST_TEST(raw.allFinite());
  BOOST_TEST(raw.cwiseAbs().maxCoeff() > effort.maxCoeff());
}
