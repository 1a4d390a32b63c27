#define BOOST_TEST_MODULE hmm_baum_welch
#include <boost/test/unit_test.hpp>

#include <cmath>

#include <Eigen/Eigenvalues>

#include "fixtures.hpp"
#include "hmmotion/core/error.hpp"
#include "hmmotion/hmm/baum_welch.hpp"
#include "hmmotion/hmm/durations.hpp"
#include "hmmotion/hmm/init.hpp"
#include "hmmotion/hmm/sampling.hpp"

using namespace hmmotion;
using namespace hmmotion::hmm;
namespace tt = boost::test_tools;

namespace {
std::vector<MatrixR> sample_sequences(const GaussianHMM& truth, int n, Index len, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<MatrixR> out;
  for (int i = 0; i < n; ++i) {
    VectorI s;
    MatrixR x;
    sample(truth, len + static_cast<Index>(rng.uniform() * 20), rng, s, x);
    out.push_back(x);
  }
  return out;
}
SeqList views(const std::vector<MatrixR>& xs) {
  SeqList v;
  for (const auto& x : xs) v.push_back(as_seq(x));
  return v;
}
}  // namespace

BOOST_AUTO_TEST_CASE(log_likelihood_never_decreases_diag_and_full_with_weights) {
  for (auto cov : {CovarianceType::Diagonal, CovarianceType::Full}) {
    const auto truth = test::random_model(Topology::ergodic(4), 3, cov, 11);
    const auto data = sample_sequences(truth, 6, 80, 12);
    const SeqList seqs = views(data);
    const std::vector<double> weights = {1.0, 0.5, 2.0, 0.25, 1.0, 3.0};
    auto m = GaussianHMM::make(Topology::ergodic(4), 3, cov);
    m.var_floor = 1e-3 * global_variance(seqs, weights);
    init_random(m, seqs, weights, 5);
    TrainWorkspace ws;
    TrainSettings st;
    st.n_iter = 60;
    st.tol = 0.0;
    const TrainResult r = baum_welch(m, seqs, weights, st, ws);
    BOOST_TEST(r.history.size() >= 10u);
    for (size_t i = 1; i < r.history.size(); ++i)
      BOOST_TEST(r.history[i] >= r.history[i - 1] - 1e-9 * std::abs(r.history[i - 1]));
    BOOST_TEST(r.history.back() > r.history.front() + 1.0);
    BOOST_CHECK_NO_THROW(m.validate());
  }
}

BOOST_AUTO_TEST_CASE(a_weight_of_two_equals_the_sequence_twice) {
  const auto truth = test::random_model(Topology::left_to_right(4), 2, CovarianceType::Full, 3);
  const auto data = sample_sequences(truth, 3, 40, 4);
  SeqList weighted = views(data);
  SeqList doubled = views(data);
  doubled.push_back(as_seq(data[1]));
  auto a = GaussianHMM::make(Topology::left_to_right(4), 2, CovarianceType::Full);
  a.var_floor = Vector::Constant(2, 1e-4);
  TrainWorkspace ws;
  init_segmental(a, doubled, {}, 10, ws);
  auto b = a;
  TrainSettings st;
  st.n_iter = 8;
  st.tol = 0.0;
  const auto ra = baum_welch(a, weighted, {1.0, 2.0, 1.0}, st, ws);
  const auto rb = baum_welch(b, doubled, {}, st, ws);
  for (size_t i = 0; i < ra.history.size(); ++i) BOOST_TEST(ra.history[i] == rb.history[i], tt::tolerance(1e-10));
  BOOST_TEST((a.means - b.means).cwiseAbs().maxCoeff() < 1e-9);
  BOOST_TEST((a.transmat - b.transmat).cwiseAbs().maxCoeff() < 1e-10);
}

