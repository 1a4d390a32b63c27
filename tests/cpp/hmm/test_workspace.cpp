// Repeated scoring and training reuse the workspace: no heap allocation per call after the first. A stale
// PreparedModel throws; one Workspace serves different models.
#define BOOST_TEST_MODULE hmm_workspace
#include <boost/test/unit_test.hpp>

#include <atomic>
#include <cstdlib>
#include <new>

#include "fixtures.hpp"
#include "hmmotion/hmm/batch.hpp"
#include "hmmotion/hmm/baum_welch.hpp"
#include "hmmotion/hmm/forward_backward.hpp"
#include "hmmotion/hmm/reference.hpp"
#include "hmmotion/hmm/viterbi.hpp"

// (GCC 12 flags free() of memory from the replaced operator new below as mismatched, although both sides are
// malloc/free: a false positive of replacing the global allocation functions)
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

namespace {
std::atomic<long> g_allocs{0};
}
void* operator new(std::size_t n) {
  ++g_allocs;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace hmmotion;
using namespace hmmotion::hmm;

BOOST_AUTO_TEST_CASE(scoring_decoding_and_e_steps_allocate_nothing_after_the_first_call) {
  for (auto cov : {CovarianceType::Diagonal, CovarianceType::Full}) {
    const auto m = test::random_model(Topology::left_to_right(12, 1), 4, cov, 1);
    std::vector<MatrixR> data = {test::random_data(300, 4, 2), test::random_data(120, 4, 3)};
    SeqList seqs = {as_seq(data[0]), as_seq(data[1])};
    Workspace ws;
    PreparedModel pm(m);
    VectorI path(300);
    forward_backward(m, pm, ws, seqs[0]);
    const long before = g_allocs.load();
    double acc = 0;
    for (int i = 0; i < 20; ++i) {
      acc += forward_log_likelihood(m, pm, ws, seqs[i % 2]);
      acc += forward_backward(m, pm, ws, seqs[i % 2]).log_likelihood;
      path.resize(seqs[0].rows());
      acc += viterbi(m, pm, ws, seqs[0], path);
    }
    BOOST_TEST(g_allocs.load() - before == 0);
    BOOST_TEST(std::isfinite(acc));

    TrainWorkspace tw;
    auto trained = m;
    trained.var_floor = Vector::Constant(4, 1e-2);
    TrainSettings st;
    e_step(trained, tw, seqs, {}, Algorithm::Scaled);
    m_step(trained, tw.stats, st);
    const long before_e = g_allocs.load();
    for (int i = 0; i < 5; ++i) {
      acc += e_step(trained, tw, seqs, {}, Algorithm::Scaled);
      m_step(trained, tw.stats, st);  // EM iterations: E-step and M-step
    }
    BOOST_TEST(g_allocs.load() - before_e == 0);
    BOOST_CHECK_NO_THROW(trained.validate());
  }
}

// A PreparedModel is stamped with its model's version: any use after a change of the model (or with another model)
// throws StaleModel, through every algorithm that takes one.
BOOST_AUTO_TEST_CASE(a_stale_prepared_model_throws) {
  for (auto cov : {CovarianceType::Diagonal, CovarianceType::Full}) {
    auto m = test::random_model(Topology::left_to_right(10, 1), 3, cov, 4);
    const MatrixR x = test::random_data(40, 3, 5);
    const SeqList seqs = {as_seq(x), as_seq(x)};
    Workspace ws;
    PreparedModel pm(m);
    BOOST_TEST(pm.version() == m.version());
    const double before = forward_log_likelihood(m, pm, ws, x);
    auto all_throw = [&](const GaussianHMM& model) {
      VectorI path;
      std::vector<VectorI> paths;
      std::vector<double> ll(2);
      int thrown = 0;
      auto one = [&](auto&& f) {
        try {
          f();
        } catch (const StaleModel& e) {
          thrown += e.argument() == "prepared" ? 1 : 0;
        }
      };
      one([&] { forward_log_likelihood(model, pm, ws, x); });
      one([&] { forward_backward(model, pm, ws, x); });
      one([&] { viterbi(model, pm, ws, x, path); });
      one([&] { forward_log_likelihoods(model, pm, ws, seqs, ll.data()); });
      one([&] { viterbi_paths(model, pm, ws, seqs, paths); });
      one([&] { forward_from_log_b(model, pm, ws, x.rows(), Algorithm::Scaled); });
      one([&] { viterbi_from_log_b(model, pm, ws, x.rows(), path); });
      return thrown;
    };
    BOOST_TEST(all_throw(m) == 0);
    // a field written, then touch(): stale
    m.means(2, 0) += 1.0;
    m.touch();
    BOOST_TEST(all_throw(m) == 7);
    // a StaleModel is an InvalidArgument naming "prepared" (Python: ValueError)
    BOOST_CHECK_THROW(forward_log_likelihood(m, pm, ws, x), InvalidArgument);
    // re-prepared: fresh values (the reference's answer for the changed mean, not the old one)
    pm.prepare(m);
    const double after = forward_log_likelihood(m, pm, ws, x);
    BOOST_TEST(after != before);
    BOOST_TEST(after == reference::log_likelihood(m, x), boost::test_tools::tolerance(1e-9));
    // the library's own mutation paths bump the version: set_covariance, m_step
    m.set_covariance(0, 2.0 * m.covariance(0));
    BOOST_TEST(all_throw(m) == 7);
    pm.prepare(m);
    TrainWorkspace tw;
    e_step(m, tw, seqs, {}, Algorithm::Scaled);
    TrainSettings st;
    m_step(m, tw.stats, st);
    BOOST_TEST(all_throw(m) == 7);
    // another model of the same shape: stale for it too (versions are unique per process)
    pm.prepare(m);
    const auto other = test::random_model(Topology::left_to_right(10, 1), 3, cov, 4);
    BOOST_TEST(all_throw(other) == 7);
    // an unmodified copy has the same parameters and the same version: the PreparedModel serves it
    const GaussianHMM copy = m;
    BOOST_TEST(all_throw(copy) == 0);
    // a default PreparedModel was never prepared
    const PreparedModel none;
    BOOST_CHECK_THROW(forward_log_likelihood(m, none, ws, x), StaleModel);
  }
}

// Workspace holds scratch only: one workspace used in turn for models of different shapes (K, D, covariance type,
// banded / ergodic) gives the reference answers, and the same bits as a fresh workspace per model.
BOOST_AUTO_TEST_CASE(one_workspace_serves_different_models) {
  std::vector<GaussianHMM> models = {
      test::random_model(Topology::left_to_right(12, 1), 3, CovarianceType::Diagonal, 1),
      test::random_model(Topology::ergodic(5), 2, CovarianceType::Full, 2),
      test::random_model(Topology::left_to_right(20, 0), 4, CovarianceType::Full, 3),
      test::random_model(Topology::left_to_right(8, 2, false), 3, CovarianceType::Diagonal, 4),
      test::random_model(Topology::ergodic(70), 2, CovarianceType::Diagonal, 5),
  };
  Workspace shared;
  for (int round = 0; round < 2; ++round) {
    for (size_t i = 0; i < models.size(); ++i) {
      const GaussianHMM& m = models[i];
      const PreparedModel pm(m);
      const Index T = 30 + 45 * static_cast<Index>((i + static_cast<size_t>(round)) % 3);
      const MatrixR x = test::random_data(T, m.n_dims(), 100 + i, 1.5);
      const std::vector<MatrixR> parts = {x, x.topRows(T - 7), x.bottomRows(T - 3), x, x.topRows(T - 1)};
      const SeqList seqs = test::views(parts);
      Workspace fresh;
      BOOST_TEST_CONTEXT("model " << i << " round " << round) {
        for (Kernels kr : {Kernels::Auto, Kernels::Scalar}) {
          const double ll = forward_log_likelihood(m, pm, shared, x, Algorithm::Scaled, kr);
          BOOST_TEST(ll == reference::log_likelihood(m, x), boost::test_tools::tolerance(1e-9));
          BOOST_TEST(ll == forward_log_likelihood(m, pm, fresh, x, Algorithm::Scaled, kr));
          const PassResult r = forward_backward(m, pm, shared, x, Algorithm::Scaled, kr);
          const reference::Posteriors ref = reference::forward_backward(m, x);
          BOOST_TEST(r.log_likelihood == ref.log_likelihood, boost::test_tools::tolerance(1e-9));
          BOOST_TEST((shared.gamma.topRows(T) - ref.gamma).cwiseAbs().maxCoeff() < 1e-8);
          BOOST_TEST((shared.xi_sum - ref.xi_sum).cwiseAbs().maxCoeff() < 1e-6 * std::max(1.0, ref.xi_sum.maxCoeff()));
          forward_backward(m, pm, fresh, x, Algorithm::Scaled, kr);
          BOOST_TEST((shared.gamma.topRows(T) == fresh.gamma.topRows(T)));
          VectorI path, ref_path, fresh_path;
          const double vp = viterbi(m, pm, shared, x, path, kr);
          BOOST_TEST(vp == reference::viterbi(m, x, ref_path), boost::test_tools::tolerance(1e-9));
          BOOST_TEST((path == ref_path));
          BOOST_TEST(vp == viterbi(m, pm, fresh, x, fresh_path, kr));
          std::vector<double> many(seqs.size()), many_fresh(seqs.size());
          forward_log_likelihoods(m, pm, shared, seqs, many.data(), 1, Algorithm::Scaled, kr);
          forward_log_likelihoods(m, pm, fresh, seqs, many_fresh.data(), 1, Algorithm::Scaled, kr);
          BOOST_TEST(many == many_fresh);
          for (size_t n = 0; n < seqs.size(); ++n)
            BOOST_TEST(many[n] == reference::log_likelihood(m, seqs[n]), boost::test_tools::tolerance(1e-9));
          std::vector<VectorI> paths;
          std::vector<double> lp;
          viterbi_paths(m, pm, shared, seqs, paths, &lp, nullptr, kr);
          for (size_t n = 0; n < seqs.size(); ++n) {
            VectorI p;
            BOOST_TEST(lp[n] == reference::viterbi(m, seqs[n], p), boost::test_tools::tolerance(1e-9));
          }
        }
      }
    }
  }
}
