// The particle filter of seed 001 sec. 3.2 on the 7-DOF Panda: one particle of a degenerate HMM reduces to the
// inverse-dynamics torque (seed 001 eq. 4), weights are normalised and finite even when every particle is unlikely or
// impossible, the same seed (and thread count) gives the same result, bad input names the argument, and a step
// allocates nothing.
#define BOOST_TEST_MODULE control_particle_filter
#include <boost/test/unit_test.hpp>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <vector>

#include "hmmotion/control/particle_controller.hpp"
#include "hmmotion/control/particle_filter.hpp"
#include "hmmotion/robot/dynamics.hpp"
#include "hmmotion/robot/kinematics.hpp"
#include "particle_fixtures.hpp"

using namespace hmmotion;
using namespace hmmotion::control;
using namespace hmmotion::robot;
using namespace hmmotion::robot::test;
using namespace hmmotion::control::test;

#include "../robot/alloc_counter.hpp"

BOOST_AUTO_TEST_CASE(one_particle_of_a_degenerate_hmm_gives_the_inverse_dynamics_torque) {
  Panda p;
  const hmm::GaussianHMM m = make_hmm(p, 1, 1e-16, 1.0, press());
  const ParticleModel model(m, p.robot);
  ParticleWorkspace ws(model, settings_for(p, 1));
  const Vector th1 = q_ready().array() - 0.01, th2 = q_ready().array() - 0.03, v1 = Vector::Constant(7, 0.15);
  const ParticleResult& r = particle_step(model, ws, th1, th2, v1);
  // the angles are the state's mean (variance 1e-16), the weight is 1
  BOOST_TEST((r.theta_ref - q_ready()).cwiseAbs().maxCoeff() < 1e-6);
  BOOST_TEST(ws.p[0] == 1.0);
  BOOST_TEST(r.ess == 1.0);
  // seed 001 eq. 3 and 4 by hand at the particle's angles
  const Vector th = ws.theta.row(0).transpose();
  const Vector vel = (th - th1) / 0.1;
  const Vector acc = (vel - (th1 - th2) / 0.1) / 0.1 + 4.0 * (th - th1) + 2.0 * (vel - v1);
  const Vector tau = inverse_dynamics(p.robot, p.ws, th, vel, acc, p.tcp, press());
  BOOST_TEST((r.tau_ref - tau).cwiseAbs().maxCoeff() < 1e-9);
  // and seed 001 eq. 4 is M a + C + G - J^T F
  const Matrix M = mass_matrix(p.robot, p.ws, th);
  const Vector nle = nonlinear_effects(p.robot, p.ws, th, vel);
  const Vector jtf = wrench_torques(p.robot, p.ws, th, p.tcp, press());
  BOOST_TEST((r.tau_ref - (M * acc + nle - jtf)).cwiseAbs().maxCoeff() < 1e-8);
}

BOOST_AUTO_TEST_CASE(weights_are_the_normalised_state_densities_and_references_their_means) {
  Panda p;
  const hmm::GaussianHMM m = make_hmm(p, 4, 1e-4, 4.0, press());
  const ParticleModel model(m, p.robot);
  ParticleWorkspace ws(model, settings_for(p, 300));
  const Vector th = q_ready();
  particle_step(model, ws, th, th, Vector::Zero(7));
  const ParticleResult& r = particle_step(model, ws, th, th, Vector::Zero(7));
  Vector scratch(14), x(14), lw(300);
  for (Index k = 0; k < 300; ++k) {
    x << ws.theta.row(k).transpose(), ws.tau.row(k).transpose();
    lw[k] = model.log_density(ws.q[static_cast<size_t>(k)], x.data(), scratch.data());
    // the same as the HMM's Gaussian through Eigen's dense algebra
    const Index s = ws.q[static_cast<size_t>(k)];
    const Matrix C = m.covariance(s);
    const Vector d = x - m.means.row(s).transpose();
    const double dense = -0.5 * (14 * std::log(2 * M_PI) + std::log(C.determinant()) + d.dot(C.ldlt().solve(d)));
    BOOST_TEST(std::abs(lw[k] - dense) < 1e-8 * (1 + std::abs(dense)));
  }
  const Vector pk = (lw.array() - lw.maxCoeff()).exp().matrix() / (lw.array() - lw.maxCoeff()).exp().sum();
  BOOST_TEST((pk - ws.p).cwiseAbs().maxCoeff() < 1e-12);
  BOOST_TEST(std::abs(ws.p.sum() - 1.0) < 1e-12);
  BOOST_TEST((r.theta_ref - ws.theta.transpose() * ws.p).cwiseAbs().maxCoeff() < 1e-12);
  BOOST_TEST((r.tau_ref - ws.tau.transpose() * ws.p).cwiseAbs().maxCoeff() < 1e-10);
  BOOST_TEST(std::abs(r.ess - 1.0 / ws.p.squaredNorm()) < 1e-9);
  // left-to-right: the second step's states are the first's or their successors, all in [0, 4)
  for (Index k = 0; k < 300; ++k) BOOST_TEST((ws.q[static_cast<size_t>(k)] >= 0 && ws.q[static_cast<size_t>(k)] <= 1));
}

