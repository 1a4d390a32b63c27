// The perception area: triangulation of a known point, forward kinematics at known poses, seed 002 eq. 4.1's terms
// (distance exact, gradient maximal on the true contour), the tracker's determinism (same seed, any thread count),
// a static scene tracked to its configuration, the recovery option (re-drawn arms on the hand cues), the stereo
// pairing of two hands on the same image rows, and typed errors.
#define BOOST_TEST_MODULE perception_particle_tracker
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <vector>

#include "hmmotion/core/error.hpp"
#include "hmmotion/perception/particle_tracker.hpp"

using namespace hmmotion;
using namespace hmmotion::perception;

#include "../robot/alloc_counter.hpp"

namespace {
// a stereo pair 1.5 m in front of the body looking along -x, 6.5 cm apart (the rig of hmmotion.perception)
StereoCalibration rig() {
  StereoCalibration c;
  Camera* cams[2] = {&c.left, &c.right};
  for (int i = 0; i < 2; ++i) {
    Camera& k = *cams[i];
    k.width = 320;
    k.height = 240;
    k.fx = k.fy = 120.0 / std::tan(22.5 * M_PI / 180.0);
    k.cx = 160;
    k.cy = 120;
    // camera x = world +y, camera y (down) = world -z, camera z (forward) = world -x
    k.R << 0, 1, 0, 0, 0, -1, -1, 0, 0;
    const Vector3 centre(1.5, i == 0 ? -0.0325 : 0.0325, 1.4);
    k.t = -k.R * centre;
  }
  return c;
}

BodyVector truth() {
  BodyVector s;
  s << 0.8, 0.3, 0.4, 1.2, 1.4, 0.2, -0.3, 0.6;
  return s;
}

// an observation whose gradient images are 1 exactly on the contour of s (and the cues its true hands and head)
struct Synthetic {
  std::vector<float> g[2];
  Observation obs;
  Synthetic(const UpperBodyModel& m, const StereoCalibration& c, const BodyVector& s, const LikelihoodSettings& ls) {
    for (auto& im : g) im.assign(320 * 240, 0.0f);
    BodyPose p;
    forward_kinematics(m, s.data(), p);
    visit_contour(m, c, p, ls, [&](double u, double v, int img) {
      const int i = static_cast<int>(u), j = static_cast<int>(v);
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di)
          if (i + di >= 0 && i + di < 320 && j + dj >= 0 && j + dj < 240) g[img][(j + dj) * 320 + i + di] = 1.0f;
    });
    obs.gradient_left = g[0].data();
    obs.gradient_right = g[1].data();
    obs.width = 320;
    obs.height = 240;
    obs.cues.c.row(0) = p.hand[0].transpose();
    obs.cues.c.row(1) = p.hand[1].transpose();
    obs.cues.c.row(2) = p.head.transpose();
  }
};
}  // namespace

BOOST_AUTO_TEST_CASE(triangulation_recovers_a_known_point) {
  const StereoCalibration c = rig();
  c.validate();
  for (const Vector3& p : {Vector3(0.3, 0.2, 1.5), Vector3(-0.2, -0.4, 1.0), Vector3(0.6, 0.0, 1.9)}) {
    double ul = 0, vl = 0, ur = 0, vr = 0, gap = 1;
    BOOST_REQUIRE(c.left.project(p, ul, vl));
    BOOST_REQUIRE(c.right.project(p, ur, vr));
    BOOST_TEST(ul - ur > 0.0);  // positive disparity: the left camera sees the point further right
    const Vector3 q = triangulate(c, ul, vl, ur, vr, &gap);
    BOOST_TEST((q - p).norm() < 1e-9);
    BOOST_TEST(gap < 1e-9);
  }
}

BOOST_AUTO_TEST_CASE(forward_kinematics_at_known_poses) {
  const UpperBodyModel m;
  BodyPose p;
  BodyVector s = BodyVector::Zero();
  forward_kinematics(m, s.data(), p);  // arms hanging
  const double L = m.upper_arm_length + m.forearm_length;
  BOOST_TEST((p.hand[0] - (m.shoulder_left - Vector3(0, 0, L))).norm() < 1e-12);
  BOOST_TEST((p.hand[1] - (m.shoulder_right - Vector3(0, 0, L))).norm() < 1e-12);
  s[0] = M_PI / 2;             // left arm raised forward
  s[4 + 1] = M_PI / 2 - 1e-9;  // right arm abducted outward (to -y)
  s[4 + 3] = M_PI / 2;         // right elbow bent 90 deg: forearm forward
  forward_kinematics(m, s.data(), p);
  BOOST_TEST((p.hand[0] - (m.shoulder_left + Vector3(L, 0, 0))).norm() < 1e-12);
  BOOST_TEST((p.elbow[1] - (m.shoulder_right + Vector3(0, -m.upper_arm_length, 0))).norm() < 1e-6);
  BOOST_TEST((p.hand[1] - (p.elbow[1] + Vector3(m.forearm_length, 0, 0))).norm() < 1e-6);
}

