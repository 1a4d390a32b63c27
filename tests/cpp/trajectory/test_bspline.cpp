#define BOOST_TEST_MODULE trajectory_bspline
#include <boost/test/unit_test.hpp>

#include <Eigen/Dense>
#include <cmath>

#include "hmmotion/core/error.hpp"
#include "hmmotion/core/rng.hpp"
#include "hmmotion/trajectory/bspline.hpp"

using namespace hmmotion;
using namespace hmmotion::trajectory;

BOOST_AUTO_TEST_CASE(the_basis_is_the_uniform_cubic_one) {
  const UniformCubicBSpline bs(7);
  for (double t : {0.0, 0.1, 0.25, 0.5, 0.77, 1.0}) {
    const RowVector b = bs.basis(t);
    BOOST_TEST(std::abs(b.sum() - 1.0) < 1e-14);  // partition of unity
    BOOST_TEST(b.minCoeff() >= 0.0);
    BOOST_TEST((b.array() > 0.0).count() <= 4);
  }
  // at a knot the three non-zero values are 1/6, 4/6, 1/6; 4 segments for N = 7, knot t = 0.25 centres B_2 (0-based)
  const RowVector k = bs.basis(0.25);
  BOOST_TEST(std::abs(k(1) - 1.0 / 6) < 1e-15);
  BOOST_TEST(std::abs(k(2) - 4.0 / 6) < 1e-15);
  BOOST_TEST(std::abs(k(3) - 1.0 / 6) < 1e-15);
  BOOST_TEST(std::abs(bs.basis(0.0)(0) - 1.0 / 6) < 1e-15);
  BOOST_TEST(std::abs(bs.basis(1.0)(6) - 1.0 / 6) < 1e-15);
  // the basis is C2: second differences across a knot match from both sides
  const double h = 1e-4;
  for (Index j = 0; j < 7; ++j) {
    auto f = [&](double t) { return bs.basis(t)(j); };
    const double left = (f(0.5 - 2 * h) - 2 * f(0.5 - h) + f(0.5)) / (h * h);
    const double right = (f(0.5) - 2 * f(0.5 + h) + f(0.5 + 2 * h)) / (h * h);
    BOOST_TEST(std::abs(left - right) < 1e-2 * (1 + std::abs(left)) + 0.05);
  }
  BOOST_CHECK_THROW(UniformCubicBSpline(3), InvalidArgument);
  BOOST_CHECK_THROW(bs.basis(1.5), InvalidArgument);
  BOOST_CHECK_THROW(bs.evaluate(MatrixR::Zero(6, 1), Vector::Zero(1)), InvalidArgument);
}

BOOST_AUTO_TEST_CASE(least_squares_reproduces_a_cubic_and_constrained_fit_meets_the_ends) {
  const Index T = 60;
  MatrixR y(T, 2);
  const Vector t = normalised_times(T);
  for (Index s = 0; s < T; ++s) y.row(s) << 1 - 2 * t(s) + 3 * std::pow(t(s), 3), std::pow(t(s) - 0.3, 2);
  for (bool ends : {false, true}) {
    BSplineFitSettings st;
    st.n_basis = 9;
    st.through_ends = ends;
    const BSplineFitResult r = fit_bsplines({as_seq(y)}, st);
    BOOST_TEST(r.n_basis == 9);
    BOOST_TEST(r.rms < 1e-12);  // cubic B-splines reproduce cubic polynomials
  }
  // noisy data: the constrained fit goes through the recorded ends, the plain one does not
  Rng rng(3);
  MatrixR noisy = y;
  for (Index i = 0; i < noisy.size(); ++i) noisy.data()[i] += 0.05 * rng.normal();
  BSplineFitSettings st;
  st.n_basis = 8;
  st.through_ends = true;
  const BSplineFitResult r = fit_bsplines({as_seq(noisy)}, st);
  const UniformCubicBSpline bs(8);
  BOOST_TEST((bs.basis(0.0) * r.coef[0] - noisy.row(0)).norm() < 1e-12);
  BOOST_TEST((bs.basis(1.0) * r.coef[0] - noisy.row(T - 1)).norm() < 1e-12);
  st.through_ends = false;
  const BSplineFitResult p = fit_bsplines({as_seq(noisy)}, st);
  BOOST_TEST(p.rms <= r.rms + 1e-15);  // the unconstrained fit has the smaller residual
  BOOST_TEST((bs.basis(0.0) * p.coef[0] - noisy.row(0)).norm() > 1e-6);
}

BOOST_AUTO_TEST_CASE(cross_validation_picks_an_intermediate_n_on_noisy_data) {
  Rng rng(5);
  std::vector<MatrixR> ys;
  for (int i = 0; i < 3; ++i) {
    MatrixR y(200, 1);
    for (Index s = 0; s < 200; ++s) y(s, 0) = std::sin(6.0 * s / 199.0 + i) + 0.1 * rng.normal();
    ys.push_back(y);
  }
  SeqList views;
  for (const auto& y : ys) views.push_back(as_seq(y));
  BSplineFitSettings st;
  st.n_basis = 0;
  const BSplineFitResult r = fit_bsplines(views, st);
  BOOST_TEST(r.candidates.size() == r.cv_error.size());
  BOOST_TEST(r.candidates.front() == 4);
  BOOST_TEST(r.candidates.back() == 40);
  BOOST_TEST(r.n_basis > 4);
  BOOST_TEST(r.n_basis < 40);
  // the chosen N has the smallest held-out error
  for (double e : r.cv_error) BOOST_TEST(e >= r.cv_error[r.n_basis - 4]);
  st.cv_folds = 1;
  BOOST_CHECK_THROW(fit_bsplines(views, st), InvalidArgument);
  BOOST_CHECK_THROW(fit_bsplines({}, BSplineFitSettings{}), InvalidArgument);
}

BOOST_AUTO_TEST_CASE(constrained_least_squares_matches_the_null_space_solution) {
  Rng rng(7);
  Matrix A(30, 6), y(30, 2), C(2, 6), e(2, 2);
  for (Index i = 0; i < A.size(); ++i) A.data()[i] = rng.normal();
  for (Index i = 0; i < y.size(); ++i) y.data()[i] = rng.normal();
  for (Index i = 0; i < C.size(); ++i) C.data()[i] = rng.normal();
  for (Index i = 0; i < e.size(); ++i) e.data()[i] = rng.normal();
  const Matrix x = constrained_least_squares(A, y, C, e);
  BOOST_TEST((C * x - e).norm() < 1e-12);
  // null-space method: x = x_p + Z z, Z spans null(C)
  Eigen::FullPivLU<Matrix> lu(C);
  const Matrix Z = lu.kernel();
  const Matrix xp = C.completeOrthogonalDecomposition().solve(e);
  const Matrix z = (A * Z).colPivHouseholderQr().solve(y - A * xp);
  BOOST_TEST((x - (xp + Z * z)).norm() < 1e-10);
}