BOOST_AUTO_TEST_CASE(zero_transitions_stay_zero_and_unreached_states_keep_valid_rows) {
  // a mask where state 3 can only be reached from nowhere: no data reaches it
  Matrix mask = Matrix::Zero(4, 4);
  mask << 1, 1, 0, 0,  //
      0, 1, 1, 0,      //
      0, 0, 1, 0,      //
      0, 0, 1, 1;
  Vector start = Vector::Zero(4);
  start(0) = 1;
  const Topology topo = Topology::from_mask(mask, start);
  const auto truth = test::random_model(Topology::left_to_right(3), 2, CovarianceType::Diagonal, 9);
  const auto data = sample_sequences(truth, 5, 60, 10);
  const SeqList seqs = views(data);
  auto m = GaussianHMM::make(topo, 2, CovarianceType::Diagonal);
  m.var_floor = 1e-3 * global_variance(seqs, {});
  TrainWorkspace ws;
  init_random(m, seqs, {}, 1);
  const Matrix before = m.transmat;
  TrainSettings st;
  st.n_iter = 30;
  baum_welch(m, seqs, {}, st, ws);
  for (Index i = 0; i < 4; ++i) {
    BOOST_TEST(m.transmat.row(i).sum() == 1.0, tt::tolerance(1e-12));
    for (Index j = 0; j < 4; ++j)
      if (mask(i, j) == 0) BOOST_TEST(m.transmat(i, j) == 0.0);
  }
  BOOST_TEST(m.transmat.allFinite());
  BOOST_TEST(m.means.allFinite());
  BOOST_TEST(m.variances.allFinite());
  BOOST_TEST((m.transmat.row(3) - before.row(3)).norm() == 0.0);  // untouched
}

BOOST_AUTO_TEST_CASE(segmental_init_is_deterministic_and_recovers_a_left_to_right_model) {
  // demonstrations that pass through four levels with uneven, varying durations: uniform segmentation is
  // wrong at the start, Viterbi re-segmentation must move the boundaries to the right places
  Rng rng(21);
  const double level[4] = {0.0, 10.0, 20.0, 30.0};
  std::vector<MatrixR> data;
  for (int n = 0; n < 8; ++n) {
    const Index dur[4] = {6 + static_cast<Index>(rng.uniform() * 6), 20 + static_cast<Index>(rng.uniform() * 10),
                          8 + static_cast<Index>(rng.uniform() * 4), 14 + static_cast<Index>(rng.uniform() * 8)};
    MatrixR x(dur[0] + dur[1] + dur[2] + dur[3], 1);
    Index t = 0;
    for (int s = 0; s < 4; ++s)
      for (Index i = 0; i < dur[s]; ++i) x(t++, 0) = level[s] + rng.normal();
    data.push_back(x);
  }
  const SeqList seqs = views(data);
  auto a = GaussianHMM::make(Topology::left_to_right(4), 1, CovarianceType::Diagonal);
  a.var_floor = Vector::Constant(1, 1e-3);
  auto b = a;
  TrainWorkspace ws;
  const InitResult ra = init_segmental(a, seqs, {}, 30, ws);
  init_segmental(b, seqs, {}, 30, ws);
  BOOST_TEST(ra.converged);
  BOOST_TEST(ra.n_iter >= 2);  // the uniform segmentation had to change
  BOOST_TEST((a.means - b.means).norm() == 0.0);
  for (Index i = 0; i < 4; ++i) BOOST_TEST(std::abs(a.means(i, 0) - level[i]) < 0.5);
  BOOST_TEST(a.variances(1, 0) == 1.0, tt::tolerance(0.3));
  const Vector d = viterbi_durations(a, seqs, {}, ws.fb);
  BOOST_TEST(d(0) == 8.5, tt::tolerance(0.25));   // uniform on 6..11
  BOOST_TEST(d(1) == 24.5, tt::tolerance(0.2));   // uniform on 20..29
  const Vector e = a.expected_durations();
  BOOST_TEST(e(0) == 1.0 / (1.0 - a.transmat(0, 0)), tt::tolerance(1e-12));
  BOOST_TEST(e(3) == 1e300);
}

