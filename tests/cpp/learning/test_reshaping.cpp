#define BOOST_TEST_MODULE learning_reshaping
#include <boost/test/unit_test.hpp>

#include <cmath>

#include "assoc_fixtures.hpp"
#include "hmmotion/core/error.hpp"
#include "hmmotion/learning/key_features.hpp"
#include "hmmotion/learning/nac.hpp"
#include "hmmotion/learning/speed_adaptation.hpp"

using namespace hmmotion;
using namespace hmmotion::learning;

namespace {
auto arg_is(const char* a) {
  return [a](const InvalidArgument& e) { return e.argument() == a; };
}
}  // namespace

BOOST_AUTO_TEST_CASE(eq12_reproduces_observed_durations) {
  hmm::GaussianHMM m = test::ltr_full_model(6, 2, 21, 0.8);
  for (Index k = 0; k < 5; ++k) {
    m.transmat(k, k) = 0.6 + 0.06 * k;
    m.transmat(k, k + 1) = 1 - m.transmat(k, k);
  }
  const Vector e = m.expected_state_durations();
  for (double s_true : {0.7, 1.0, 1.6, 3.0}) {
    // an observed motion s_true times as long: its first two states' durations give s* (seed 003 eq. 11)
    Vector obs = e * s_true;
    const double s = speed_scale(m, obs, 1);
    BOOST_TEST(std::abs(s - s_true) < 1e-12);
    const hmm::GaussianHMM a = adapt_speed(m, s);
    const Vector e2 = a.expected_state_durations();
    for (Index k = 0; k < 5; ++k) BOOST_TEST(std::abs(e2(k) - obs(k)) < 1e-9 * obs(k));
    for (Index k = 0; k < 5; ++k) BOOST_TEST(std::abs(a.transmat(k, k + 1) - (1 - a.transmat(k, k))) < 1e-15);
    BOOST_TEST(a.transmat(5, 5) == 1.0);
  }
  VectorI path(7);
  path << 0, 0, 0, 1, 1, 2, 2;
  const Vector d = observed_state_durations(path, 6);
  BOOST_TEST(d(0) == 3.0);
  BOOST_TEST(d(1) == 2.0);
  BOOST_TEST(std::abs(speed_scale(m, d, 1) - 5.0 / (e(0) + e(1))) < 1e-12);
  // too fast for eq. 12: a duration below one frame
  BOOST_CHECK_EXCEPTION(adapt_speed(m, 0.1), InvalidArgument, arg_is("s"));
  SpeedSettings clamp;
  clamp.clamp = true;
  BOOST_TEST(adapt_speed(m, 0.1, clamp).transmat(0, 0) == 0.0);
  BOOST_CHECK_EXCEPTION(speed_scale(m, d, 0), InvalidArgument, arg_is("i"));
  BOOST_CHECK_EXCEPTION(speed_scale(m, Vector::Zero(6), 1), InvalidArgument, arg_is("observed_durations"));
}

BOOST_AUTO_TEST_CASE(key_features_threshold) {
  std::vector<hmm::GaussianHMM> parts = {test::ltr_full_model(10, 3, 31), test::ltr_full_model(10, 3, 32)};
  for (auto& p : parts)
    for (auto& c : p.covariances) c = 0.5 * Matrix::Identity(3, 3);
  parts[1].covariances[9] = 0.0001 * Matrix::Identity(3, 3);  // part 1, state 9: variance 1e-4, sd 0.01
  parts[1].covariances[4] = 0.001 * Matrix::Identity(3, 3);   // sd 0.032 > 0.02, variance 1e-3 < 0.02
  KeyFeatureSettings st;
  const KeyFeatureResult lit = key_features(parts, st);
  BOOST_TEST(lit.key_parts == std::vector<Index>{1}, boost::test_tools::per_element());
  BOOST_TEST(lit.key_states[1] == (std::vector<Index>{4, 9}), boost::test_tools::per_element());
  BOOST_TEST(lit.best_part == 1);
  BOOST_TEST(lit.best_state == 9);
  st.measure = SpreadMeasure::StandardDeviation;
  const KeyFeatureResult sd = key_features(parts, st);
  BOOST_TEST(sd.key_states[1] == std::vector<Index>{9}, boost::test_tools::per_element());
  BOOST_TEST(std::abs(sd.spread[1](9, 0) - 0.01) < 1e-12);
  st.threshold = -1;
  BOOST_CHECK_EXCEPTION(key_features(parts, st), InvalidArgument, arg_is("threshold"));
  st.threshold = 0.02;
  st.dims = {3};
  BOOST_CHECK_EXCEPTION(key_features(parts, st), InvalidArgument, arg_is("dims"));
  BOOST_CHECK_EXCEPTION(key_features({}, {}), InvalidArgument, arg_is("part_models"));
}

