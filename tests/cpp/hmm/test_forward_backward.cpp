#define BOOST_TEST_MODULE hmm_forward_backward
#include <boost/test/unit_test.hpp>

#include <cmath>

#include "fixtures.hpp"
#include "hmmotion/core/error.hpp"
#include "hmmotion/core/logsumexp.hpp"
#include "hmmotion/hmm/emission.hpp"
#include "hmmotion/hmm/forward_backward.hpp"
#include "hmmotion/hmm/viterbi.hpp"

using namespace hmmotion;
using namespace hmmotion::hmm;
namespace tt = boost::test_tools;

namespace {
// brute force over all K^T paths: log p(x), posteriors, best path
struct Brute {
  double loglik = kNegInf, best = kNegInf;
  VectorI best_path;
  MatrixR gamma;
};

Brute enumerate(const GaussianHMM& m, const MatrixR& x) {
  const Index k = m.n_states(), T = x.rows();
  Brute b;
  b.gamma = MatrixR::Zero(T, k);
  std::vector<double> lps;
  std::vector<VectorI> paths;
  VectorI p = VectorI::Zero(T);
  while (true) {
    double lp = std::log(m.startprob(p(0))) + test::log_gauss(x.row(0), m.means.row(p(0)), m.covariance(p(0)));
    for (Index t = 1; t < T; ++t)
      lp += std::log(m.transmat(p(t - 1), p(t))) + test::log_gauss(x.row(t), m.means.row(p(t)), m.covariance(p(t)));
    lp += std::log(m.topology.end(p(T - 1)));
    lps.push_back(lp);
    paths.push_back(p);
    if (lp > b.best) {
      b.best = lp;
      b.best_path = p;
    }
    Index t = 0;
    while (t < T && ++p(t) == k) p(t++) = 0;
    if (t == T) break;
  }
  Eigen::Map<Vector> v(lps.data(), static_cast<Index>(lps.size()));
  b.loglik = logsumexp(v);
  for (size_t n = 0; n < lps.size(); ++n)
    for (Index t = 0; t < T; ++t) b.gamma(t, paths[n](t)) += std::exp(lps[n] - b.loglik);
  return b;
}

void check_against_brute(const Topology& topo, CovarianceType cov, std::uint64_t seed, Index frames = 5) {
  const auto m = test::random_model(topo, 2, cov, seed);
  const MatrixR x = test::random_data(frames, 2, seed + 100);
  const Brute b = enumerate(m, x);
  Workspace ws;
  PreparedModel pm(m);
  if (topo.n_states() >= 6) BOOST_TEST(pm.banded);
  for (Algorithm a : {Algorithm::Scaled, Algorithm::Log}) {
    const PassResult r = forward_backward(m, pm, ws, x, a);
    BOOST_TEST(r.log_likelihood == b.loglik, tt::tolerance(1e-10));
    BOOST_TEST(forward_log_likelihood(m, pm, ws, x, a) == b.loglik, tt::tolerance(1e-10));
    forward_backward(m, pm, ws, x, a);
    for (Index t = 0; t < x.rows(); ++t)
      for (Index i = 0; i < m.n_states(); ++i) BOOST_TEST(ws.gamma(t, i) == b.gamma(t, i), tt::tolerance(1e-9));
  }
  VectorI path;
  const double lp = viterbi(m, pm, ws, x, path);
  BOOST_TEST(lp == b.best, tt::tolerance(1e-10));
  BOOST_TEST((path == b.best_path));
}
}  // namespace

BOOST_AUTO_TEST_CASE(forward_and_viterbi_match_enumeration_ergodic) {
  for (std::uint64_t s = 1; s <= 4; ++s) {
    check_against_brute(Topology::ergodic(3), CovarianceType::Diagonal, s);
    check_against_brute(Topology::ergodic(3), CovarianceType::Full, s);
  }
}

BOOST_AUTO_TEST_CASE(forward_and_viterbi_match_enumeration_left_to_right_with_end_state) {
  for (std::uint64_t s = 1; s <= 4; ++s) {
    check_against_brute(Topology::left_to_right(3, 0, true), CovarianceType::Diagonal, s);
    check_against_brute(Topology::left_to_right(4, 1, true), CovarianceType::Full, s);
    check_against_brute(Topology::left_to_right(3, 0, false), CovarianceType::Full, s);
    // wide enough for the banded kernels (bandwidth 2 or 3 on 6-7 states)
    check_against_brute(Topology::left_to_right(6, 0, true), CovarianceType::Diagonal, s, 6);
    check_against_brute(Topology::left_to_right(7, 1, false), CovarianceType::Full, s);
  }
}

