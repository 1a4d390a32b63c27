// Shared fixtures of the particle filter and particle controller tests: a K-state HMM over [angles, torques] around
// q_ready, the 10 N press and the filter settings.
#pragma once

#include <cmath>
#include <cstdint>

#include "fixtures.hpp"
#include "hmmotion/control/particle_filter.hpp"
#include "hmmotion/hmm/model.hpp"
#include "hmmotion/robot/dynamics.hpp"

namespace hmmotion::control::test {

// K left-to-right states over [θ; τ]: angles around q_ready (state s shifted by 0.02 s rad), torques around the
// gravity torque minus J^T F, covariance diag(var_theta, var_tau) plus a small angle-torque correlation
inline hmm::GaussianHMM make_hmm(Panda& p, Index K, double var_theta, double var_tau, const Vector6& F,
                                 double tau_shift = 0.0) {
  hmm::GaussianHMM m = hmm::GaussianHMM::make(hmm::Topology::left_to_right(K), 14, hmm::CovarianceType::Full);
  for (Index s = 0; s < K; ++s) {
    const Vector th = q_ready().array() + 0.02 * static_cast<double>(s);
    const Vector z = Vector::Zero(7);
    const Vector tau = inverse_dynamics(p.robot, p.ws, th, z, z, p.tcp, F);
    m.means.row(s).head(7) = th.transpose();
    m.means.row(s).tail(7) = tau.transpose().array() + tau_shift;
    Matrix c = Matrix::Zero(14, 14);
    c.topLeftCorner(7, 7).diagonal().setConstant(var_theta);
    c.bottomRightCorner(7, 7).diagonal().setConstant(var_tau);
    c(0, 7) = c(7, 0) = 0.3 * std::sqrt(var_theta * var_tau);
    m.covariances[static_cast<size_t>(s)] = c;
  }
  m.validate();
  return m;
}

inline Vector6 press() {
  Vector6 F = Vector6::Zero();
  F[0] = -10.0;
  return F;
}

inline ParticleSettings settings_for(Panda& p, Index n, int threads = 1, std::uint64_t seed = 7) {
  ParticleSettings s;
  s.n_particles = n;
  s.dt = 0.1;
  s.kp = Vector::Constant(7, 4.0);
  s.kd = Vector::Constant(7, 2.0);
  s.frame = p.tcp;
  s.wrench = press();
  s.n_threads = threads;
  s.seed = seed;
  return s;
}

}  // namespace hmmotion::control::test