BOOST_AUTO_TEST_CASE(conditional_weights_divide_out_the_angle_marginal_and_the_force_profile_scales_the_wrench) {
  Panda p;
  const hmm::GaussianHMM m = make_hmm(p, 2, 1e-4, 4.0, press());
  const Vector noise = Vector::Constant(7, 2.0);
  const ParticleModel model(m, p.robot, noise);
  ParticleSettings s = settings_for(p, 200);
  s.weighting = Weighting::Conditional;
  s.wrench_profile = (Vector(2) << 0.0, 1.0).finished();  // no desired force in state 0
  ParticleWorkspace ws(model, s);
  const Vector th = q_ready();
  particle_step(model, ws, th, th, Vector::Zero(7));  // every particle in state 0 (the start state)
  Vector x(14), y(14);
  for (Index k = 0; k < 200; ++k) {
    const Index st = ws.q[static_cast<size_t>(k)];
    BOOST_TEST(st == 0);
    const Vector tk = ws.theta.row(k).transpose();
    const Vector vel = (tk - th) / 0.1, acc = vel / 0.1 + 4.0 * (tk - th) + 2.0 * vel;
    // profile 0: seed 001 eq. 4 without the wrench
    BOOST_TEST((ws.tau.row(k).transpose() - inverse_dynamics(p.robot, p.ws, tk, vel, acc)).cwiseAbs().maxCoeff() <
               1e-9);
    // log p(tau | theta) = log N([theta; tau]; mu, Sigma + diag(0, noise)) - log N(theta; mu_theta, Sigma_theta)
    Matrix C = m.covariance(st);
    C.bottomRightCorner(7, 7).diagonal() += noise;
    x << tk, ws.tau.row(k).transpose();
    const Vector d = x - m.means.row(st).transpose();
    const Matrix Ca = C.topLeftCorner(7, 7);
    const double joint = -0.5 * (14 * std::log(2 * M_PI) + std::log(C.determinant()) + d.dot(C.ldlt().solve(d)));
    const Vector da = d.head(7);
    const double marg = -0.5 * (7 * std::log(2 * M_PI) + std::log(Ca.determinant()) + da.dot(Ca.ldlt().solve(da)));
    BOOST_TEST(std::abs(ws.log_w[k] - (joint - marg)) < 1e-7 * (1 + std::abs(joint)));
  }
}

BOOST_AUTO_TEST_CASE(sampled_angles_follow_the_state_marginal) {
  // the ziggurat normals through the angle factor: 20000 particles x 7 angles of a single state with Σ_θθ = 1e-4 I,
  // whitened, against N(0, 1): Kolmogorov-Smirnov, the first four moments and the tail beyond the ziggurat's base
  // strip (x > 3.4426, drawn by its separate tail sampler)
  Panda p;
  const hmm::GaussianHMM m = make_hmm(p, 1, 1e-4, 1.0, press());
  const ParticleModel model(m, p.robot);
  ParticleWorkspace ws(model, settings_for(p, 20000, 2, 3));
  particle_step(model, ws, q_ready(), q_ready(), Vector::Zero(7));
  std::vector<double> z;
  for (Index k = 0; k < 20000; ++k)
    for (Index i = 0; i < 7; ++i) z.push_back((ws.theta(k, i) - m.means(0, i)) / 1e-2);
  const double n = static_cast<double>(z.size());
  double m1 = 0, m2 = 0, m4 = 0, tail = 0;
  for (double v : z) {
    m1 += v / n;
    m2 += v * v / n;
    m4 += v * v * v * v / n;
    tail += std::abs(v) > 3.442619855899 ? 1.0 / n : 0.0;
  }
  BOOST_TEST(std::abs(m1) < 4.0 / std::sqrt(n));
  BOOST_TEST(std::abs(m2 - 1.0) < 4.0 * std::sqrt(2.0 / n));
  BOOST_TEST(std::abs(m4 - 3.0) < 4.0 * std::sqrt(96.0 / n));
  const double p_tail = std::erfc(3.442619855899 / std::sqrt(2.0));  // 5.76e-4
  BOOST_TEST(std::abs(tail - p_tail) < 4.0 * std::sqrt(p_tail / n));
  std::sort(z.begin(), z.end());
  double ks = 0.0;
  for (size_t i = 0; i < z.size(); ++i) {
    const double cdf = 0.5 * std::erfc(-z[i] / std::sqrt(2.0));
    ks = std::max({ks, std::abs(cdf - static_cast<double>(i) / n), std::abs(cdf - static_cast<double>(i + 1) / n)});
  }
  BOOST_TEST(ks < 1.95 / std::sqrt(n));  // the 0.1 % critical value
}

