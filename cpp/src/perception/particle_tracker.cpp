// The configuration-space particle filter of seed 002 sec. 4.3.1 (perception/particle_tracker.hpp).
#include "hmmotion/perception/particle_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Geometry>

#include "hmmotion/core/error.hpp"

namespace hmmotion::perception {

namespace {
// a counter-based stream: splitmix64 from a key mixed from (seed, frame, layer, particle), so every particle's
// draws are the same whichever thread computes them
struct Stream {
  std::uint64_t state;
  static std::uint64_t mix(std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  Stream(std::uint64_t seed, std::uint64_t frame, std::uint64_t layer, std::uint64_t k)
      : state(mix(mix(mix(mix(seed + 0x9E3779B97F4A7C15ULL) ^ frame) ^ (layer + 0x632BE59BD9B4E019ULL)) ^ k)) {}
  std::uint64_t next() { return mix(state += 0x9E3779B97F4A7C15ULL); }
  double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }  // [0, 1)
  // two standard normals (Box-Muller)
  void normal2(double& a, double& b) {
    const double u1 = 1.0 - uniform(), u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1)), phi = 6.283185307179586 * u2;
    a = r * std::cos(phi);
    b = r * std::sin(phi);
  }
};
constexpr std::uint64_t kResetFrame = ~std::uint64_t{0};
constexpr std::uint64_t kRedrawLayer = 0x5EED0000ULL;

// one arm (q: elevation, abduction, twist, elbow; sg = +1 left, -1 right) re-drawn so that its hand is at c: the
// elbow flexion from the shoulder-hand distance, a uniform swivel of the elbow about the shoulder-hand line, and the
// shoulder angles from the upper arm's rotation R_s = Ry(-e) Rx(sg a) Rz(sg t) (body_model.hpp), whose -z column is
// the upper arm's direction and whose x column follows from the forearm's direction (sf x - cf z)
void arm_from_hand(const UpperBodyModel& m, const Vector3& shoulder, const Vector3& c, double sg, Stream& rng,
                   double* q) {
  const double lu = m.upper_arm_length, lf = m.forearm_length;
  Vector3 u = c - shoulder;
  double d = u.norm();
  const double dmin = std::abs(lu - lf) + 1e-6, dmax = lu + lf - 1e-6;
  if (d < 1e-9) u = Vector3(0, 0, -1), d = dmin;
  u /= d;
  d = std::min(std::max(d, dmin), dmax);
  const double cf = std::min(1.0, std::max(-1.0, (d * d - lu * lu - lf * lf) / (2 * lu * lf)));
  const double sf = std::sqrt(1.0 - cf * cf);
  const double x = (lu * lu - lf * lf + d * d) / (2 * d), r = std::sqrt(std::max(0.0, lu * lu - x * x));
  Vector3 v1 = u.cross(Vector3(1, 0, 0));
  if (v1.norm() < 1e-6) v1 = u.cross(Vector3(0, 1, 0));
  v1.normalize();
  const Vector3 v2 = u.cross(v1);
  const double phi = 6.283185307179586 * rng.uniform();
  const Vector3 elbow = shoulder + x * u + r * (std::cos(phi) * v1 + std::sin(phi) * v2);
  const Vector3 hand = shoulder + d * u;
  const Vector3 zc = -(elbow - shoulder) / lu;
  const Vector3 df = (hand - elbow) / lf;
  Vector3 xc = sf > 1e-9 ? Vector3((df + cf * zc) / sf) : Vector3(zc.unitOrthogonal());
  xc = (xc - xc.dot(zc) * zc).normalized();
  const Vector3 yc = zc.cross(xc);
  // R = Ry(α) Rx(β) Rz(γ) with α = -e, β = sg a, γ = sg t (python hmmotion.perception.arm_angles_from_rotation)
  const double beta = std::asin(std::min(1.0, std::max(-1.0, -zc[1])));
  const double alpha = std::atan2(zc[0], zc[2]);
  const double gamma = std::atan2(xc[1], yc[1]);
  q[0] = -alpha;
  q[1] = sg * beta;
  q[2] = sg * gamma;
  q[3] = std::acos(cf);
}
}  // namespace