BOOST_AUTO_TEST_CASE(scaled_and_log_domain_agree_on_posteriors_and_transitions) {
  for (auto cov : {CovarianceType::Diagonal, CovarianceType::Full}) {
    for (const auto& topo : {Topology::ergodic(6), Topology::left_to_right(8, 1)}) {
      const auto m = test::random_model(topo, 3, cov, 7);
      const MatrixR x = test::random_data(200, 3, 8);
      Workspace ws;
      PreparedModel pm(m);
      const PassResult a = forward_backward(m, pm, ws, x, Algorithm::Scaled);
      BOOST_TEST(!a.used_log_domain);
      const MatrixR g = ws.gamma.topRows(200);
      const Matrix xi = ws.xi_sum;
      const PassResult b = forward_backward(m, pm, ws, x, Algorithm::Log);
      BOOST_TEST(a.log_likelihood == b.log_likelihood, tt::tolerance(1e-11));
      BOOST_TEST((g - ws.gamma.topRows(200)).cwiseAbs().maxCoeff() < 1e-9);
      BOOST_TEST((xi - ws.xi_sum).cwiseAbs().maxCoeff() < 1e-8);
      // posteriors are distributions; transition posteriors count T-1 transitions
      BOOST_TEST((g.rowwise().sum().array() - 1.0).abs().maxCoeff() < 1e-12);
      BOOST_TEST(xi.sum() == 199.0, tt::tolerance(1e-10));
    }
  }
}

BOOST_AUTO_TEST_CASE(no_underflow_on_100000_frames) {
  const auto m = test::random_model(Topology::left_to_right(10), 2, CovarianceType::Diagonal, 3);
  const MatrixR x = test::random_data(100000, 2, 4);
  Workspace ws;
  PreparedModel pm(m);
  const PassResult a = forward_backward(m, pm, ws, x, Algorithm::Scaled);
  BOOST_TEST(std::isfinite(a.log_likelihood));
  BOOST_TEST(ws.gamma.topRows(x.rows()).allFinite());
  const double b = forward_log_likelihood(m, pm, ws, x, Algorithm::Log);
  BOOST_TEST(a.log_likelihood == b, tt::tolerance(1e-9));
}

BOOST_AUTO_TEST_CASE(scaled_pass_falls_back_to_log_domain_when_scaling_underflows) {
  // a left-to-right model whose first state is hopelessly far from the data: scaled alphas underflow
  auto m = test::random_model(Topology::left_to_right(3), 1, CovarianceType::Diagonal, 1);
  m.means << 0.0, 1000.0, 2000.0;
  m.variances.setConstant(1.0);
  MatrixR x(6, 1);
  x << 0.0, 2000.0, 2000.0, 2000.0, 2000.0, 2000.0;  // state 1 must be visited although it explains nothing
  Workspace ws;
  PreparedModel pm(m);
  const PassResult a = forward_backward(m, pm, ws, x, Algorithm::Scaled);
  const PassResult b = forward_backward(m, pm, ws, x, Algorithm::Log);
  BOOST_TEST(a.used_log_domain);
  BOOST_TEST(std::isfinite(a.log_likelihood));
  BOOST_TEST(a.log_likelihood == b.log_likelihood, tt::tolerance(1e-12));
}

BOOST_AUTO_TEST_CASE(bad_sequences_are_rejected_with_the_argument_named) {
  const auto m = test::random_model(Topology::left_to_right(5), 2, CovarianceType::Diagonal, 1);
  MatrixR x = test::random_data(10, 2, 2);
  BOOST_CHECK_NO_THROW(check_sequence(m, x, "X"));
  MatrixR short_x = test::random_data(4, 2, 2);
  BOOST_CHECK_EXCEPTION(check_sequence(m, short_x, "X"), InvalidArgument, [](const InvalidArgument& e) {
    return e.argument() == "X" && std::string(e.what()).find("shorter") != std::string::npos;
  });
  MatrixR wrong = test::random_data(10, 3, 2);
  BOOST_CHECK_THROW(check_sequence(m, wrong, "X"), InvalidArgument);
  x(3, 1) = std::nan("");
  BOOST_CHECK_EXCEPTION(check_sequence(m, x, "X"), InvalidArgument, [](const InvalidArgument& e) {
    return std::string(e.what()).find("finite") != std::string::npos;
  });
  Workspace unprepared;
  const PreparedModel unprepared_pm;  // never prepared: stale for every model
  MatrixR ok = test::random_data(10, 2, 2);
  BOOST_CHECK_THROW(forward_log_likelihood(m, unprepared_pm, unprepared, ok), InvalidArgument);
}