BOOST_AUTO_TEST_CASE(full_covariance_floor_keeps_every_covariance_positive_definite) {
  // perfectly collinear data: the ML covariance is singular, the floor must repair it
  std::vector<MatrixR> data;
  for (int n = 0; n < 4; ++n) {
    MatrixR x(50, 2);
    for (Index t = 0; t < 50; ++t) x(t, 0) = x(t, 1) = 0.1 * static_cast<double>(t) + n;
    data.push_back(x);
  }
  const SeqList seqs = views(data);
  auto m = GaussianHMM::make(Topology::left_to_right(5), 2, CovarianceType::Full);
  m.var_floor = 1e-3 * global_variance(seqs, {});
  TrainWorkspace ws;
  init_segmental(m, seqs, {}, 10, ws);
  TrainSettings st;
  st.n_iter = 20;
  const auto r = baum_welch(m, seqs, {}, st, ws);
  for (const auto& c : m.covariances) {
    Eigen::SelfAdjointEigenSolver<Matrix> es(c);
    BOOST_TEST(es.eigenvalues().minCoeff() >= m.var_floor.minCoeff() * (1 - 1e-9));
  }
  for (double h : r.history) BOOST_TEST(std::isfinite(h));
}

BOOST_AUTO_TEST_CASE(floor_covariance_is_the_constrained_maximiser) {
  Matrix c(2, 2);
  c << 1.0, 0.999, 0.999, 1.0;
  Vector f = Vector::Constant(2, 0.1);
  Matrix g = c;
  floor_covariance(g, f);
  Eigen::SelfAdjointEigenSolver<Matrix> es(g);
  BOOST_TEST(es.eigenvalues().minCoeff() == 0.1, tt::tolerance(1e-9));
  BOOST_TEST(es.eigenvalues().maxCoeff() == 1.999, tt::tolerance(1e-9));  // large directions untouched
  Matrix ok = Matrix::Identity(2, 2);
  floor_covariance(ok, f);
  BOOST_TEST((ok - Matrix::Identity(2, 2)).norm() == 0.0);
}

BOOST_AUTO_TEST_CASE(bad_training_input_throws_naming_the_argument) {
  auto m = GaussianHMM::make(Topology::left_to_right(3), 2, CovarianceType::Diagonal);
  TrainWorkspace ws;
  TrainSettings st;
  SeqList empty;
  BOOST_CHECK_EXCEPTION(baum_welch(m, empty, {}, st, ws), InvalidArgument,
                        [](const InvalidArgument& e) { return e.argument() == "sequences"; });
  MatrixR x = test::random_data(10, 2, 1);
  SeqList one = {as_seq(x)};
  BOOST_CHECK_EXCEPTION(baum_welch(m, one, {-1.0}, st, ws), InvalidArgument,
                        [](const InvalidArgument& e) { return e.argument() == "weights"; });
  BOOST_CHECK_EXCEPTION(baum_welch(m, one, {1.0, 2.0}, st, ws), InvalidArgument,
                        [](const InvalidArgument& e) { return e.argument() == "weights"; });
  st.n_iter = -1;
  BOOST_CHECK_EXCEPTION(baum_welch(m, one, {}, st, ws), InvalidArgument,
                        [](const InvalidArgument& e) { return e.argument() == "n_iter"; });
  BOOST_CHECK_THROW(Topology::left_to_right(0), InvalidArgument);
  BOOST_CHECK_THROW(covariance_type_from_string("spherical"), InvalidArgument);
}

BOOST_AUTO_TEST_CASE(sampling_is_seeded_and_follows_the_model) {
  auto m = test::random_model(Topology::left_to_right(3), 2, CovarianceType::Full, 5);
  Rng a(3), b(3);
  VectorI sa, sb;
  MatrixR xa, xb;
  sample(m, 500, a, sa, xa);
  sample(m, 500, b, sb, xb);
  BOOST_TEST((sa == sb));
  BOOST_TEST((xa - xb).norm() == 0.0);
  BOOST_TEST(sa(0) == 0);
  for (Index t = 1; t < 500; ++t) BOOST_TEST(m.transmat(sa(t - 1), sa(t)) > 0.0);
}

BOOST_AUTO_TEST_CASE(marginal_model_scores_the_chosen_dimensions) {
  const auto m = test::random_model(Topology::ergodic(3), 3, CovarianceType::Full, 2);
  const auto mm = m.marginal({2, 0});
  BOOST_TEST(mm.n_dims() == 2);
  BOOST_TEST(mm.means(1, 0) == m.means(1, 2));
  BOOST_TEST(mm.covariances[1](0, 1) == m.covariances[1](2, 0));
  BOOST_CHECK_THROW(m.marginal({0, 0}), InvalidArgument);
  BOOST_CHECK_THROW(m.marginal({3}), InvalidArgument);
}