BOOST_AUTO_TEST_CASE(a_diagonal_covariance_hmm_is_scored_like_its_full_form) {
  Panda p;
  const hmm::GaussianHMM full = make_hmm(p, 3, 1e-3, 2.0, press());
  hmm::GaussianHMM diag = hmm::GaussianHMM::make(hmm::Topology::left_to_right(3), 14, hmm::CovarianceType::Diagonal);
  diag.means = full.means;
  hmm::GaussianHMM full_of_diag = full;
  for (Index s = 0; s < 3; ++s) {
    diag.variances.row(s) = full.covariance(s).diagonal().transpose();
    full_of_diag.covariances[static_cast<size_t>(s)] = full.covariance(s).diagonal().asDiagonal();
  }
  const Vector noise = Vector::Constant(7, 0.5);
  const ParticleModel md(diag, p.robot, noise), mf(full_of_diag, p.robot, noise);
  Rng rng(8);
  Vector x(14), scratch(14);
  for (int t = 0; t < 20; ++t) {
    const Index s = t % 3;
    x = full.means.row(s).transpose() + random_vector(14, rng, 0.05);
    const double a = md.log_density(s, x.data(), scratch.data()), b = mf.log_density(s, x.data(), scratch.data());
    BOOST_TEST(std::isfinite(a));
    BOOST_TEST(std::abs(a - b) < 1e-10 * (1 + std::abs(b)));
  }
}

BOOST_AUTO_TEST_CASE(chain_and_pinocchio_dynamics_give_the_same_filter) {
  // seed 001 eq. 4 by ChainDynamics (4 particles per call) or by Pinocchio: the same draws, torques equal up to
  // rounding
  Panda p;
  const hmm::GaussianHMM m = make_hmm(p, 5, 1e-3, 2.0, press());
  const ParticleModel model(m, p.robot);
  ParticleSettings a = settings_for(p, 203, 2, 4), b = a;
  a.dynamics = Dynamics::Chain;
  b.dynamics = Dynamics::Pinocchio;
  ParticleWorkspace wa(model, a), wb(model, b);
  BOOST_TEST(wa.uses_chain_dynamics());
  BOOST_TEST(!wb.uses_chain_dynamics());
  Vector th1 = q_ready(), th2 = q_ready();
  for (int t = 0; t < 4; ++t) {
    const ParticleResult& ra = particle_step(model, wa, th1, th2, (th1 - th2) / 0.1);
    const ParticleResult& rb = particle_step(model, wb, th1, th2, (th1 - th2) / 0.1);
    BOOST_TEST((wa.theta - wb.theta).cwiseAbs().maxCoeff() == 0.0);
    BOOST_TEST((wa.tau - wb.tau).cwiseAbs().maxCoeff() < 1e-10 * (1.0 + wb.tau.cwiseAbs().maxCoeff()));
    BOOST_TEST((ra.tau_ref - rb.tau_ref).cwiseAbs().maxCoeff() < 1e-9);
    BOOST_TEST((ra.theta_ref - rb.theta_ref).cwiseAbs().maxCoeff() < 1e-9);
    BOOST_TEST(wa.q == wb.q);
    th2 = th1;
    th1 = 0.5 * (th1 + ra.theta_ref);
  }
}

BOOST_AUTO_TEST_CASE(weights_sum_to_one_and_never_nan_when_every_particle_is_unlikely) {
  Panda p;
  // torque means 1e5 N m away from anything seed 001 eq. 4 gives: log weights ~ -1e9, still finite
  const hmm::GaussianHMM far = make_hmm(p, 3, 1e-4, 1e-2, press(), 1e5);
  const ParticleModel model(far, p.robot);
  ParticleWorkspace ws(model, settings_for(p, 200));
  for (int t = 0; t < 5; ++t) {
    const ParticleResult& r = particle_step(model, ws, q_ready(), q_ready(), Vector::Zero(7));
    BOOST_TEST(ws.log_w.maxCoeff() < -1e8);
    BOOST_TEST(!r.collapsed);
    BOOST_TEST(std::abs(ws.p.sum() - 1.0) < 1e-12);
    BOOST_TEST(ws.p.allFinite());
    BOOST_TEST(r.theta_ref.allFinite());
    BOOST_TEST(r.tau_ref.allFinite());
    BOOST_TEST((r.ess >= 1.0 - 1e-12 && r.ess <= 200.0 + 1e-9));
  }
  // variances of 1e-300: the squared distances overflow, every log weight is -inf; the step falls back to uniform
  const hmm::GaussianHMM impossible = make_hmm(p, 3, 1e-4, 1e-300, press(), 1e5);
  const ParticleModel model2(impossible, p.robot);
  ParticleWorkspace ws2(model2, settings_for(p, 200));
  const ParticleResult& r = particle_step(model2, ws2, q_ready(), q_ready(), Vector::Zero(7));
  BOOST_TEST(r.collapsed);
  BOOST_TEST(!std::isfinite(r.max_log_weight));
  BOOST_TEST((ws2.p.array() == 1.0 / 200).all());
  BOOST_TEST(r.theta_ref.allFinite());
  BOOST_TEST(r.tau_ref.allFinite());
  BOOST_TEST(std::abs(r.ess - 200.0) < 1e-9);
}

