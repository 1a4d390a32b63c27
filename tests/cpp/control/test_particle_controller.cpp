// The particle controller of seed 001 sec. 3.2 and the command law of seed 001 eq. 11 on the 7-DOF Panda: seed 001
// eq. 11's limits, the references change at the slow rate only, and a command allocates nothing.
#define BOOST_TEST_MODULE control_particle_controller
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

BOOST_AUTO_TEST_CASE(eq11_limits_pure_pd_pure_torque_and_the_blend) {
  CommandGains g;
  g.kp = Vector::Constant(7, 80.0);
  g.kd = Vector::Constant(7, 6.0);
  g.dt = 0.1;
  Rng rng(3);
  const Vector th_ref = random_vector(7, rng), tau_ref = random_vector(7, rng, 10.0), th = random_vector(7, rng),
               v = random_vector(7, rng);
  const Vector pd = g.kp.cwiseProduct(th_ref - th) + g.kd.cwiseProduct((th_ref - th) / g.dt - v);
  Vector out(7);
  g.w_theta = Vector::Ones(7);
  command_torque(g, th_ref, tau_ref, th, v, out);
  BOOST_TEST((out - pd).cwiseAbs().maxCoeff() < 1e-12);
  g.w_theta = Vector::Zero(7);
  command_torque(g, th_ref, tau_ref, th, v, out);
  BOOST_TEST((out - tau_ref).cwiseAbs().maxCoeff() == 0.0);
  g.w_theta = Vector::LinSpaced(7, 0.0, 1.0);
  command_torque(g, th_ref, tau_ref, th, v, out);
  const Vector blend = g.w_theta.cwiseProduct(pd) + (Vector::Ones(7) - g.w_theta).cwiseProduct(tau_ref);
  BOOST_TEST((out - blend).cwiseAbs().maxCoeff() < 1e-12);
  g.w_theta[2] = 1.5;
  BOOST_TEST(arg_of([&] { g.validate(7); }) == "gains.w_theta");
}

BOOST_AUTO_TEST_CASE(controller_updates_references_at_the_slow_rate_only) {
  Panda p;
  const hmm::GaussianHMM m = make_hmm(p, 3, 1e-4, 2.0, press());
  CommandGains g;
  g.kp = Vector::Constant(7, 50.0);
  g.kd = Vector::Constant(7, 5.0);
  g.w_theta = Vector::Constant(7, 0.3);
  ParticleController ctl(m, p.robot, settings_for(p, 50), g);
  ctl.reset(q_ready(), 1);
  Vector ref = Vector::Zero(7);
  for (int tick = 0; tick < 250; ++tick) {  // 1 kHz for 0.25 s: updates at 0, 0.1, 0.2 s
    ctl.command(tick * 1e-3, q_ready(), Vector::Zero(7));
    if (tick % 100 == 0) ref = ctl.result().theta_ref;
    BOOST_TEST((ctl.result().theta_ref - ref).cwiseAbs().maxCoeff() == 0.0);
  }
  BOOST_TEST(ctl.n_updates() == 3);
}

#ifdef HMMOTION_COUNT_MALLOC
BOOST_AUTO_TEST_CASE(a_command_allocates_nothing) {
  Panda p;
  const hmm::GaussianHMM m = make_hmm(p, 4, 1e-3, 2.0, press());
  CommandGains g;
  g.kp = Vector::Constant(7, 50.0);
  g.kd = Vector::Constant(7, 5.0);
  g.w_theta = Vector::Constant(7, 0.3);
  ParticleController ctl(m, p.robot, settings_for(p, 100, 2), g);
  ctl.reset(q_ready(), 3);
  ctl.command(0.0, q_ready(), Vector::Zero(7));
  const Vector th = q_ready(), v = Vector::Zero(7);
  const long n = count_allocations([&] {
    for (int tick = 1; tick < 300; ++tick) ctl.command(tick * 1e-3, th, v);
  });
  BOOST_TEST(n == 0);
}
#endif