BOOST_AUTO_TEST_CASE(banded_pass_matches_the_log_domain_on_sequences_the_model_explains_badly) {
  // left-to-right models scoring data far from their means, where exact zeros from underflow drop paths
  // that matter later: the windowed scaled pass must notice and agree with the log domain (by falling back),
  // and posteriors are zero outside each frame's window
  for (auto cov : {CovarianceType::Diagonal, CovarianceType::Full}) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const auto m = test::random_model(Topology::left_to_right(12, seed == 3 ? 1 : 0), 3, cov, seed);
      const MatrixR x = test::random_data(150, 3, seed + 50, 20.0);
      Workspace ws;
      PreparedModel pm(m);
      BOOST_TEST(pm.banded);
      const PassResult a = forward_backward(m, pm, ws, x, Algorithm::Scaled);
      const MatrixR g = ws.gamma.topRows(150);
      const Matrix xi = ws.xi_sum;
      for (Index t = 0; t < 150; ++t)
        for (Index j = 0; j < m.n_states(); ++j)
          if (j < ws.win_lo(t) || j >= ws.win_hi(t)) BOOST_TEST(g(t, j) == 0.0);
      const double scored = forward_log_likelihood(m, pm, ws, x, Algorithm::Scaled);
      const PassResult b = forward_backward(m, pm, ws, x, Algorithm::Log);
      BOOST_TEST(a.log_likelihood == b.log_likelihood, tt::tolerance(1e-10));
      BOOST_TEST(scored == b.log_likelihood, tt::tolerance(1e-10));
      BOOST_TEST((g - ws.gamma.topRows(150)).cwiseAbs().maxCoeff() < 1e-8);
      BOOST_TEST((xi - ws.xi_sum).cwiseAbs().maxCoeff() < 1e-6);
    }
  }
}

