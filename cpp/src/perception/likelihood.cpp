// Seed 002 eq. 4.1 (perception/likelihood.hpp).
#include "hmmotion/perception/likelihood.hpp"

#include <algorithm>
#include <cmath>

#include "hmmotion/core/error.hpp"

namespace hmmotion::perception {

void LikelihoodSettings::validate() const {
  HMMOTION_CHECK_ARG(std::isfinite(sigma_d) && sigma_d > 0, "likelihood.sigma_d", "expected > 0, got ", sigma_d);
  HMMOTION_CHECK_ARG(std::isfinite(sigma_g) && sigma_g > 0, "likelihood.sigma_g", "expected > 0, got ", sigma_g);
  HMMOTION_CHECK_ARG(use_distance || use_gradient, "likelihood.use_distance",
                     "expected at least one of use_distance and use_gradient to be true");
  HMMOTION_CHECK_ARG(edge_samples >= 1 && edge_samples <= 1000, "likelihood.edge_samples", "expected 1..1000, got ",
                     edge_samples);
  HMMOTION_CHECK_ARG(circle_samples == 0 || (circle_samples >= 3 && circle_samples <= 1000),
                     "likelihood.circle_samples", "expected 0 or 3..1000, got ", circle_samples);
}

namespace {
// bilinear value of the gradient image at continuous pixel coordinates (u, v) (pixel centres at +0.5); 0 outside
inline double sample(const float* img, int W, int H, double u, double v) {
  const double x = u - 0.5, y = v - 0.5;
  if (!(x >= 0.0 && y >= 0.0 && x <= W - 1 && y <= H - 1)) return 0.0;
  const int i = std::min(static_cast<int>(x), W - 2), j = std::min(static_cast<int>(y), H - 2);
  const double a = x - i, b = y - j;
  const float* p = img + static_cast<size_t>(j) * W + i;
  return (1 - b) * ((1 - a) * p[0] + a * p[1]) + b * ((1 - a) * p[W] + a * p[W + 1]);
}

// d(s, c) of seed 002 eq. 4.1: |f - c|^2 when c != 0, else 0
inline double d_term(const Vector3& f, const Eigen::Matrix3d& c, int i) {
  const Vector3 ci = c.row(i).transpose();
  return ci.isZero(0.0) ? 0.0 : (f - ci).squaredNorm();
}
}  // namespace

LikelihoodTerms likelihood_terms(const UpperBodyModel& model, const StereoCalibration& calib, const Observation& obs,
                                 const double* s, const LikelihoodSettings& settings, BodyPose& pose) {
  forward_kinematics(model, s, pose);
  LikelihoodTerms t;
  if (settings.use_distance) {
    const Eigen::Matrix3d& c = obs.cues.c;
    const double labeled = d_term(pose.hand[0], c, 0) + d_term(pose.hand[1], c, 1);
    double hands = labeled;
    if (settings.hands == HandAssignment::Best) {
      Eigen::Matrix3d sw = c;
      sw.row(0) = c.row(1);
      sw.row(1) = c.row(0);
      hands = std::min(labeled, d_term(pose.hand[0], sw, 0) + d_term(pose.hand[1], sw, 1));
    }
    t.distance = hands + d_term(pose.head, c, 2);
  }
  if (settings.use_gradient) {
    const float* img[2] = {obs.gradient_left, obs.gradient_right};
    double sum = 0.0;
    visit_contour(model, calib, pose, settings,
                  [&](double u, double v, int im) { sum += sample(img[im], obs.width, obs.height, u, v); });
    t.m_g = 2 * detail::contour_points_per_image(settings);
    t.gradient = 1.0 - sum / t.m_g;
  }
  return t;
}

double log_likelihood(const UpperBodyModel& model, const StereoCalibration& calib, const Observation& obs,
                      const double* s, const LikelihoodSettings& settings, BodyPose& pose) {
  const LikelihoodTerms t = likelihood_terms(model, calib, obs, s, settings, pose);
  double e = 0.0;
  if (settings.use_distance) e += t.distance / (settings.sigma_d * settings.sigma_d);
  if (settings.use_gradient) e += t.gradient / (settings.sigma_g * settings.sigma_g);
  return -0.5 * e;
}

}  // namespace hmmotion::perception
