// The many-sequence scoring and decoding of batch.hpp (four sequences per AVX2 vector on left-to-right models)
// against the per-sequence passes: Viterbi paths and log-probabilities bit for bit, forward log-likelihoods to
// rounding (the lockstep forward keeps alphas as mantissa and binary exponent instead of logs), on every topology,
// for sequences near and far from the model, and against the scalar (non-AVX2) passes.
#define BOOST_TEST_MODULE hmm_batch
#include <boost/test/unit_test.hpp>

#include <cmath>

#include "../robot/alloc_counter.hpp"
#include "fixtures.hpp"
#include "hmmotion/core/rng.hpp"
#include "hmmotion/hmm/batch.hpp"
#include "hmmotion/hmm/baum_welch.hpp"
#include "hmmotion/hmm/emission.hpp"
#include "hmmotion/hmm/init.hpp"
#include "hmmotion/hmm/viterbi.hpp"

using namespace hmmotion;
using namespace hmmotion::hmm;

namespace {

// n sequences of varied lengths (from the topology's minimum up), some far from the model (scale)
std::vector<MatrixR> make_data(const GaussianHMM& m, int n, std::uint64_t seed) {
  std::vector<MatrixR> data;
  const Index lo = m.topology.min_length();
  for (int i = 0; i < n; ++i) {
    const Index t = lo + (i * 37 + static_cast<int>(seed)) % 61;
    // far from the model (densities of -1e4 nats), and so far (below -7e5 nats) that the lockstep forward falls
    // back to the log domain
    const double scale = i % 3 == 2 ? 40.0 : i % 4 == 3 ? 3000.0 : 3.0;
    data.push_back(test::random_data(t, m.n_dims(), seed * 100 + static_cast<std::uint64_t>(i), scale));
  }
  return data;
}

SeqList views(const std::vector<MatrixR>& data) {
  SeqList s;
  for (const auto& x : data) s.push_back(as_seq(x));
  return s;
}

struct Case {
  Topology topo;
  Index d;
  CovarianceType cov;
};

std::vector<Case> cases() {
  std::vector<Case> out;
  for (auto cov : {CovarianceType::Diagonal, CovarianceType::Full})
    for (Index d : {1, 2, 3, 6, 7}) {
      out.push_back({Topology::left_to_right(18, 0, true), d, cov});  // lockstep
      out.push_back({Topology::left_to_right(5, 0, false), d, cov});  // lockstep, any end state
    }
  // full covariances beyond 16 dimensions: the per-sequence densities interleaved
  out.push_back({Topology::left_to_right(5, 0, true), 17, CovarianceType::Full});
  // per-sequence fallbacks: skips, ergodic, a single state
  out.push_back({Topology::left_to_right(9, 1, true), 3, CovarianceType::Diagonal});
  out.push_back({Topology::ergodic(4), 2, CovarianceType::Full});
  out.push_back({Topology::left_to_right(1, 0, true), 2, CovarianceType::Diagonal});
  return out;
}

}  // namespace

BOOST_AUTO_TEST_CASE(batch_scoring_and_viterbi_equal_the_per_sequence_passes) {
  std::uint64_t seed = 1;
  for (const Case& c : cases()) {
    const auto m = test::random_model(c.topo, c.d, c.cov, seed);
    for (int n : {1, 2, 3, 4, 5, 6, 7, 9}) {
      const auto data = make_data(m, n, ++seed);
      const SeqList s = views(data);
      Workspace ws, ref;
      PreparedModel pm(m);  // smaller than the sequences: the batch calls grow the buffers themselves
      PreparedModel ref_pm(m);
      std::vector<double> ll(2 * static_cast<size_t>(n), 123.0);
      forward_log_likelihoods(m, pm, ws, s, ll.data(), 2);  // every other entry: the stride
      std::vector<VectorI> paths;
      std::vector<double> lp;
      viterbi_paths(m, pm, ws, s, paths, &lp);
      BOOST_REQUIRE_EQUAL(paths.size(), s.size());
      for (int i = 0; i < n; ++i) {
        BOOST_TEST_CONTEXT("K " << m.n_states() << " D " << c.d << " full " << (c.cov == CovarianceType::Full) << " n "
                                << n << " sequence " << i << " T " << s[i].rows()) {
          BOOST_TEST(ll[2 * i] == forward_log_likelihood(m, ref_pm, ref, s[i]), boost::test_tools::tolerance(1e-13));
          BOOST_TEST(ll[2 * i + 1] == 123.0);
          VectorI path;
          const double v = viterbi(m, ref_pm, ref, s[i], path);
          BOOST_TEST(lp[i] == v);
          BOOST_TEST(paths[i] == path);
        }
      }
    }
  }
}

