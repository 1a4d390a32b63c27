#define BOOST_TEST_MODULE learning_association
#include <boost/test/unit_test.hpp>

#include <Eigen/LU>
#include <thread>

#include "assoc_fixtures.hpp"
#include "hmmotion/core/error.hpp"
#include "hmmotion/hmm/sampling.hpp"
#include "hmmotion/learning/association.hpp"

using namespace hmmotion;
using namespace hmmotion::learning;

BOOST_AUTO_TEST_CASE(conditioning_matches_dense_inverse) {
  const hmm::GaussianHMM m = test::ltr_full_model(4, 6, 1);
  const std::vector<Index> obs = {4, 1};
  const StateConditionals sc = condition_states(m, obs);
  BOOST_TEST(sc.unobserved == (std::vector<Index>{0, 2, 3, 5}), boost::test_tools::per_element());
  Rng rng(7);
  for (Index k = 0; k < 4; ++k) {
    const Matrix& S = m.covariances[static_cast<size_t>(k)];
    // dense: permute to [u, o], invert the whole precision, conditional = (Lambda_uu)^-1, mean from Lambda_uo
    std::vector<Index> order = sc.unobserved;
    order.insert(order.end(), obs.begin(), obs.end());
    Matrix P(6, 6);
    for (Index a = 0; a < 6; ++a)
      for (Index b = 0; b < 6; ++b) P(a, b) = S(order[a], order[b]);
    const Matrix Lam = P.inverse();
    const Matrix Luu = Lam.topLeftCorner(4, 4), Luo = Lam.topRightCorner(4, 2);
    const Matrix cov_dense = Luu.inverse();
    BOOST_TEST((sc.cov[static_cast<size_t>(k)] - cov_dense).cwiseAbs().maxCoeff() < 1e-10);
    Vector xo(2);
    xo << rng.normal(), rng.normal();
    Vector mu_o(2), mu_u(4);
    for (Index a = 0; a < 2; ++a) mu_o(a) = m.means(k, obs[a]);
    for (Index a = 0; a < 4; ++a) mu_u(a) = m.means(k, sc.unobserved[a]);
    const Vector mean_dense = mu_u - cov_dense * Luo * (xo - mu_o);
    Vector got(4);
    sc.conditional_mean(k, xo, got);
    BOOST_TEST((got - mean_dense).cwiseAbs().maxCoeff() < 1e-10);
  }
}

BOOST_AUTO_TEST_CASE(all_dims_observed_returns_the_observation) {
  const trajectory::DeltaWindows w = trajectory::DeltaWindows::standard(0.01, 2);
  const hmm::GaussianHMM m = test::ltr_full_model(3, 4, 2);  // 2 static dims x 2 windows
  Rng rng(3);
  MatrixR x(20, 2);
  for (Index t = 0; t < 20; ++t) x.row(t) << 0.1 * t + 0.01 * rng.normal(), 0.05 * t;
  for (StateEstimate s : {StateEstimate::Viterbi, StateEstimate::Posterior}) {
    AssociationSettings st;
    st.states = s;
    const AssociationResult r = associate(m, w, {0, 1}, x, st);
    BOOST_TEST((r.trajectory - x).cwiseAbs().maxCoeff() == 0.0);
    BOOST_TEST(r.unobserved_dims.empty());
  }
  // reordered observation: the columns land on their dimensions
  const AssociationResult r = associate(m, w, {1, 0}, x);
  BOOST_TEST((r.trajectory.col(1) - x.col(0)).cwiseAbs().maxCoeff() == 0.0);
}

BOOST_AUTO_TEST_CASE(association_recovers_a_correlated_dimension) {
  // static model (J = 1): u = 2 o + small noise in every state, so the association is u ~ 2 o
  const trajectory::DeltaWindows w = trajectory::DeltaWindows::standard(1.0, 1);
  hmm::GaussianHMM m = hmm::GaussianHMM::make(hmm::Topology::left_to_right(3), 2, hmm::CovarianceType::Full);
  for (Index k = 0; k < 3; ++k) {
    m.transmat.row(k).setZero();
    m.transmat(k, k) = k == 2 ? 1.0 : 0.7;
    if (k < 2) m.transmat(k, k + 1) = 0.3;
    m.means.row(k) << static_cast<double>(k), 2.0 * k;
    Matrix C(2, 2);
    C << 0.1, 0.2, 0.2, 0.4 + 1e-4;
    m.covariances[static_cast<size_t>(k)] = C;
  }
  m.validate();
  MatrixR x(12, 1);
  for (Index t = 0; t < 12; ++t) x(t, 0) = 0.2 * t;
  for (StateEstimate s : {StateEstimate::Viterbi, StateEstimate::Posterior}) {
    AssociationSettings st;
    st.states = s;
    const AssociationResult r = associate(m, w, {0}, x, st);
    BOOST_TEST((r.trajectory.col(1) - 2.0 * x.col(0)).cwiseAbs().maxCoeff() < 1e-6);
    BOOST_TEST((r.conditional_vars.array() < 1e-3).all());
  }
}

