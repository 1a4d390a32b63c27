// visit_contour (likelihood.hpp): the analytic projection of the capsules' silhouettes and the hands' circles.
#pragma once

#include <cmath>

namespace hmmotion::perception {

namespace detail {
/// Number of contour points per image for these settings (visited or outside): M_g / 2.
inline int contour_points_per_image(const LikelihoodSettings& s) {
  return 2 * 2 * 2 * s.edge_samples + 2 * s.circle_samples;
}
}  // namespace detail

template <typename Visit>
void visit_contour(const UpperBodyModel& model, const StereoCalibration& calib, const BodyPose& pose,
                   const LikelihoodSettings& settings, Visit&& visit) {
  const Camera* cams[2] = {&calib.left, &calib.right};
  const int K = settings.edge_samples, C = settings.circle_samples;
  const double cd = C > 0 ? std::cos(6.283185307179586 / C) : 1.0, sd = C > 0 ? std::sin(6.283185307179586 / C) : 0.0;
  for (int img = 0; img < 2; ++img) {
    const Camera& cam = *cams[img];
    // a capsule's two silhouette lines: its axis a-b projected, offset by the projected radius at either end
    auto capsule = [&](const Vector3& a, const Vector3& b, double r) {
      const Vector3 xa = cam.R * a + cam.t, xb = cam.R * b + cam.t;
      if (xa.z() <= 1e-6 || xb.z() <= 1e-6) return;
      const double ua = cam.fx * xa.x() / xa.z() + cam.cx, va = cam.fy * xa.y() / xa.z() + cam.cy;
      const double ub = cam.fx * xb.x() / xb.z() + cam.cx, vb = cam.fy * xb.y() / xb.z() + cam.cy;
      const double ra = cam.fx * r / xa.z(), rb = cam.fx * r / xb.z();
      double du = ub - ua, dv = vb - va;
      const double len = std::sqrt(du * du + dv * dv);
      if (len < 1e-9) return;  // seen end-on: the hand circle carries the contour
      du /= len;
      dv /= len;
      const double nu = -dv, nv = du;  // unit normal in the image
      for (int k = 0; k < K; ++k) {
        const double w = (k + 0.5) / K;
        const double u = ua + w * (ub - ua), v = va + w * (vb - va), rr = ra + w * (rb - ra);
        visit(u + rr * nu, v + rr * nv, img);
        visit(u - rr * nu, v - rr * nv, img);
      }
    };
    // a sphere's outline: the circle of its projected radius around its projected centre
    auto sphere = [&](const Vector3& c, double r) {
      const Vector3 x = cam.R * c + cam.t;
      if (x.z() <= 1e-6) return;
      const double u0 = cam.fx * x.x() / x.z() + cam.cx, v0 = cam.fy * x.y() / x.z() + cam.cy;
      const double rr = cam.fx * r / x.z();
      double cs = rr, sn = 0.0;  // rr (cos φ_k, sin φ_k), φ_k = 2π k / C, by rotation
      for (int k = 0; k < C; ++k) {
        visit(u0 + cs, v0 + sn, img);
        const double c2 = cs * cd - sn * sd;
        sn = sn * cd + cs * sd;
        cs = c2;
      }
    };
    for (int arm = 0; arm < 2; ++arm) {
      capsule(pose.shoulder[arm], pose.elbow[arm], model.upper_arm_radius);
      capsule(pose.elbow[arm], pose.hand[arm], model.forearm_radius);
      if (C > 0) sphere(pose.hand[arm], model.hand_radius);
    }
  }
}

}  // namespace hmmotion::perception