// viterbi_paths with DensityReuse (init_segmental's passes): after a change of some states' parameters, with those
// states marked, the paths and log-probabilities equal a call without reuse bit for bit; with none marked, the
// kept densities are used (the results are those of the old parameters: the reuse really skips the recomputation)
BOOST_AUTO_TEST_CASE(viterbi_density_reuse_recomputes_the_marked_states_only) {
  for (auto cov : {CovarianceType::Diagonal, CovarianceType::Full})
    for (Index d : {2, 6, 7}) {
      auto m = test::random_model(Topology::left_to_right(18, 0, true), d, cov, 5 + static_cast<std::uint64_t>(d));
      const auto data = make_data(m, 7, 21);
      const SeqList s = views(data);
      Workspace ws, ref;
      PreparedModel pm(m);
      DensityReuse reuse;
      std::vector<VectorI> paths, want;
      std::vector<double> lp, want_lp;
      viterbi_paths(m, pm, ws, s, paths, &lp, &reuse);
      PreparedModel ref_pm(m);
      viterbi_paths(m, ref_pm, ref, s, want, &want_lp);
      BOOST_TEST(lp == want_lp);
      auto m2 = m;  // states 3 and 11 move onto the data
      for (Index j : {3, 11}) m2.means.row(j) = data[0].row(data[0].rows() / 2);
      m2.touch();
      PreparedModel pm2(m2);                              // the same workspace ws: scratch only, it serves m2 as well
      viterbi_paths(m2, pm2, ws, s, paths, &lp, &reuse);  // nothing marked: the old densities of 3 and 11
      BOOST_TEST(lp == want_lp);
      reuse.changed[3] = reuse.changed[11] = 1;
      std::vector<VectorI> paths2;
      std::vector<double> lp2;
      viterbi_paths(m2, pm2, ws, s, paths2, &lp2, &reuse);
      PreparedModel ref_pm2(m2);
      viterbi_paths(m2, ref_pm2, ref, s, want, &want_lp);
      BOOST_TEST_CONTEXT("D " << d << " full " << (cov == CovarianceType::Full)) {
        BOOST_TEST(lp2 == want_lp);
        BOOST_TEST(lp2 != lp);  // the move changed the result, so the check above can fail
        for (size_t i = 0; i < s.size(); ++i) BOOST_TEST(paths2[i] == want[i]);
      }
    }
}