BOOST_AUTO_TEST_CASE(mlpg_smoothing_and_chain) {
  const trajectory::DeltaWindows w = trajectory::DeltaWindows::standard(0.01, 3);
  const hmm::GaussianHMM te = test::ltr_full_model(4, 9, 4);     // 3 static (object 0, effector 1..2) x 3
  const hmm::GaussianHMM body = test::ltr_full_model(4, 12, 5);  // 4 static (effector 0..1, joints 2..3) x 3
  MatrixR x(30, 1);
  for (Index t = 0; t < 30; ++t) x(t, 0) = 0.1 * t;
  const ChainResult c = associate_chain(te, w, {0}, {1, 2}, body, w, {0, 1}, x);
  BOOST_TEST(c.effector.trajectory.rows() == 30);
  BOOST_TEST(c.body.trajectory.cols() == 4);
  BOOST_TEST((c.body.trajectory.col(0) - c.effector.trajectory.col(1)).cwiseAbs().maxCoeff() == 0.0);
  BOOST_TEST(c.body.trajectory.allFinite());
  // smoothed vs frame by frame: the same frames on average, a smoother path (smaller second differences)
  AssociationSettings raw;
  raw.smooth = false;
  const AssociationResult a = associate(te, w, {0}, x, raw), b = associate(te, w, {0}, x);
  auto rough = [](const MatrixR& y) {
    double s = 0;
    for (Index t = 1; t + 1 < y.rows(); ++t) s += (y.row(t + 1) - 2 * y.row(t) + y.row(t - 1)).squaredNorm();
    return s;
  };
  BOOST_TEST(rough(b.trajectory) < rough(a.trajectory));
}

BOOST_AUTO_TEST_CASE(bad_input_typed_errors) {
  const trajectory::DeltaWindows w1 = trajectory::DeltaWindows::standard(1.0, 1);
  hmm::GaussianHMM diag = hmm::GaussianHMM::make(hmm::Topology::left_to_right(3), 2, hmm::CovarianceType::Diagonal);
  MatrixR x = MatrixR::Zero(10, 1);
  auto arg_is = [](const char* a) { return [a](const InvalidArgument& e) { return e.argument() == a; }; };
  BOOST_CHECK_EXCEPTION(associate(diag, w1, {0}, x), InvalidArgument, arg_is("model"));
  const hmm::GaussianHMM m = test::ltr_full_model(3, 2, 6);
  BOOST_CHECK_EXCEPTION(associate(m, w1, {5}, x), InvalidArgument, arg_is("observed_static"));
  BOOST_CHECK_EXCEPTION(associate(m, w1, {0, 0}, MatrixR::Zero(10, 2)), InvalidArgument, arg_is("observed_static"));
  BOOST_CHECK_EXCEPTION(associate(m, w1, {0}, MatrixR::Zero(2, 1)), InvalidArgument, arg_is("x_observed"));
  BOOST_CHECK_EXCEPTION(associate(m, w1, {0}, MatrixR::Zero(10, 2)), InvalidArgument, arg_is("x_observed"));
  BOOST_CHECK_EXCEPTION(associate(m, trajectory::DeltaWindows::standard(1.0, 3), {0}, x), InvalidArgument,
                        arg_is("windows"));
  BOOST_CHECK_EXCEPTION(condition_states(m, {}), InvalidArgument, arg_is("observed"));
  BOOST_CHECK_EXCEPTION(associate_chain(m, w1, {0}, {1}, m, w1, {0, 1}, x), InvalidArgument, arg_is("body_effector"));
}

BOOST_AUTO_TEST_CASE(threads_share_a_model) {
  const trajectory::DeltaWindows w = trajectory::DeltaWindows::standard(0.01, 2);
  const hmm::GaussianHMM m = test::ltr_full_model(4, 6, 8);
  MatrixR x(25, 1);
  for (Index t = 0; t < 25; ++t) x(t, 0) = 0.1 * t;
  const AssociationResult ref = associate(m, w, {0}, x);
  std::vector<MatrixR> out(4);
  std::vector<std::thread> th;
  for (int i = 0; i < 4; ++i) th.emplace_back([&, i] { out[i] = associate(m, w, {0}, x).trajectory; });
  for (auto& t : th) t.join();
  for (const auto& o : out) BOOST_TEST((o - ref.trajectory).cwiseAbs().maxCoeff() == 0.0);
}