BOOST_AUTO_TEST_CASE(eq_4_1_distance_term_is_exact_and_gradient_term_is_maximal_on_the_true_contour) {
  const UpperBodyModel m;
  const StereoCalibration c = rig();
  LikelihoodSettings ls;
  const BodyVector s = truth();
  Synthetic syn(m, c, s, ls);
  BodyPose p;
  LikelihoodTerms t = likelihood_terms(m, c, syn.obs, s.data(), ls, p);
  BOOST_TEST(t.distance < 1e-20);
  BOOST_TEST(t.gradient < 1e-6);  // every contour point on an edge pixel
  BOOST_TEST(t.m_g == 2 * (2 * 2 * 2 * ls.edge_samples + 2 * ls.circle_samples));
  // d_i = |f_i(s) - c_i|^2, and 0 for a zero c_i
  Observation o = syn.obs;
  o.cues.c(0, 0) += 0.1;
  o.cues.c.row(1).setZero();
  t = likelihood_terms(m, c, o, s.data(), ls, p);
  BOOST_TEST(std::abs(t.distance - 0.01) < 1e-12);
  const double ll = log_likelihood(m, c, o, s.data(), ls, p);
  BOOST_TEST(std::abs(ll + 0.5 * (t.distance / (ls.sigma_d * ls.sigma_d) + t.gradient / (ls.sigma_g * ls.sigma_g))) <
             1e-9);
  // every joint moved by 0.15 rad either way lowers the likelihood, for either cue alone
  for (int cue = 0; cue < 2; ++cue) {
    LikelihoodSettings one = ls;
    one.use_distance = cue == 0;
    one.use_gradient = cue == 1;
    const double best = log_likelihood(m, c, syn.obs, s.data(), one, p);
    for (int i = 0; i < kBodyDof; ++i)
      for (double d : {-0.15, 0.15}) {
        BodyVector q = s;
        q[i] += d;
        if (cue == 0 && (i == 2 || i == 6)) continue;  // twist does not move the hand: the distance cue cannot see it
        BOOST_TEST(log_likelihood(m, c, syn.obs, q.data(), one, p) < best, "cue " << cue << " joint " << i);
      }
  }
}

BOOST_AUTO_TEST_CASE(same_seed_same_result_whatever_the_thread_count) {
  const UpperBodyModel m;
  const StereoCalibration c = rig();
  TrackerSettings st;
  st.n_particles = 301;
  st.n_layers = 2;
  Synthetic syn(m, c, truth(), st.likelihood);
  std::vector<BodyVector> ref;
  for (int threads : {1, 3, 4}) {
    st.n_threads = threads;
    ParticleTracker tr(m, c, st);
    tr.reset(BodyVector::Constant(0.3), 1.0, 42);
    for (int f = 0; f < 5; ++f) {
      const BodyVector e = tr.step(syn.obs).estimate;
      if (threads == 1) {
        ref.push_back(e);
      } else {
        BOOST_TEST((e - ref[static_cast<size_t>(f)]).cwiseAbs().maxCoeff() == 0.0);
      }
    }
  }
  st.n_threads = 1;
  ParticleTracker other(m, c, st);
  other.reset(BodyVector::Constant(0.3), 1.0, 43);
  BOOST_TEST((other.step(syn.obs).estimate - ref[0]).cwiseAbs().maxCoeff() > 0.0);  // another seed differs
}

BOOST_AUTO_TEST_CASE(a_static_scene_is_tracked_to_its_configuration) {
  const UpperBodyModel m;
  const StereoCalibration c = rig();
  TrackerSettings st;
  st.n_particles = 400;
  st.n_layers = 3;  // annealing narrows the cloud within a frame
  const BodyVector s = truth();
  Synthetic syn(m, c, s, st.likelihood);
  ParticleTracker tr(m, c, st);
  BodyVector start = s;
  start.array() += 0.25;
  tr.reset(start, 0.5, 1);
  for (int f = 0; f < 30; ++f) tr.step(syn.obs);
  const TrackResult& r = tr.result();
  BOOST_TEST((r.pose.hand[0] - syn.obs.cues.c.row(0).transpose()).norm() < 0.03);
  BOOST_TEST((r.pose.hand[1] - syn.obs.cues.c.row(1).transpose()).norm() < 0.03);
  for (int i : {0, 1, 3, 4, 5, 7})
    BOOST_TEST(std::abs(r.estimate[i] - s[i]) < 0.1,
               "joint " << i << ": " << r.estimate[i] << " vs " << s[i] << " hands "
                        << (r.pose.hand[1] - syn.obs.cues.c.row(1).transpose()).norm());
}