// init_segmental keeps the densities of the states whose parameters a pass left unchanged: the same model, bit for
// bit, as the segmental k-means loop written out with viterbi_paths recomputing every density
BOOST_AUTO_TEST_CASE(init_segmental_with_kept_densities_equals_the_plain_loop) {
  for (auto cov : {CovarianceType::Diagonal, CovarianceType::Full}) {
    Rng rng(9);
    std::vector<MatrixR> data;  // 7 noisy copies of one 6-D path through 12 levels, varied timing
    for (int n = 0; n < 7; ++n) {
      const Index T = 80 + 7 * n;
      MatrixR x(T, 6);
      for (Index t = 0; t < T; ++t)
        for (Index p = 0; p < 6; ++p)
          x(t, p) =
              std::sin(0.07 * static_cast<double>(t * (p + 1)) * 100.0 / static_cast<double>(T)) + 0.05 * rng.normal();
      data.push_back(x);
    }
    const SeqList s = views(data);
    auto a = GaussianHMM::make(Topology::left_to_right(12, 0, true), 6, cov);
    a.var_floor = global_variance(s, {}) * 1e-3;
    auto b = a;
    TrainWorkspace ws;
    const InitResult r = init_segmental(a, s, {}, 20, ws);
    BOOST_TEST(r.n_iter >= 3);  // passes after the first re-use densities
    // the plain loop: uniform segmentation, then Viterbi (no reuse) and re-estimation until nothing changes
    std::vector<VectorI> paths(s.size()), next;
    for (size_t n = 0; n < s.size(); ++n) {
      const Index T = s[n].rows();
      paths[n].resize(T);
      for (Index t = 0; t < T; ++t) paths[n](t) = std::min<Index>(11, (t * 12) / T);
    }
    TrainWorkspace wb;
    estimate_from_alignment(b, s, {}, paths, wb);
    int passes = 0;
    for (; passes < 20; ++passes) {
      wb.prepared.prepare(b);
      viterbi_paths(b, wb.prepared, wb.fb, s, next);
      bool changed = false;
      for (size_t n = 0; n < s.size(); ++n) changed = changed || next[n] != paths[n];
      if (!changed) break;
      std::swap(paths, next);
      estimate_from_alignment(b, s, {}, paths, wb);
    }
    BOOST_TEST_CONTEXT("full " << (cov == CovarianceType::Full)) {
      BOOST_TEST(r.n_iter == passes + 1);
      BOOST_TEST((a.means - b.means).norm() == 0.0);
      BOOST_TEST((a.transmat - b.transmat).norm() == 0.0);
      for (Index j = 0; j < 12; ++j)
        if (cov == CovarianceType::Full)
          BOOST_TEST((a.covariances[static_cast<size_t>(j)] - b.covariances[static_cast<size_t>(j)]).norm() == 0.0);
        else
          BOOST_TEST((a.variances.row(j) - b.variances.row(j)).norm() == 0.0);
    }
  }
}

BOOST_AUTO_TEST_CASE(batch_kernels_agree_with_the_scalar_passes) {
  // the lockstep AVX2 kernels (when the CPU has them) against the baseline per-sequence code
  const auto m = test::random_model(Topology::left_to_right(18, 0, true), 6, CovarianceType::Diagonal, 7);
  const auto data = make_data(m, 7, 3);
  const SeqList s = views(data);
  Workspace ws;
  PreparedModel pm(m);
  std::vector<double> fast(7), slow(7);
  std::vector<VectorI> pf, ps;
  std::vector<double> lf, ls;
  forward_log_likelihoods(m, pm, ws, s, fast.data());
  viterbi_paths(m, pm, ws, s, pf, &lf);
  forward_log_likelihoods(m, pm, ws, s, slow.data(), 1, Algorithm::Scaled, Kernels::Scalar);
  viterbi_paths(m, pm, ws, s, ps, &ls, nullptr, Kernels::Scalar);
  for (size_t i = 0; i < s.size(); ++i) {
    BOOST_TEST(fast[i] == slow[i], boost::test_tools::tolerance(1e-12));
    BOOST_TEST(lf[i] == ls[i], boost::test_tools::tolerance(1e-10));
    BOOST_TEST(pf[i] == ps[i]);
  }
}