void TrackerSettings::validate() const {
  HMMOTION_CHECK_ARG(n_particles >= 1 && n_particles <= 10000000, "settings.n_particles", "expected 1..1e7, got ",
                     n_particles);
  HMMOTION_CHECK_ARG(sigma.size() == 0 || sigma.size() == kBodyDof, "settings.sigma", "expected ", kBodyDof,
                     " values or none, got ", sigma.size());
  HMMOTION_CHECK_ARG(sigma.size() == 0 || (sigma.allFinite() && (sigma.array() > 0).all()), "settings.sigma",
                     "expected positive finite values");
  HMMOTION_CHECK_ARG(n_layers >= 1 && n_layers <= 100, "settings.n_layers", "expected 1..100, got ", n_layers);
  HMMOTION_CHECK_ARG(layer_sigma_factor > 0 && layer_sigma_factor <= 1, "settings.layer_sigma_factor",
                     "expected (0, 1], got ", layer_sigma_factor);
  HMMOTION_CHECK_ARG(layer_beta > 0 && layer_beta <= 1, "settings.layer_beta", "expected (0, 1], got ", layer_beta);
  HMMOTION_CHECK_ARG(std::isfinite(redraw_fraction) && redraw_fraction >= 0 && redraw_fraction <= 0.5,
                     "settings.redraw_fraction", "expected [0, 0.5], got ", redraw_fraction);
  HMMOTION_CHECK_ARG(n_threads >= 1 && n_threads <= 256, "settings.n_threads", "expected 1..256, got ", n_threads);
  likelihood.validate();
  cues.validate();
}

struct ParticleTracker::Chunk {
  Index begin = 0, end = 0;
  BodyPose pose;
};

ParticleTracker::ParticleTracker(const UpperBodyModel& model, const StereoCalibration& calibration,
                                 const TrackerSettings& settings)
    : model_(model), calib_(calibration), settings_(settings) {
  model_.validate();
  calib_.validate();
  settings_.validate();
  if (settings_.sigma.size() == kBodyDof) {
    sigma_ = settings_.sigma;
  } else {
    sigma_ << 0.08, 0.08, 0.08, 0.1, 0.08, 0.08, 0.08, 0.1;
  }
  redraw_stride_ = settings_.redraw_fraction > 0
                       ? std::max<Index>(1, static_cast<Index>(std::llround(1.0 / settings_.redraw_fraction)))
                       : 0;
  const Index N = settings_.n_particles;
  particles_.resize(N, kBodyDof);
  spare_.resize(N, kBodyDof);
  log_w_.resize(N);
  p_.resize(N);
  cdf_.resize(N);
  const size_t npx = static_cast<size_t>(calib_.left.width) * calib_.left.height;
  grad_[0].assign(npx, 0.0f);
  grad_[1].assign(npx, 0.0f);
  const int T = static_cast<int>(std::min<Index>(settings_.n_threads, N));
  for (int c = 0; c < T; ++c) {
    auto ch = std::make_unique<Chunk>();
    ch->begin = N * c / T;
    ch->end = N * (c + 1) / T;
    chunks_.push_back(std::move(ch));
  }
  for (int c = 1; c < T; ++c) threads_.emplace_back([this, c] { worker(c); });
  reset(BodyVector::Zero(), 1.0, settings_.seed);
}

ParticleTracker::~ParticleTracker() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  start_cv_.notify_all();
  for (auto& t : threads_) t.join();
}

void ParticleTracker::reset(const BodyVector& s0, double spread, std::uint64_t seed) {
  HMMOTION_CHECK_ARG(s0.allFinite(), "s0", "expected finite joint angles");
  HMMOTION_CHECK_ARG(std::isfinite(spread) && spread >= 0, "spread", "expected >= 0, got ", spread);
  seed_ = seed;
  BodyVector c = s0;
  clamp_to_limits(model_, c.data());
  for (Index k = 0; k < particles_.rows(); ++k) {
    Stream rng(seed_, kResetFrame, 0, static_cast<std::uint64_t>(k));
    double* s = particles_.row(k).data();
    for (int i = 0; i < kBodyDof; i += 2) {
      double a, b;
      rng.normal2(a, b);
      s[i] = c[i] + spread * sigma_[i] * a;
      s[i + 1] = c[i + 1] + spread * sigma_[i + 1] * b;
    }
    clamp_to_limits(model_, s);
  }
  p_.setConstant(1.0 / static_cast<double>(particles_.rows()));
  log_w_.setZero();
  result_ = TrackResult();
  result_.estimate = c;
  forward_kinematics(model_, c.data(), result_.pose);
}

const TrackResult& ParticleTracker::update(const std::uint8_t* left_rgb, const std::uint8_t* right_rgb) {
  const int W = calib_.left.width, H = calib_.left.height;
  gradient_image(left_rgb, W, H, settings_.cues, cue_ws_, grad_[0].data());
  gradient_image(right_rgb, W, H, settings_.cues, cue_ws_, grad_[1].data());
  obs_.gradient_left = grad_[0].data();
  obs_.gradient_right = grad_[1].data();
  obs_.width = W;
  obs_.height = H;
  stereo_cues(left_rgb, right_rgb, calib_, model_, settings_.cues, cue_ws_, obs_.cues);
  return step(obs_);
}