// the recovery option: the re-drawn arms put their hands on the triangulated hands (before the diffusion, which is
// ~0 here), the other particles keep theirs; a tracker reset far away re-acquires with it; same result whatever the
// thread count
BOOST_AUTO_TEST_CASE(redrawn_arms_put_their_hands_on_the_cues_and_recover_from_a_far_reset) {
  const UpperBodyModel m;
  const StereoCalibration c = rig();
  TrackerSettings st;
  st.n_particles = 200;
  st.sigma = Vector::Constant(kBodyDof, 1e-12);
  st.redraw_fraction = 0.5;  // stride 2: even particles in frame 0, one arm each, alternating
  const BodyVector s = truth();
  Synthetic syn(m, c, s, st.likelihood);
  for (bool& f : syn.obs.cues.found) f = true;
  ParticleTracker tr(m, c, st);
  BodyVector far;
  far << 2.9, 0.3, 0.0, 0.2, 2.9, 0.3, 0.0, 0.2;
  tr.reset(far, 0.0, 7);
  tr.step(syn.obs);
  int on_cue = 0, redrawn = 0;
  BodyPose p;
  for (Index k = 0; k < st.n_particles; ++k) {
    forward_kinematics(m, tr.particles().row(k).data(), p);
    if (k % 2 == 0) {
      const int arm = static_cast<int>((k / 2) % 2);
      ++redrawn;
      // a swivel whose shoulder angles fall outside the limits is clamped and misses; most do not
      if ((p.hand[arm] - syn.obs.cues.c.row(arm).transpose()).norm() < 1e-6) ++on_cue;
      const BodyVector q = tr.particles().row(k).transpose();
      BOOST_TEST((q.segment<4>(4 * (1 - arm)) - far.segment<4>(4 * (1 - arm))).cwiseAbs().maxCoeff() < 1e-9);
    } else {
      BOOST_TEST((tr.particles().row(k).transpose() - far).cwiseAbs().maxCoeff() < 1e-9);
    }
  }
  BOOST_TEST(on_cue > redrawn / 3, on_cue << " of " << redrawn << " re-drawn hands on the cue");

  // recovery: annealed, reset with both arms overhead; with the option both hands within 5 cm after 5 frames;
  // with and without it, the same estimate for 1 and 2 threads
  TrackerSettings an;
  an.n_particles = 300;
  an.n_layers = 4;
  an.sigma = Vector::Constant(kBodyDof, 0.3);
  an.likelihood.hands = HandAssignment::Best;
  for (double fraction : {0.0, 0.05}) {
    an.redraw_fraction = fraction;
    std::vector<BodyVector> runs;
    for (int threads : {1, 2}) {
      an.n_threads = threads;
      ParticleTracker t(m, c, an);
      t.reset(far, 0.5, 3);
      for (int f = 0; f < 5; ++f) t.step(syn.obs);
      runs.push_back(t.result().estimate);
      if (fraction > 0) {
        for (int arm = 0; arm < 2; ++arm)
          BOOST_TEST((t.result().pose.hand[arm] - syn.obs.cues.c.row(arm).transpose()).norm() < 0.05);
      }
    }
    BOOST_TEST((runs[0] - runs[1]).cwiseAbs().maxCoeff() == 0.0);
  }
  an.redraw_fraction = 0.6;
  BOOST_CHECK_THROW(ParticleTracker(m, c, an), InvalidArgument);
}

BOOST_AUTO_TEST_CASE(bad_input_names_the_argument) {
  const UpperBodyModel m;
  StereoCalibration c = rig();
  TrackerSettings st;
  st.n_particles = 0;
  BOOST_CHECK_THROW(ParticleTracker(m, c, st), InvalidArgument);
  st = TrackerSettings();
  st.likelihood.use_distance = st.likelihood.use_gradient = false;
  BOOST_CHECK_THROW(ParticleTracker(m, c, st), InvalidArgument);
  st = TrackerSettings();
  StereoCalibration missing;  // a default calibration: no intrinsics
  try {
    ParticleTracker t(m, missing, st);
    BOOST_FAIL("no throw");
  } catch (const InvalidArgument& e) {
    BOOST_TEST(e.argument().rfind("calibration", 0) == 0);
  }
  ParticleTracker tr(m, c, st);
  Observation o;
  o.width = 640;
  o.height = 480;
  BOOST_CHECK_THROW(tr.step(o), InvalidArgument);
}