#ifdef HMMOTION_COUNT_MALLOC  // (not under AddressSanitizer, which owns malloc)
BOOST_AUTO_TEST_CASE(batch_calls_allocate_nothing_after_the_first) {
  for (auto cov : {CovarianceType::Diagonal, CovarianceType::Full}) {
    const auto m = test::random_model(Topology::left_to_right(18, 0, true), 6, cov, 11);
    const auto data = make_data(m, 6, 5);
    const SeqList s = views(data);
    Workspace ws;
    PreparedModel pm(m);
    std::vector<double> ll(6), lp;
    std::vector<VectorI> paths;
    forward_log_likelihoods(m, pm, ws, s, ll.data());
    viterbi_paths(m, pm, ws, s, paths, &lp);
    BOOST_TEST(count_allocations([&] {
                 for (int r = 0; r < 3; ++r) {
                   forward_log_likelihoods(m, pm, ws, s, ll.data());
                   viterbi_paths(m, pm, ws, s, paths, &lp);
                 }
               }) == 0);
  }
}
#endif

BOOST_AUTO_TEST_CASE(hard_alignment_estimate_equals_weighted_means_and_covariances_per_state) {
  // estimate_from_alignment (the HTK initialisation's M-step on a Viterbi alignment) against the textbook
  // two-pass weighted mean and covariance of the frames each state got, and the counted transitions
  for (auto cov : {CovarianceType::Diagonal, CovarianceType::Full})
    for (bool weighted : {false, true}) {
      auto m = test::random_model(Topology::left_to_right(6, 0, true), 3, cov, 21);
      m.var_floor.setZero();  // no floor: the estimate is the plain weighted covariance
      Rng rng(5);
      std::vector<MatrixR> data;
      std::vector<VectorI> paths;
      std::vector<double> w;
      for (int n = 0; n < 5; ++n) {
        const Index T = 30 + 7 * n;
        data.push_back(test::random_data(T, 3, 40 + static_cast<std::uint64_t>(n)));
        // a monotone path through all six states, each state at least twice
        VectorI p(T);
        for (Index t = 0; t < T; ++t) p(t) = std::min<Index>(5, (t * 6) / T);
        paths.push_back(p);
        w.push_back(weighted ? 0.25 + rng.uniform() : 1.0);
      }
      const SeqList s = views(data);
      TrainWorkspace ws;
      estimate_from_alignment(m, s, weighted ? w : std::vector<double>{}, paths, ws);
      const double pseudo = 0.1 * (weighted ? (w[0] + w[1] + w[2] + w[3] + w[4]) / 5.0 : 1.0);
      for (Index k = 0; k < 6; ++k) {
        double occ = 0.0;
        Vector mu = Vector::Zero(3);
        for (int n = 0; n < 5; ++n)
          for (Index t = 0; t < data[n].rows(); ++t)
            if (paths[n](t) == k) {
              occ += w[n];
              mu += w[n] * data[n].row(t).transpose();
            }
        mu /= occ;
        Matrix c = Matrix::Zero(3, 3);
        double stay = 0.0, move = 0.0;
        for (int n = 0; n < 5; ++n)
          for (Index t = 0; t < data[n].rows(); ++t)
            if (paths[n](t) == k) {
              const Vector e = data[n].row(t).transpose() - mu;
              c += w[n] * e * e.transpose();
              if (t + 1 < data[n].rows()) (paths[n](t + 1) == k ? stay : move) += w[n];
            }
        c /= occ;
        BOOST_TEST_CONTEXT("full " << (cov == CovarianceType::Full) << " weighted " << weighted << " state " << k) {
          BOOST_TEST((m.means.row(k).transpose() - mu).norm() < 1e-12);
          const Matrix got = cov == CovarianceType::Full ? m.covariances[static_cast<size_t>(k)]
                                                         : Matrix(m.variances.row(k).transpose().asDiagonal());
          const Matrix want = cov == CovarianceType::Full ? c : Matrix(c.diagonal().asDiagonal());
          BOOST_TEST((got - want).norm() < 1e-11);
          if (k < 5) {
            BOOST_TEST(m.transmat(k, k) == (stay + pseudo) / (stay + move + 2 * pseudo),
                       boost::test_tools::tolerance(1e-13));
            BOOST_TEST(m.transmat(k, k + 1) == (move + pseudo) / (stay + move + 2 * pseudo),
                       boost::test_tools::tolerance(1e-13));
          }
        }
      }
    }
}
