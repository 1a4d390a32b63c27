// Adaptation of a movement to a new start and end relative to the linear start-end path (seed 002 sec. 4.5.1,
// Fig. 4.4).
//
// Each demonstration y (T x D, D = 2 or 3) is time-normalised to n samples at t_s = s / (n - 1) and expressed in its
// normalised frame: origin at y(0), first axis along y(T-1) - y(0), lengths divided by L = ||y(T-1) - y(0)||
// (the demonstration then runs from 0 to e_1). The rotation taking e_1 to the start-end direction is the minimal one
// (about e_1 x u); in 2-D the plain rotation. In that frame the reference path is r(t) = rho(t) e_1 with
// rho(t) = t (the straight line, literal) or, as the paper suggests ("the quality will be increased if the calculated
// path is already human-like"), the minimum-jerk profile rho(t) = 10 t^3 - 15 t^4 + 6 t^5 along the same line.
// The difference Delta(t) = y_norm(t) - r(t) is learned as the mean over the demonstrations, and a new start x_s and
// end x_e are reproduced as x_s + L' R' (r(t) + Delta(t)), L' = ||x_e - x_s||, R' the frame of the new direction.
#pragma once

#include "hmmotion/core/types.hpp"

namespace hmmotion::trajectory {

enum class ReferencePath { Linear, MinimumJerk };

struct PathAdaptationSettings {
  Index n_samples = 200;                            ///< normalised samples of the learned difference (>= 2)
  ReferencePath reference = ReferencePath::Linear;  ///< the path the difference is taken against
};

/// The rotation (D x D, D = 2 or 3) whose first column is the unit vector u (minimal rotation from e_1 in 3-D; for
/// u = -e_1 the rotation by pi about e_3). Throws InvalidArgument("u") unless D is 2 or 3 and u is unit length.
Matrix frame_of_direction(const Vector& u);

class PathAdaptation {
 public:
  /// Learns Delta(t) from the demonstrations (each T_i >= 2 samples, all D = 2 or 3, start != end). Throws
  /// InvalidArgument naming "demonstrations" or the settings field.
  PathAdaptation(const SeqList& demonstrations, const PathAdaptationSettings& settings);
  /// From a learned difference (n_samples x D, D = 2 or 3; settings.n_samples is taken from its rows): the saved
  /// form. Throws InvalidArgument("difference") on a bad shape or non-finite values.
  static PathAdaptation from_difference(const MatrixR& difference, const PathAdaptationSettings& settings);
  /// The learned difference in the normalised frame, n_samples x D (row s at t = s / (n_samples - 1)).
  const MatrixR& difference() const { return delta_; }
  /// The reference path r(t) in the normalised frame, n_samples x D.
  MatrixR reference() const;
  /// The movement for a new start and end, n >= 2 samples (resampled from the n_samples of the model). Starts at
  /// x_start and ends at x_end exactly when every demonstration did in its own frame (always: Delta(0) = Delta(1) =
  /// 0). Throws InvalidArgument naming "x_start"/"x_end" (length, non-finite, equal) or "n".
  MatrixR reproduce(const Vector& x_start, const Vector& x_end, Index n) const;
  /// One demonstration in its normalised frame, resampled to n_samples (for plots and tests).
  MatrixR normalise(const SeqView& y) const;

 private:
  PathAdaptation() = default;
  PathAdaptationSettings settings_;
  Index dim_ = 0;
  MatrixR delta_;
};

}  // namespace hmmotion::trajectory