BOOST_AUTO_TEST_CASE(same_seed_same_result_for_one_and_two_threads) {
  Panda p;
  const hmm::GaussianHMM m = make_hmm(p, 5, 1e-3, 2.0, press());
  const ParticleModel model(m, p.robot);
  auto run = [&](int threads, std::uint64_t seed) {
    ParticleWorkspace ws(model, settings_for(p, 257, threads, seed));
    Matrix out(6, 14);
    Vector th1 = q_ready(), th2 = q_ready();
    for (int t = 0; t < 6; ++t) {
      const ParticleResult& r = particle_step(model, ws, th1, th2, (th1 - th2) / 0.1);
      out.row(t) << r.theta_ref.transpose(), r.tau_ref.transpose();
      th2 = th1;
      th1 = 0.5 * (th1 + r.theta_ref);
    }
    return out;
  };
  for (int threads : {1, 2, 3}) {
    const Matrix a = run(threads, 11), b = run(threads, 11), c = run(threads, 12);
    BOOST_TEST((a - b).cwiseAbs().maxCoeff() == 0.0);
    BOOST_TEST((a - c).cwiseAbs().maxCoeff() > 0.0);
  }
  // reset() replays the same stream
  ParticleWorkspace ws(model, settings_for(p, 64, 2, 5));
  const Vector first = particle_step(model, ws, q_ready(), q_ready(), Vector::Zero(7)).tau_ref;
  ws.reset(5);
  BOOST_TEST((particle_step(model, ws, q_ready(), q_ready(), Vector::Zero(7)).tau_ref - first).cwiseAbs().maxCoeff() ==
             0.0);
}

BOOST_AUTO_TEST_CASE(bad_input_names_the_argument) {
  Panda p;
  const hmm::GaussianHMM m = make_hmm(p, 2, 1e-4, 1.0, press());
  hmm::GaussianHMM wrong = hmm::GaussianHMM::make(hmm::Topology::left_to_right(2), 10, hmm::CovarianceType::Full);
  BOOST_TEST(arg_of([&] { ParticleModel bad(wrong, p.robot); }) == "hmm");
  const ParticleModel model(m, p.robot);
  ParticleSettings s = settings_for(p, 0);
  BOOST_TEST(arg_of([&] { ParticleWorkspace ws(model, s); }) == "settings.n_particles");
  s = settings_for(p, 10);
  s.dt = 0.0;
  BOOST_TEST(arg_of([&] { ParticleWorkspace ws(model, s); }) == "settings.dt");
  s = settings_for(p, 10);
  s.kp = Vector::Zero(3);
  BOOST_TEST(arg_of([&] { ParticleWorkspace ws(model, s); }) == "settings.kp");
  s = settings_for(p, 10);
  s.frame = 100000;
  BOOST_TEST(arg_of([&] { ParticleWorkspace ws(model, s); }) == "frame");
  ParticleWorkspace ws(model, settings_for(p, 10));
  Vector nan = q_ready();
  nan[3] = std::nan("");
  BOOST_TEST(arg_of([&] { particle_step(model, ws, nan, q_ready(), Vector::Zero(7)); }) == "theta_prev");
  BOOST_TEST(arg_of([&] { particle_step(model, ws, q_ready(), Vector::Zero(6), Vector::Zero(7)); }) == "theta_prev2");
}

#ifdef HMMOTION_COUNT_MALLOC
BOOST_AUTO_TEST_CASE(a_step_allocates_nothing) {
  Panda p;
  const hmm::GaussianHMM m = make_hmm(p, 4, 1e-3, 2.0, press());
  const ParticleModel model(m, p.robot);
  for (int threads : {1, 2}) {
    ParticleWorkspace ws(model, settings_for(p, 500, threads));
    particle_step(model, ws, q_ready(), q_ready(), Vector::Zero(7));
    const Vector th = q_ready(), v = Vector::Zero(7);
    const long n = count_allocations([&] {
      for (int t = 0; t < 10; ++t) particle_step(model, ws, th, th, v);
    });
    BOOST_TEST(n == 0);
  }
}
#endif