// A linear-Gaussian toy with a known optimum: the context e ~ N(0, I), the right key position y* = mu + G' e, the
// penalty the mean distance |x_mod,t - y*| (seed 003 eqs. 2-3 with y* in place of mu_i). The optimum is Theta = G.
double toy_run(int baseline, std::uint64_t seed, MatrixR& theta_out, double& first, double& last, int n_ep = 3000) {
  const Index E = 2, Dk = 2;
  MatrixR G(E, Dk);
  G << 0.8, -0.3, 0.2, 0.5;
  Vector mu(2), var(2);
  mu << 1.0, 2.0;
  var << 0.01, 0.01;
  NACSettings st;  // the defaults: alpha 20, beta 0, window 5, angle_tol 0.2, w_max 0.01, min_episodes 20
  st.baseline = baseline >= 1;
  st.context_baseline = baseline >= 2;
  st.seed = seed;
  NaturalActorCritic nac(E, mu, var, st);
  Rng env(seed + 1000);
  first = last = 0;
  for (int ep = 0; ep < n_ep; ++ep) {
    Vector e(E);
    e << env.normal(), env.normal();
    const Vector target = mu + G.transpose() * e;
    const MatrixR x = nac.sample(e, 10);
    double pen = 0;
    for (Index t = 0; t < x.rows(); ++t) pen += (x.row(t).transpose() - target).norm();
    pen /= static_cast<double>(x.rows());
    if (ep < 100) first += pen / 100;
    if (ep >= n_ep - 100) last += pen / 100;
    nac.observe(e, x, pen);
  }
  theta_out = nac.theta();
  return (nac.theta() - G).cwiseAbs().maxCoeff();
}

BOOST_AUTO_TEST_CASE(nac_converges_to_the_linear_gaussian_optimum) {
  // with the context baseline (named extension) every seed tried converges (docs/notes/association.md)
  for (std::uint64_t seed : {0, 1, 2, 3, 4, 5, 6, 7}) {
    MatrixR th;
    double first, last;
    const double err = toy_run(2, seed, th, first, last);
    BOOST_TEST_MESSAGE("baseline, seed " << seed << ": |Theta - G|max " << err << " penalty " << first << " -> "
                                         << last);
    BOOST_TEST(err < 0.05);
    BOOST_TEST(last < 0.25 * first);
  }
  // literal seed 003 eqs. 5-6 (no baseline) and the constant baseline: unreliable (they diverge on some seeds,
  // docs/notes/association.md); only checked to run and to update Theta
  for (int b : {0, 1}) {
    MatrixR th;
    double first, last;
    toy_run(b, 5, th, first, last, 500);
    BOOST_TEST(th.cwiseAbs().maxCoeff() > 0.0);
  }
  // seeded: the same seed, the same Theta
  MatrixR a, b;
  double f, l;
  toy_run(2, 9, a, f, l, 500);
  toy_run(2, 9, b, f, l, 500);
  BOOST_TEST((a - b).cwiseAbs().maxCoeff() == 0.0);
}

BOOST_AUTO_TEST_CASE(nac_settings_errors) {
  Vector mu = Vector::Zero(2), var = Vector::Ones(2);
  NACSettings st;
  st.gamma = 0;
  BOOST_CHECK_EXCEPTION(NaturalActorCritic(2, mu, var, st), InvalidArgument, arg_is("gamma"));
  st = {};
  st.window = 0;
  BOOST_CHECK_EXCEPTION(NaturalActorCritic(2, mu, var, st), InvalidArgument, arg_is("window"));
  st = {};
  st.beta = 2;
  BOOST_CHECK_EXCEPTION(NaturalActorCritic(2, mu, var, st), InvalidArgument, arg_is("beta"));
  BOOST_CHECK_EXCEPTION(NaturalActorCritic(2, mu, -var, {}), InvalidArgument, arg_is("key_var"));
  NaturalActorCritic nac(2, mu, var, {});
  BOOST_CHECK_EXCEPTION(nac.observe(Vector::Zero(3), MatrixR::Zero(2, 2), 0.0), InvalidArgument, arg_is("e"));
}