BOOST_AUTO_TEST_CASE(emission_kernels_match_the_direct_density) {
  // the AVX2 and the baseline kernels, for dimensions with compile-time kernels (<= 8), the generic one
  // (9), one beyond the AVX2 full-covariance kernel's reach (17) and one beyond the generic kernel's stack buffer
  // (70: the differences x - mu recomputed where used)
  for (Index d : {1, 2, 3, 5, 6, 8, 9, 17, 70}) {
    for (auto cov : {CovarianceType::Diagonal, CovarianceType::Full}) {
      const auto m = test::random_model(Topology::left_to_right(5), d, cov, static_cast<std::uint64_t>(d));
      const MatrixR x = test::random_data(7, d, static_cast<std::uint64_t>(d) + 9);
      for (Kernels kr : {Kernels::Scalar, Kernels::Auto}) {
        EmissionCache cache;
        cache.prepare(m);
        MatrixR lb;
        log_emissions(m, cache, x, lb, kr);
        for (Index t = 0; t < x.rows(); ++t)
          for (Index k = 0; k < m.n_states(); ++k)
            BOOST_TEST(lb(t, k) == test::log_gauss(x.row(t), m.means.row(k), m.covariance(k)), tt::tolerance(1e-10));
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(banded_log_domain_forward_matches_the_dense_log_domain_pass) {
  // forward_log_likelihood on a banded topology runs the banded log-domain forward (AVX2 or baseline): it must
  // agree with the dense (edge-list) log-domain pass of forward_backward, also on sequences so far from the
  // model that the alphas of one frame span thousands of nats (where a scaled pass underflows), for bands of
  // width 2, 3 and 4 (the kernel's compile-time widths and its generic one) and a free start and end
  for (auto cov : {CovarianceType::Diagonal, CovarianceType::Full}) {
    for (Index skip : {0, 1, 2}) {
      for (double scale : {3.0, 20.0}) {
        const auto topo = Topology::left_to_right(13, skip, skip != 1);
        auto m = test::random_model(topo, 3, cov, 10 + static_cast<std::uint64_t>(skip));
        if (skip == 1) m.startprob.setConstant(1.0 / 13);  // any start state
        const MatrixR x = test::random_data(120, 3, 60 + static_cast<std::uint64_t>(skip), scale);
        Workspace ws;
        PreparedModel pm(m);
        BOOST_TEST(pm.banded);
        const double dense = forward_backward(m, pm, ws, x, Algorithm::Log).log_likelihood;
        BOOST_TEST(std::isfinite(dense));
        // the far sequences are ones where the scaled forward-backward underflows (and falls back)
        if (scale > 10.0) BOOST_TEST(forward_backward(m, pm, ws, x, Algorithm::Scaled).used_log_domain);
        for (Kernels kr : {Kernels::Auto, Kernels::Scalar}) {
          for (Algorithm a : {Algorithm::Scaled, Algorithm::Log})
            BOOST_TEST(forward_log_likelihood(m, pm, ws, x, a, kr) == dense, tt::tolerance(1e-12));
        }
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(banded_log_domain_forward_gives_minus_infinity_when_no_path_emits_the_sequence) {
  // 11 frames cannot reach the last of 12 left-to-right states: -inf, not NaN, from both kernels
  const auto m = test::random_model(Topology::left_to_right(12, 0, true), 2, CovarianceType::Diagonal, 4);
  const MatrixR x = test::random_data(12, 2, 5);
  Workspace ws;
  PreparedModel pm(m);
  for (Kernels kr : {Kernels::Auto, Kernels::Scalar}) {
    BOOST_TEST(std::isfinite(forward_log_likelihood(m, pm, ws, x, Algorithm::Scaled, kr)));
    BOOST_TEST(forward_log_likelihood(m, pm, ws, x.topRows(11), Algorithm::Scaled, kr) == kNegInf);
  }
}

BOOST_AUTO_TEST_CASE(vectorised_banded_pass_matches_the_scalar_windowed_pass) {
  // forward_backward on a banded topology runs the AVX2 pass over whole rows of states (registers for
  // left-to-right bands of width <= 4, a generic loop otherwise) or, without AVX2, the scalar windowed pass:
  // the same log-likelihood, posteriors, transition posteriors and windows, for skips 0-3 and a tridiagonal
  // mask (backward moves: the generic loop), diag and full
  Matrix tri = Matrix::Zero(14, 14);
  for (Index i = 0; i < 14; ++i)
    for (Index j = std::max<Index>(0, i - 1); j <= std::min<Index>(13, i + 1); ++j) tri(i, j) = 1.0;
  std::vector<Topology> topos;
  for (Index skip : {0, 1, 2, 3}) topos.push_back(Topology::left_to_right(14, skip, skip % 2 == 0));
  topos.push_back(Topology::from_mask(tri));
  for (auto cov : {CovarianceType::Diagonal, CovarianceType::Full}) {
    for (size_t n = 0; n < topos.size(); ++n) {
      const auto m = test::random_model(topos[n], 3, cov, 30 + n);
      const MatrixR x = test::random_data(90, 3, 40 + n);
      Workspace ws;
      PreparedModel pm(m);
      BOOST_TEST(pm.banded);
      const PassResult a = forward_backward(m, pm, ws, x, Algorithm::Scaled, Kernels::Scalar);
      const MatrixR g = ws.gamma.topRows(90);
      const Matrix xi = ws.xi_sum;
      const VectorI lo = ws.win_lo.head(90), hi = ws.win_hi.head(90);
      const PassResult b = forward_backward(m, pm, ws, x);
      BOOST_TEST(!a.used_log_domain);
      BOOST_TEST(!b.used_log_domain);
      BOOST_TEST(a.log_likelihood == b.log_likelihood, tt::tolerance(1e-12));
      BOOST_TEST((g - ws.gamma.topRows(90)).cwiseAbs().maxCoeff() < 1e-12);
      BOOST_TEST((xi - ws.xi_sum).cwiseAbs().maxCoeff() < 1e-10);
      BOOST_TEST((lo == ws.win_lo.head(90)));
      BOOST_TEST((hi == ws.win_hi.head(90)));
      const PassResult c = forward_backward(m, pm, ws, x, Algorithm::Log);
      BOOST_TEST(b.log_likelihood == c.log_likelihood, tt::tolerance(1e-11));
    }
  }
}

BOOST_AUTO_TEST_CASE(vectorised_viterbi_matches_the_scalar_viterbi) {
  // left-to-right without skips runs the AVX2 recursion over states: the same best path and log-probability as
  // the scalar banded loop, on data near and far from the model, with and without a required end state
  for (auto cov : {CovarianceType::Diagonal, CovarianceType::Full}) {
    for (double scale : {3.0, 20.0}) {
      for (bool end : {true, false}) {
        const auto m = test::random_model(Topology::left_to_right(18, 0, end), 3, cov, 70);
        const MatrixR x = test::random_data(80, 3, 71, scale);
        Workspace ws;
        PreparedModel pm(m);
        VectorI p_scalar, p_simd;
        const double a = viterbi(m, pm, ws, x, p_scalar, Kernels::Scalar);
        const double b = viterbi(m, pm, ws, x, p_simd);
        BOOST_TEST(std::isfinite(a));
        BOOST_TEST(a == b, tt::tolerance(1e-12));
        BOOST_TEST((p_scalar == p_simd));
      }
    }
  }
}
