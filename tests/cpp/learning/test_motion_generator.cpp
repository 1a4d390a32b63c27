// The motion generator's C++ parts (learning/motion_generator.hpp): branches of well-separated groups of paths,
// one branch for one group and for fewer than 3 demonstrations, monotone average-linkage heights against a
// brute-force recomputation, and the ridged start conditioning against the dense formula (explicit inverse) of
// the header, with typed errors for bad input.
#define BOOST_TEST_MODULE learning_motion_generator
#include <boost/test/unit_test.hpp>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <functional>

#include "assoc_fixtures.hpp"
#include "hmmotion/core/error.hpp"
#include "hmmotion/core/rng.hpp"
#include "hmmotion/learning/motion_generator.hpp"

using namespace hmmotion;
using namespace hmmotion::learning;

namespace {

// n paths of F values: group g of `groups` is offset by 10 g, each path has noise of std 0.1
MatrixR grouped_paths(const std::vector<Index>& group_of, Index F, std::uint64_t seed) {
  Rng rng(seed);
  MatrixR X(static_cast<Index>(group_of.size()), F);
  for (Index i = 0; i < X.rows(); ++i)
    for (Index f = 0; f < F; ++f)
      X(i, f) = std::sin(0.1 * static_cast<double>(f)) + 10.0 * static_cast<double>(group_of[static_cast<size_t>(i)]) +
                0.1 * rng.normal();
  return X;
}

std::string arg_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InvalidArgument& e) {
    return e.argument();
  }
  return "";
}

}  // namespace

BOOST_AUTO_TEST_CASE(separated_groups_become_branches) {
  const std::vector<Index> group_of = {0, 1, 2, 0, 1, 2, 0};
  const MatrixR X = grouped_paths(group_of, 40, 1);
  const BranchResult r = split_branches(X);
  BOOST_TEST(r.branches.size() == 3u);
  BOOST_TEST(r.split == 3);  // 4 merges inside the groups, then the cut before the first merge across them
  for (const auto& b : r.branches) {
    BOOST_TEST(!b.empty());
    for (const Index i : b) BOOST_TEST(group_of[static_cast<size_t>(i)] == group_of[static_cast<size_t>(b[0])]);
  }
  std::vector<Index> all;
  for (const auto& b : r.branches) all.insert(all.end(), b.begin(), b.end());
  std::sort(all.begin(), all.end());
  for (Index i = 0; i < 7; ++i) BOOST_TEST(all[static_cast<size_t>(i)] == i);
  // average linkage is monotone: the heights never decrease
  BOOST_TEST(r.heights.size() == 6);
  for (Index m = 0; m + 1 < r.heights.size(); ++m) BOOST_TEST(r.heights[m] <= r.heights[m + 1] + 1e-12);
  // the first merge joins the closest pair: its height is the smallest pairwise distance
  double closest = 1e300;
  for (Index i = 0; i < 7; ++i)
    for (Index j = i + 1; j < 7; ++j) closest = std::min(closest, (X.row(i) - X.row(j)).norm());
  BOOST_TEST(std::abs(r.heights[0] - closest) < 1e-12);
  // with a gap larger than any jump the motion stays one branch
  BranchSettings wide;
  wide.gap = 1e9;
  BOOST_TEST(split_branches(X, wide).branches.size() == 1u);
}

BOOST_AUTO_TEST_CASE(one_group_and_few_demonstrations_are_one_branch) {
  const MatrixR one = grouped_paths({0, 0, 0, 0, 0, 0}, 40, 2);
  const BranchResult r = split_branches(one);
  BOOST_TEST(r.branches.size() == 1u);
  BOOST_TEST(r.split == -1);
  BOOST_TEST(r.branches[0].size() == 6u);
  const MatrixR two = grouped_paths({0, 5}, 10, 3);
  BOOST_TEST(split_branches(two).branches.size() == 1u);
  BOOST_TEST(split_branches(two).heights.size() == 1);
  BOOST_TEST(arg_of([] { split_branches(MatrixR(0, 3)); }) == "paths");
  MatrixR bad = one;
  bad(1, 1) = std::nan("");
  BOOST_TEST(arg_of([&] { split_branches(bad); }) == "paths");
  BranchSettings s;
  s.gap = 1.0;
  BOOST_TEST(arg_of([&] { split_branches(one, s); }) == "settings.gap");
}

