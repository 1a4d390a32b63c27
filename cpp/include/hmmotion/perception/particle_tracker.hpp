// Seed 002 sec. 4.3.1's particle filter in configuration space: N configurations s of the upper-body model
// (body_model.hpp), a motion model of Gaussian diffusion reflected at the joint limits, weights from seed 002 eq. 4.1
// (likelihood.hpp) in the log domain, optionally several annealing layers per frame (Deutscher's annealed particle
// filter, see TrackerSettings), resampling, and as the estimate the weighted
// mean over all particles (as the paper). One frame: [resample, diffuse, weight] per layer, then the estimate.
//
// Preallocated: after construction a frame allocates nothing. The particles are split into n_threads chunks on a
// persistent pool, each chunk with its own scratch. Every random number comes from a counter-based stream keyed by
// (seed, frame, layer, particle), and the sums run serially in particle order, so the result depends on the seed
// only: the same for every thread count (tested).
#pragma once

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "hmmotion/perception/body_model.hpp"
#include "hmmotion/perception/camera.hpp"
#include "hmmotion/perception/cues.hpp"
#include "hmmotion/perception/likelihood.hpp"

namespace hmmotion::perception {

/// Options of the tracker.
struct TrackerSettings {
  Index n_particles = 500;  ///< N, >= 1
  /// Diffusion standard deviation per degree of freedom (kBodyDof values, rad), > 0; empty = 0.08 for the shoulder
  /// and 0.1 for the elbow.
  Vector sigma;
  /// Annealing layers per frame, >= 1 (1 = the plain particle filter). Layer l = 0..L-1 diffuses with
  /// sigma * layer_sigma_factor^l and weights with p(z|s)^(β_l), β_l = layer_beta^(L-1-l) (the last layer β = 1).
  int n_layers = 1;
  double layer_sigma_factor = 0.5;  ///< in (0, 1]
  double layer_beta = 0.5;          ///< in (0, 1]
  /// Recovery (ours, not the paper's; 0 = off, the literal filter): in the first layer of every frame, after the
  /// resampling, every round(1/redraw_fraction)-th particle (offset by the frame) has one arm (alternating) re-drawn
  /// from the poses consistent with that arm's triangulated hand c_i: elbow flexion from |c_i - shoulder|, a uniform
  /// swivel of the elbow about the shoulder-hand line, the shoulder angles from that (clamped to the limits); from the
  /// uniform prior over the arm's joint limits when the hand is not found. A proposal mixture without the importance
  /// correction (the weights stay p(z|s)^β). In [0, 0.5].
  double redraw_fraction = 0.0;
  int n_threads = 1;  ///< >= 1; the result does not depend on it
  std::uint64_t seed = 0;
  LikelihoodSettings likelihood;
  CueSettings cues;
  /// Throws InvalidArgument naming the field.
  void validate() const;
};

/// What one frame produced.
struct TrackResult {
  BodyVector estimate = BodyVector::Zero();  ///< weighted mean configuration (kBodyDof)
  BodyPose pose;                             ///< forward kinematics of the estimate
  double ess = 0.0;                          ///< effective sample size of the last layer's weights, in [1, N]
  double max_log_weight = 0.0;               ///< best particle's log p(z|s) (seed 002 eq. 4.1 up to its constant)
  StereoCues cues;                           ///< the c_i of this frame
  Index frame = 0;                           ///< frames since reset()
};

/// The particle filter with its preallocated particles, per-chunk scratch and thread pool. Not copyable; one caller
/// at a time (the Python binding takes a lock).
class ParticleTracker {
 public:
  /// Throws InvalidArgument naming "model", "calibration..." or the settings field.
  ParticleTracker(const UpperBodyModel& model, const StereoCalibration& calibration, const TrackerSettings& settings);
  ~ParticleTracker();
  ParticleTracker(const ParticleTracker&) = delete;
  ParticleTracker& operator=(const ParticleTracker&) = delete;

  const UpperBodyModel& model() const { return model_; }
  const StereoCalibration& calibration() const { return calib_; }
  const TrackerSettings& settings() const { return settings_; }

  /// Every particle at s0 (kBodyDof, clamped to the limits) plus N(0, (spread sigma)^2) noise (spread >= 0),
  /// uniform weights, frame counter 0; the streams keyed by `seed`.
  void reset(const BodyVector& s0, double spread, std::uint64_t seed);
  /// One frame from the two RGB images (height x width x 3 uint8, row-major, sizes of the calibration): the cues
  /// (cues.hpp), then step(). Allocation-free after the first frame.
  const TrackResult& update(const std::uint8_t* left_rgb, const std::uint8_t* right_rgb);
  /// One frame from cues computed elsewhere (obs.width/height must match the calibration).
  const TrackResult& step(const Observation& obs);

  const MatrixR& particles() const { return particles_; }  ///< N x kBodyDof
  const Vector& weights() const { return p_; }             ///< normalised weights (N)
  const TrackResult& result() const { return result_; }
  /// The gradient images of the last update() (height x width each).
  const std::vector<float>& gradient(int image) const { return grad_[image]; }

 private:
  struct Chunk;
  void run_chunk(int c);
  void run_chunks();
  void worker(int c);

  UpperBodyModel model_;
  StereoCalibration calib_;
  TrackerSettings settings_;
  BodyVector sigma_;
  Index redraw_stride_ = 0;  // every redraw_stride_-th particle re-drawn in layer 0 (0 = off)
  MatrixR particles_, spare_;
  Vector log_w_, p_, cdf_;
  std::vector<std::unique_ptr<Chunk>> chunks_;
  CueWorkspace cue_ws_;
  std::vector<float> grad_[2];
  Observation obs_;
  const Observation* current_ = nullptr;
  int layer_ = 0;
  std::uint64_t seed_ = 0;
  TrackResult result_;
  // pool: chunk 0 on the caller, 1.. on persistent workers
  std::vector<std::thread> threads_;
  std::mutex mutex_;
  std::condition_variable start_cv_, done_cv_;
  std::uint64_t generation_ = 0;
  int pending_ = 0;
  bool stop_ = false;
};

}  // namespace hmmotion::perception