const TrackResult& ParticleTracker::step(const Observation& obs) {
  HMMOTION_CHECK_ARG(obs.width == calib_.left.width && obs.height == calib_.left.height, "observation",
                     "expected gradient images of ", calib_.left.width, " x ", calib_.left.height, ", got ", obs.width,
                     " x ", obs.height);
  HMMOTION_CHECK_ARG(!settings_.likelihood.use_gradient || (obs.gradient_left && obs.gradient_right), "observation",
                     "expected both gradient images");
  const Index N = particles_.rows();
  const int L = settings_.n_layers;
  const std::uint64_t frame = static_cast<std::uint64_t>(result_.frame);
  for (int l = 0; l < L; ++l) {
    // systematic resampling from the current weights (one uniform per frame and layer)
    double acc = 0.0;
    for (Index k = 0; k < N; ++k) cdf_[k] = (acc += p_[k]);
    Stream rng(seed_, frame, static_cast<std::uint64_t>(l), static_cast<std::uint64_t>(N));
    const double step = acc / static_cast<double>(N);
    double u = rng.uniform() * step;
    Index j = 0;
    for (Index k = 0; k < N; ++k, u += step) {
      while (j < N - 1 && cdf_[j] <= u) ++j;
      spare_.row(k) = particles_.row(j);
    }
    particles_.swap(spare_);
    // diffuse and weigh every particle (chunks in parallel)
    current_ = &obs;
    layer_ = l;
    run_chunks();
    // normalise in the log domain
    const double m = log_w_.maxCoeff();
    double sum = 0.0;
    for (Index k = 0; k < N; ++k) sum += (p_[k] = std::exp(log_w_[k] - m));
    p_ /= sum;
    double ss = 0.0;
    for (Index k = 0; k < N; ++k) ss += p_[k] * p_[k];
    result_.ess = 1.0 / ss;
    result_.max_log_weight = m / std::pow(settings_.layer_beta, L - 1 - l);
  }
  // the estimate: the weighted mean over all particles (seed 002 sec. 4.3.1)
  BodyVector mean = BodyVector::Zero();
  for (Index k = 0; k < N; ++k) mean += p_[k] * particles_.row(k).transpose();
  result_.estimate = mean;
  forward_kinematics(model_, mean.data(), result_.pose);
  result_.cues = obs.cues;
  ++result_.frame;
  return result_;
}

// diffuse (seed 002 sec. 4.3.1's motion model: Gaussian, reflected at the limits) and weigh (seed 002 eq. 4.1, raised
// to the layer's β) the particles of chunk c
void ParticleTracker::run_chunk(int c) {
  Chunk& ch = *chunks_[static_cast<size_t>(c)];
  const int L = settings_.n_layers, l = layer_;
  const double scale = std::pow(settings_.layer_sigma_factor, l);
  const double beta = std::pow(settings_.layer_beta, L - 1 - l);
  const std::uint64_t frame = static_cast<std::uint64_t>(result_.frame);
  for (Index k = ch.begin; k < ch.end; ++k) {
    Stream rng(seed_, frame, static_cast<std::uint64_t>(l), static_cast<std::uint64_t>(k));
    double* s = particles_.row(k).data();
    if (l == 0 && redraw_stride_ > 0 && (k + static_cast<Index>(frame)) % redraw_stride_ == 0) {
      const int arm = static_cast<int>((k / redraw_stride_ + static_cast<Index>(frame)) % 2);
      Stream rd(seed_, frame, kRedrawLayer, static_cast<std::uint64_t>(k));
      double* q = s + 4 * arm;
      if (current_->cues.found[arm]) {
        arm_from_hand(model_, arm == 0 ? model_.shoulder_left : model_.shoulder_right,
                      current_->cues.c.row(arm).transpose(), arm == 0 ? 1.0 : -1.0, rd, q);
      } else {
        for (int i = 0; i < 4; ++i)
          q[i] = model_.lower[4 * arm + i] + rd.uniform() * (model_.upper[4 * arm + i] - model_.lower[4 * arm + i]);
      }
      clamp_to_limits(model_, s);
    }
    for (int i = 0; i < kBodyDof; i += 2) {
      double a, b;
      rng.normal2(a, b);
      s[i] += scale * sigma_[i] * a;
      s[i + 1] += scale * sigma_[i + 1] * b;
    }
    reflect_into_limits(model_, s);
    log_w_[k] = beta * log_likelihood(model_, calib_, *current_, s, settings_.likelihood, ch.pose);
  }
}

void ParticleTracker::worker(int c) {
  std::uint64_t seen = 0;
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      start_cv_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
    }
    run_chunk(c);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (--pending_ == 0) done_cv_.notify_one();
    }
  }
}

void ParticleTracker::run_chunks() {
  const int T = static_cast<int>(chunks_.size());
  if (T > 1) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      pending_ = T - 1;
      ++generation_;
    }
    start_cv_.notify_all();
  }
  run_chunk(0);
  if (T > 1) {
    std::unique_lock<std::mutex> lock(mutex_);
    done_cv_.wait(lock, [&] { return pending_ == 0; });
  }
}

}  // namespace hmmotion::perception
