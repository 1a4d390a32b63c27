// Seed 002 eq. 4.1: the likelihood of a body configuration s given a stereo pair z,
//   p(z|s) ∝ exp{ -1/2 ( 1/σ_d^2 Σ_{i=1..3} d_i(s, c_i) + 1/σ_g^2 (1 - 1/M_g Σ_{m=1..M_g} g_m) ) },
//   d_i(s, c) = |f_i(s) - c|^2 if c != 0, else 0,
// with f_i the forward kinematics of the left hand, the right hand and the head (body_model.hpp), c_i the
// triangulated cue positions (cues.hpp) and g_m the gradient image's values at the M_g pixels of the model's contour
// projected into both images (the two images' points pooled into one mean). The contour is projected analytically,
// never rendered: each capsule's two silhouette lines (its projected axis offset by its projected radius on each
// side) sampled at edge_samples points, and each hand sphere's projected circle at circle_samples points; a point
// outside the image has g = 0. The torso and head do not move, so their contour would add the same constant to every
// particle's mean (an affine change of the term, i.e. of σ_g) and is left out. Details: docs/notes/perception.md.
#pragma once

#include "hmmotion/perception/body_model.hpp"
#include "hmmotion/perception/camera.hpp"
#include "hmmotion/perception/cues.hpp"

namespace hmmotion::perception {

/// How the distance term pairs the two triangulated hands with the model's hands.
enum class HandAssignment {
  Labeled,  ///< seed 002 eq. 4.1 as printed: c_1 with the left hand, c_2 with the right one
  Best,     ///< the cheaper of the two pairings per particle (robust to swapped labels when the hands cross)
};

/// Options of seed 002 eq. 4.1.
struct LikelihoodSettings {
  double sigma_d = 0.03;     ///< σ_d (m), > 0
  double sigma_g = 0.15;     ///< σ_g (dimensionless, g in [0, 1]), > 0
  bool use_distance = true;  ///< include the distance term (false: gradient cue only)
  bool use_gradient = true;  ///< include the gradient term (false: distance cue only)
  int edge_samples = 8;      ///< points per capsule silhouette line, >= 1
  int circle_samples = 12;   ///< points per hand circle, >= 3 (0 leaves the hands' circles out)
  HandAssignment hands = HandAssignment::Labeled;
  /// Throws InvalidArgument naming the field (at least one term must be on).
  void validate() const;
};

/// What the likelihood reads: the two gradient images (height x width, row-major, values in [0, 1]; the caller
/// keeps them alive) and the cues c_i.
struct Observation {
  const float* gradient_left = nullptr;
  const float* gradient_right = nullptr;
  int width = 0, height = 0;
  StereoCues cues;
};

/// The two terms of seed 002 eq. 4.1 for one configuration.
struct LikelihoodTerms {
  double distance = 0.0;  ///< Σ_i d_i(s, c_i), m^2
  double gradient = 0.0;  ///< 1 - 1/M_g Σ_m g_m
  int m_g = 0;            ///< M_g (both images)
};

/// The terms of seed 002 eq. 4.1 for s (kBodyDof values). `pose` is scratch (receives f(s)). Allocation-free.
LikelihoodTerms likelihood_terms(const UpperBodyModel& model, const StereoCalibration& calib, const Observation& obs,
                                 const double* s, const LikelihoodSettings& settings, BodyPose& pose);

/// log p(z|s) of seed 002 eq. 4.1 up to its constant: -1/2 (distance/σ_d^2 + gradient/σ_g^2), each term only if
/// switched on. Allocation-free.
double log_likelihood(const UpperBodyModel& model, const StereoCalibration& calib, const Observation& obs,
                      const double* s, const LikelihoodSettings& settings, BodyPose& pose);

/// Calls visit(u, v, image) for every contour point of configuration s (image 0 = left, 1 = right) that projects in
/// front of the camera (points behind it are counted as outside by the likelihood): the M_g points of
/// seed 002 eq. 4.1 (for drawing and tests).
template <typename Visit>
void visit_contour(const UpperBodyModel& model, const StereoCalibration& calib, const BodyPose& pose,
                   const LikelihoodSettings& settings, Visit&& visit);

}  // namespace hmmotion::perception

#include "hmmotion/perception/detail/contour.hpp"