BOOST_AUTO_TEST_CASE(start_conditioning_matches_the_dense_formula) {
  // D = 8: [x, x', x''] of a 2-D motion (6) and the start x(0) (2)
  const hmm::GaussianHMM m = test::ltr_full_model(5, 8, 4);
  Vector s(2);
  s << 0.3, -1.2;
  for (const double ridge : {0.0, 0.5, 4.0}) {
    StartConditioningSettings st;
    st.ridge = ridge;
    const StartConditionedStates c = condition_on_start(m, 2, s, st);
    BOOST_TEST(c.means.rows() == 5);
    BOOST_TEST(c.means.cols() == 6);
    for (Index k = 0; k < 5; ++k) {
      const Matrix& S = m.covariances[static_cast<size_t>(k)];
      const Matrix Sab = S.topRightCorner(6, 2), Saa = S.topLeftCorner(6, 6);
      const Matrix Sbb = S.bottomRightCorner(2, 2) + ridge * Matrix::Identity(2, 2);
      const Matrix G = Sab * Sbb.inverse();
      const Vector mu = m.means.row(k).head(6).transpose() + G * (s - m.means.row(k).tail(2).transpose());
      const Matrix C = Saa - G * Sab.transpose();
      BOOST_TEST((c.means.row(k).transpose() - mu).cwiseAbs().maxCoeff() < 1e-10);
      BOOST_TEST((c.covariances[static_cast<size_t>(k)] - C).cwiseAbs().maxCoeff() < 1e-10);
      // a conditional covariance is symmetric and never larger than the marginal one
      BOOST_TEST((c.covariances[static_cast<size_t>(k)] - c.covariances[static_cast<size_t>(k)].transpose()).norm() ==
                 0.0);
      BOOST_TEST((Saa - c.covariances[static_cast<size_t>(k)]).diagonal().minCoeff() >= -1e-12);
    }
  }
  // at the state's own start mean the conditional mean is the marginal mean, whatever the ridge
  const Vector mb = m.means.row(0).tail(2).transpose();
  const StartConditionedStates c0 = condition_on_start(m, 2, mb);
  BOOST_TEST((c0.means.row(0) - m.means.row(0).head(6)).cwiseAbs().maxCoeff() < 1e-12);
}

BOOST_AUTO_TEST_CASE(start_conditioning_bad_input_names_the_argument) {
  const hmm::GaussianHMM m = test::ltr_full_model(3, 4, 5);
  const Vector s = Vector::Zero(1);
  BOOST_TEST(arg_of([&] { condition_on_start(m, 0, Vector::Zero(0)); }) == "n_start");
  BOOST_TEST(arg_of([&] { condition_on_start(m, 4, Vector::Zero(4)); }) == "n_start");
  BOOST_TEST(arg_of([&] { condition_on_start(m, 1, Vector::Zero(2)); }) == "start");
  Vector nan_s = s;
  nan_s[0] = std::nan("");
  BOOST_TEST(arg_of([&] { condition_on_start(m, 1, nan_s); }) == "start");
  StartConditioningSettings st;
  st.ridge = -1.0;
  BOOST_TEST(arg_of([&] { condition_on_start(m, 1, s, st); }) == "settings.ridge");
  const hmm::GaussianHMM diag =
      hmm::GaussianHMM::make(hmm::Topology::left_to_right(3), 4, hmm::CovarianceType::Diagonal);
  BOOST_TEST(arg_of([&] { condition_on_start(diag, 1, s); }) == "model");
}
