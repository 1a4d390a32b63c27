// Concurrency of the read-only algorithms: one const model and one const PreparedModel shared by 8 threads, each
// with its own workspace,
// gives exactly the serial results (scaled and log forward, forward-backward, Viterbi, the lockstep scoring),
// and independent trainings in parallel threads equal the serial ones (the per-thread lockstep buffers). Run under
// ThreadSanitizer by `HMMOTION_TSAN=1 bash tools/test.sh` (and CI) to catch races the comparisons might miss.
// Also: poll_interrupt() stops a training at an iteration boundary, and only on the thread whose check fired.
#define BOOST_TEST_MODULE hmm_threads
#include <boost/test/unit_test.hpp>

#include <atomic>
#include <thread>
#include <vector>

#include "fixtures.hpp"
#include "hmmotion/core/interrupt.hpp"
#include "hmmotion/hmm/batch.hpp"
#include "hmmotion/hmm/baum_welch.hpp"
#include "hmmotion/hmm/forward_backward.hpp"
#include "hmmotion/hmm/init.hpp"
#include "hmmotion/hmm/viterbi.hpp"

using namespace hmmotion;
using namespace hmmotion::hmm;
using hmmotion::test::random_data;
using hmmotion::test::random_model;

namespace {

constexpr int kThreads = 8;

SeqList views_of(const std::vector<MatrixR>& xs) {
  SeqList v;
  for (const auto& x : xs) v.push_back(as_seq(x));
  return v;
}

struct Answers {
  std::vector<double> scaled, log, fb;
  std::vector<VectorI> paths;
  std::vector<MatrixR> gammas;
  Vector batch;
};

Answers run(const GaussianHMM& m, const PreparedModel& pm, const std::vector<MatrixR>& xs, Workspace& ws) {
  Answers a;
  for (const auto& x : xs) {
    a.scaled.push_back(forward_log_likelihood(m, pm, ws, x, Algorithm::Scaled));
    a.log.push_back(forward_log_likelihood(m, pm, ws, x, Algorithm::Log));
    a.fb.push_back(forward_backward(m, pm, ws, x, Algorithm::Scaled).log_likelihood);
    a.gammas.push_back(ws.gamma.topRows(x.rows()));
    VectorI p;
    viterbi(m, pm, ws, x, p);
    a.paths.push_back(p);
  }
  const SeqList views = views_of(xs);
  a.batch.resize(static_cast<Index>(xs.size()));
  forward_log_likelihoods(m, pm, ws, views, a.batch.data(), 1, Algorithm::Scaled);
  return a;
}

bool same(const Answers& a, const Answers& b) {
  return a.scaled == b.scaled && a.log == b.log && a.fb == b.fb && a.batch == b.batch &&
         std::equal(a.paths.begin(), a.paths.end(), b.paths.begin(),
                    [](const VectorI& x, const VectorI& y) { return x == y; }) &&
         std::equal(a.gammas.begin(), a.gammas.end(), b.gammas.begin(),
                    [](const MatrixR& x, const MatrixR& y) { return x == y; });
}

std::vector<MatrixR> data(Index n, Index d, std::uint64_t seed) {
  std::vector<MatrixR> xs;
  for (Index i = 0; i < n; ++i) xs.push_back(random_data(20 + 37 * i, d, seed + static_cast<std::uint64_t>(i)));
  return xs;
}

// Baum-Welch settings that run exactly n iterations
TrainSettings exactly(int n) {
  TrainSettings st;
  st.n_iter = n;
  st.tol = -std::numeric_limits<double>::infinity();
  return st;
}

}  // namespace

BOOST_AUTO_TEST_CASE(shared_const_model_per_thread_workspaces) {
  for (const auto cov : {CovarianceType::Diagonal, CovarianceType::Full}) {
    for (const bool ergodic : {false, true}) {
      const Topology topo = ergodic ? Topology::ergodic(6) : Topology::left_to_right(8, 1, false);
      const GaussianHMM m = random_model(topo, 3, cov, 11);
      const auto xs = data(9, 3, 5);
      const PreparedModel pm(m);  // one, read by every thread
      Workspace ws0;
      const Answers serial = run(m, pm, xs, ws0);
      std::atomic<int> bad{0};
      std::vector<std::thread> threads;
      for (int t = 0; t < kThreads; ++t)
        threads.emplace_back([&] {
          Workspace ws;
          for (int rep = 0; rep < 3; ++rep)
            if (!same(run(m, pm, xs, ws), serial)) ++bad;
        });
      for (auto& th : threads) th.join();
      BOOST_TEST(bad.load() == 0);
    }
  }
}

BOOST_AUTO_TEST_CASE(independent_trainings_in_parallel_equal_the_serial_ones) {
  const Topology topo = Topology::left_to_right(6);
  const auto xs = data(6, 4, 21);
  const SeqList views = views_of(xs);
  const TrainSettings st = exactly(6);
  auto train = [&](std::uint64_t seed) {
    GaussianHMM m = random_model(topo, 4, CovarianceType::Full, seed);
    TrainWorkspace ws;
    init_segmental(m, views, {}, 5, ws);
    TrainResult r = baum_welch(m, views, {}, st, ws);
    return std::make_pair(r.history, MatrixR(m.means));
  };
  std::vector<std::pair<std::vector<double>, MatrixR>> serial;
  for (int t = 0; t < kThreads; ++t) serial.push_back(train(static_cast<std::uint64_t>(t)));
  std::vector<std::pair<std::vector<double>, MatrixR>> par(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] { par[static_cast<size_t>(t)] = train(static_cast<std::uint64_t>(t)); });
  for (auto& th : threads) th.join();
  for (int t = 0; t < kThreads; ++t) {
    BOOST_TEST(par[static_cast<size_t>(t)].first == serial[static_cast<size_t>(t)].first);
    BOOST_TEST((par[static_cast<size_t>(t)].second == serial[static_cast<size_t>(t)].second));
  }
}

BOOST_AUTO_TEST_CASE(poll_interrupt_stops_training_on_its_own_thread_only) {
  const Topology topo = Topology::left_to_right(5);
  const auto xs = data(4, 2, 3);
  const SeqList views = views_of(xs);
  const TrainSettings st = exactly(50);
  GaussianHMM base = random_model(topo, 2, CovarianceType::Diagonal, 1);
  // a check that fires on its 4th call: the training stops after 3 iterations
  int calls = 0;
  {
    ScopedInterruptCheck check([&] { return ++calls >= 4; });
    GaussianHMM m = base;
    TrainWorkspace ws;
    BOOST_CHECK_THROW(baum_welch(m, views, {}, st, ws), Interrupted);
    BOOST_TEST(calls == 4);
  }
  // no check installed: poll_interrupt is a no-op, and a check on another thread does not reach this one
  GaussianHMM m = base;
  TrainWorkspace ws;
  std::atomic<bool> other_stopped{false};
  std::thread other([&] {
    ScopedInterruptCheck check([] { return true; });
    try {
      poll_interrupt();
    } catch (const Interrupted&) {
      other_stopped = true;
    }
  });
  other.join();
  BOOST_TEST(other_stopped.load());
  BOOST_TEST(baum_welch(m, views, {}, st, ws).n_iter == 50);
}