// grey images with a skin-coloured 9 x 9 square where each given point projects, shifted down by shift[image][point]
// rows (a centroid moved by a partial occlusion)
static void skin_squares(const StereoCalibration& c, const std::vector<Vector3>& points, const int shift[2][3],
                         std::vector<std::uint8_t> img[2]) {
  const Camera* cams[2] = {&c.left, &c.right};
  for (int i = 0; i < 2; ++i) {
    img[i].assign(320 * 240 * 3, 128);
    for (size_t k = 0; k < points.size(); ++k) {
      double u = 0, v = 0;
      BOOST_REQUIRE(cams[i]->project(points[k], u, v));
      const int v0 = static_cast<int>(v) + shift[i][k];
      for (int y = v0 - 4; y <= v0 + 4; ++y)
        for (int z = static_cast<int>(u) - 4; z <= static_cast<int>(u) + 4; ++z) {
          std::uint8_t* q = &img[i][(static_cast<size_t>(y) * 320 + z) * 3];
          q[0] = 230;
          q[1] = 158;
          q[2] = 122;
        }
    }
  }
}

BOOST_AUTO_TEST_CASE(two_hands_on_the_same_rows_are_paired_and_labelled_correctly) {
  // both arms hanging at rest (the start and end of the reaches): the two hands project onto the same image rows in
  // both images, so the row difference alone cannot tell the right pairing from the crossed one (issue 17). With the
  // left image's right hand and the right image's left hand one row lower, the crossed pair (left hand in the left
  // image, right hand in the right one) has the smaller row difference; it triangulates near the cameras, and the
  // other crossed pair behind them. The greedy smallest-row-difference match found one hand near the cameras here.
  const UpperBodyModel m;
  const StereoCalibration c = rig();
  CueWorkspace ws;
  for (double lift : {0.0, 0.15, 0.3}) {
    BodyVector s;
    s << 0.1 + lift, 0.1, 0.0, 0.3, 0.1 + lift, 0.1, 0.0, 0.3;
    BodyPose p;
    forward_kinematics(m, s.data(), p);
    std::vector<std::uint8_t> img[2];
    const int shift[2][3] = {{0, 1, 0}, {1, 0, 0}};
    skin_squares(c, {p.hand[0], p.hand[1], p.head}, shift, img);
    StereoCues out;
    stereo_cues(img[0].data(), img[1].data(), c, m, CueSettings(), ws, out);
    BOOST_TEST(out.blobs_left == 3);
    BOOST_TEST(out.blobs_right == 3);
    for (int h = 0; h < 2; ++h) {
      BOOST_TEST_REQUIRE(out.found[h], "hand " << h << " at lift " << lift);
      // a centroid is within half a pixel of the projection: a few cm in depth at 1.5 m with a 6.5 cm baseline
      BOOST_TEST((out.c.row(h).transpose() - p.hand[h]).norm() < 0.1, "hand " << h << " at lift " << lift);
    }
    BOOST_TEST(out.found[2]);
    BOOST_TEST((out.c.row(2).transpose() - p.head).norm() < 0.1);
  }
  CueSettings strict;
  BOOST_CHECK_THROW((strict.reach_margin = -0.1, strict.validate()), InvalidArgument);
}

#ifdef HMMOTION_COUNT_MALLOC
BOOST_AUTO_TEST_CASE(a_frame_allocates_nothing_after_the_first) {
  const UpperBodyModel m;
  const StereoCalibration c = rig();
  // grey images with two skin-coloured squares where the hands project
  std::vector<std::uint8_t> img[2];
  BodyPose p;
  const BodyVector s = truth();
  forward_kinematics(m, s.data(), p);
  const int shift[2][3] = {{0, 0, 0}, {0, 0, 0}};
  skin_squares(c, {p.hand[0], p.hand[1]}, shift, img);
  for (int threads : {1, 2}) {
    TrackerSettings st;
    st.n_particles = 300;
    st.n_layers = 2;
    st.n_threads = threads;
    ParticleTracker tr(m, c, st);
    const TrackResult& first = tr.update(img[0].data(), img[1].data());
    BOOST_TEST(first.cues.found[0]);
    BOOST_TEST(first.cues.found[1]);
    const long n = count_allocations([&] {
      for (int f = 0; f < 5; ++f) tr.update(img[0].data(), img[1].data());
    });
    BOOST_TEST(n == 0);
  }
}
#endif
