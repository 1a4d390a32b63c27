// Key points of a demonstration (seed 002 sec. 4.4: "characteristic features of the perceived movement, so-called
// key points, are detected in a pre-processing stage and used to train the HMMs").
//
// The seed text does not give the detector; the rule here (documented in docs/papers.md and docs/notes/movement.md)
// follows the key points of Asfour et al.'s imitation papers: the start and the end, local minima of the speed
// (velocity minima), and direction changes. With y (T x D) sampled every dt and speed v(s) = ||y(s+1) - y(s-1)|| /
// (2 dt) (one-sided at the ends):
//   * velocity minimum at s: v(s) is the smallest speed within +-window samples and v(s) < velocity_fraction *
//     max_s v(s);
//   * direction change at s: the angle between y(s) - y(s - window) and y(s + window) - y(s) exceeds angle_deg and
//     is the largest such angle within +-window samples;
//   * key points closer than min_separation samples to an earlier one are dropped (the start and end are kept).
// Works for any D (TCP position, orientation angles, joint angles).
#pragma once

#include <vector>

#include "hmmotion/core/types.hpp"

namespace hmmotion::trajectory {

struct KeyPointSettings {
  double velocity_fraction = 0.2;  ///< a speed minimum counts below this fraction of the peak speed (in (0, 1])
  double angle_deg = 45.0;         ///< a direction change counts beyond this angle (degrees, in (0, 180))
  Index window = 5;                ///< half width of the neighbourhoods, samples (>= 1)
  Index min_separation = 5;        ///< minimum distance between key points, samples (>= 1)
};

enum KeyPointKind : int { kStart = 1, kEnd = 2, kVelocityMinimum = 4, kDirectionChange = 8 };

struct KeyPoints {
  std::vector<Index> index;  ///< sample indices, increasing; the first is 0, the last T - 1
  std::vector<int> kind;     ///< KeyPointKind bits of each
};

/// The key points of y (T >= 2 samples). Throws InvalidArgument naming "y" (too short, non-finite), "dt" or the
/// settings field.
KeyPoints detect_key_points(const Eigen::Ref<const MatrixR>& y, double dt, const KeyPointSettings& settings);

/// The key points as a sequence for an HMM: row j = [y(index_j), index_j / (T - 1)] (n x (D + 1)), the position
/// (or angles) and the normalised time.
MatrixR key_point_sequence(const Eigen::Ref<const MatrixR>& y, const KeyPoints& kp);

/// A smooth path through points p_j (n x D) at increasing times t_j (n >= 2), sampled at n_out times
/// 0, 1/(n_out-1), .., 1 scaled to [t_0, t_{n-1}]: piecewise cubic Hermite with monotone (Fritsch-Carlson) tangents
/// per dimension, so it passes through every point, is C1, and does not overshoot between them.
MatrixR interpolate_through(const MatrixR& points, const Vector& times, Index n_out);

}  // namespace hmmotion::trajectory
