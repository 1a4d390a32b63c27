#include "hmmotion/learning/nac.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>

#include "hmmotion/core/check.hpp"
#include "hmmotion/core/error.hpp"

namespace hmmotion::learning {

namespace {
void validate(const NACSettings& s) {
  HMMOTION_CHECK_ARG(s.gamma > 0 && s.gamma <= 1, "gamma", "expected a value in (0, 1], got ", s.gamma);
  HMMOTION_CHECK_ARG(std::isfinite(s.alpha) && s.alpha > 0, "alpha", "expected a finite value > 0, got ", s.alpha);
  HMMOTION_CHECK_ARG(s.beta >= 0 && s.beta <= 1, "beta", "expected a value in [0, 1], got ", s.beta);
  HMMOTION_CHECK_ARG(s.window >= 1, "window", "expected >= 1 episodes, got ", s.window);
  HMMOTION_CHECK_ARG(s.angle_tol > 0 && s.angle_tol <= 3.14159265358979323846, "angle_tol",
                     "expected a value in (0, pi], got ", s.angle_tol);
  HMMOTION_CHECK_ARG(s.w_max > 0 && !std::isnan(s.w_max), "w_max", "expected a value > 0, got ", s.w_max);
  HMMOTION_CHECK_ARG(s.min_episodes >= 1, "min_episodes", "expected >= 1, got ", s.min_episodes);
}
}  // namespace

NaturalActorCritic::NaturalActorCritic(Index n_context, const Vector& key_mean, const Vector& key_var,
                                       const NACSettings& settings)
    : settings_(settings), E_(n_context), Dk_(key_mean.size()), mu_(key_mean), var_(key_var), rng_(settings.seed) {
  validate(settings);
  HMMOTION_CHECK_ARG(n_context >= 1, "n_context", "expected >= 1, got ", n_context);
  HMMOTION_CHECK_ARG(Dk_ >= 1, "key_mean", "expected at least one dimension");
  check_finite(key_mean, "key_mean");
  HMMOTION_CHECK_ARG(key_var.size() == Dk_ && key_var.allFinite() && (key_var.array() > 0).all(), "key_var",
                     "expected ", Dk_, " finite variances > 0");
  theta_ = MatrixR::Zero(E_, Dk_);
  n_extra_ = settings.context_baseline ? 1 + E_ + E_ * (E_ + 1) / 2 : (settings.baseline ? 1 : 0);
  const Index n = E_ * Dk_ + n_extra_;
  F_ = Matrix::Zero(n, n);
  J_ = Vector::Zero(n);
  step_.w = Vector::Zero(E_ * Dk_);
}

void NaturalActorCritic::set_theta(const MatrixR& theta) {
  check_shape(theta, E_, Dk_, "theta");
  check_finite(theta, "theta");
  theta_ = theta;
}

Vector NaturalActorCritic::key_mean(const Eigen::Ref<const Vector>& e) const {
  HMMOTION_CHECK_ARG(e.size() == E_, "e", "expected ", E_, " entries, got ", e.size());
  return mu_ + theta_.transpose() * e;
}

MatrixR NaturalActorCritic::sample(const Eigen::Ref<const Vector>& e, Index n_frames) {
  HMMOTION_CHECK_ARG(n_frames >= 1, "n_frames", "expected >= 1, got ", n_frames);
  const Vector m = key_mean(e);
  MatrixR x(n_frames, Dk_);
  for (Index t = 0; t < n_frames; ++t)
    for (Index d = 0; d < Dk_; ++d) x(t, d) = m(d) + std::sqrt(var_(d)) * rng_.normal();
  return x;
}

const NACStep& NaturalActorCritic::observe(const Eigen::Ref<const Vector>& e, const Eigen::Ref<const MatrixR>& x_mod,
                                           double penalty) {
  HMMOTION_CHECK_ARG(e.size() == E_, "e", "expected ", E_, " entries, got ", e.size());
  check_finite(e, "e");
  check_shape(x_mod, -1, Dk_, "x_mod");
  HMMOTION_CHECK_ARG(x_mod.rows() >= 1, "x_mod", "expected at least one frame");
  check_finite(x_mod, "x_mod");
  HMMOTION_CHECK_ARG(std::isfinite(penalty), "penalty", "expected a finite value, got ", penalty);
  const Index n = E_ * Dk_;
  const Vector m = key_mean(e);
  // seed 003 eq. 7: phi = sum_t gamma^t vec(e ((x_t - mu*) ./ sigma)'), Theta row-major
  Vector g = Vector::Zero(Dk_);
  double disc = 1.0;
  for (Index t = 0; t < x_mod.rows(); ++t) {
    g += disc * ((x_mod.row(t).transpose() - m).array() / var_.array()).matrix();
    disc *= settings_.gamma;
  }
  Vector phi(F_.rows());
  for (Index a = 0; a < E_; ++a)
    for (Index b = 0; b < Dk_; ++b) phi(a * Dk_ + b) = e(a) * g(b);
  if (n_extra_ > 0) phi(n) = 1.0;
  if (settings_.context_baseline) {
    Index c = n + 1;
    for (Index a = 0; a < E_; ++a) phi(c++) = e(a);
    for (Index a = 0; a < E_; ++a)
      for (Index b = a; b < E_; ++b) phi(c++) = e(a) * e(b);
  }
  const double R = -penalty;
  F_.noalias() += phi * phi.transpose();  // seed 003 eq. 5
  J_ += phi * R;                          // seed 003 eq. 6
  ++count_;
  ++step_.episode;
  step_.penalty = penalty;
  step_.updated = false;
  if (count_ >= std::max<Index>(F_.rows(), settings_.min_episodes)) {
    const Vector sol = F_.completeOrthogonalDecomposition().solve(J_);  // seed 003 eq. 4
    step_.w = sol.head(n);
    history_.push_back(step_.w);
    while (static_cast<int>(history_.size()) > settings_.window + 1) history_.pop_front();
    if (static_cast<int>(history_.size()) == settings_.window + 1) {
      const Vector& w0 = history_.front();
      const double nn = w0.norm() * step_.w.norm();
      const double c = nn > 0 ? std::max(-1.0, std::min(1.0, w0.dot(step_.w) / nn)) : 1.0;
      if (std::acos(c) < settings_.angle_tol) {
        Vector w = step_.w;
        const double wn = w.norm();
        if (wn > settings_.w_max) w *= settings_.w_max / wn;
        for (Index a = 0; a < E_; ++a)
          for (Index b = 0; b < Dk_; ++b) theta_(a, b) += settings_.alpha * w(a * Dk_ + b);  // seed 003 eq. 8
        F_ *= settings_.beta;                                                                // seed 003 eq. 9
        J_ *= settings_.beta;                                                                // seed 003 eq. 10
        history_.clear();
        count_ = settings_.beta > 0 ? count_ : 0;
        step_.updated = true;
        ++step_.n_updates;
      }
    }
  }
  return step_;
}

}  // namespace hmmotion::learning
