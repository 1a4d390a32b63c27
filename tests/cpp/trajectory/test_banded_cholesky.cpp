#define BOOST_TEST_MODULE trajectory_banded_cholesky
#include <boost/test/unit_test.hpp>

#include <Eigen/Dense>

#include "dense_reference.hpp"
#include "hmmotion/trajectory/banded_cholesky.hpp"

using namespace hmmotion;
using namespace hmmotion::trajectory;
using namespace hmmotion::trajectory::testing;

BOOST_AUTO_TEST_CASE(solves_like_dense_cholesky_and_fixes_unknowns_exactly) {
  Rng rng(11);
  BandedCholesky chol;
  for (Index n : {1, 2, 5, 60})
    for (Index b : {0, 1, 3, 8}) {
      // random band SPD: B B' restricted to the band, plus a diagonal shift
      Matrix A = Matrix::Zero(n, n);
      for (Index i = 0; i < n; ++i)
        for (Index j = std::max<Index>(0, i - b); j <= i; ++j) A(i, j) = A(j, i) = rng.uniform() - 0.5;
      A += (b + 1.0) * Matrix::Identity(n, n);
      const Vector rhs = random_matrix(rng, n, 1).col(0);
      chol.reset(n, b);
      for (Index i = 0; i < n; ++i)
        for (Index j = std::max<Index>(0, i - b); j <= i; ++j) chol.lower(i, j) = A(i, j);
      Vector x = rhs;
      // fix unknown n/2 to 0.7: the dense reference solves the reduced system
      const Index f = n / 2;
      chol.fix(f, 0.7, x.data());
      BOOST_REQUIRE(chol.factorize() == -1);
      chol.solve(x.data());
      Vector ref(n);
      {
        Vector r = rhs - A.col(f) * 0.7;
        Matrix Ar = A;
        Ar.row(f).setZero();
        Ar.col(f).setZero();
        Ar(f, f) = 1.0;
        r(f) = 0.7;
        ref = Ar.llt().solve(r);
      }
      BOOST_TEST_CONTEXT("n=" << n << " b=" << b) {
        BOOST_TEST((x - ref).cwiseAbs().maxCoeff() < 1e-12);
        BOOST_TEST(x(f) == 0.7);
      }
    }
}

BOOST_AUTO_TEST_CASE(interleaved_systems_solve_like_separate_ones) {
  Rng rng(12);
  const Index n = 40, b = 2, m = 3;
  BandedCholesky batch, one;
  batch.reset(n, b, m);
  std::vector<double> rhs(n * m), x1(n);
  std::vector<std::vector<double>> entries(m, std::vector<double>(n * (b + 1)));
  for (Index s = 0; s < m; ++s)
    for (Index i = 0; i < n; ++i)
      for (Index j = std::max<Index>(0, i - b); j <= i; ++j)
        batch.lower(i, j, s) = entries[s][i * (b + 1) + j - i + b] = (i == j ? 4.0 + s : rng.uniform() - 0.5);
  for (auto& r : rhs) r = rng.uniform();
  std::vector<double> x = rhs;
  batch.fix(5, -2.0, x.data(), 1);
  BOOST_REQUIRE(batch.factorize() == -1);
  batch.solve(x.data());
  for (Index s = 0; s < m; ++s) {
    one.reset(n, b);
    for (Index i = 0; i < n; ++i)
      for (Index j = std::max<Index>(0, i - b); j <= i; ++j) one.lower(i, j) = entries[s][i * (b + 1) + j - i + b];
    for (Index i = 0; i < n; ++i) x1[i] = rhs[i * m + s];
    if (s == 1) one.fix(5, -2.0, x1.data());
    BOOST_REQUIRE(one.factorize() == -1);
    one.solve(x1.data());
    for (Index i = 0; i < n; ++i) BOOST_TEST(x[i * m + s] == x1[i], boost::test_tools::tolerance(1e-14));
  }
  BOOST_TEST(x[5 * m + 1] == -2.0);
}

BOOST_AUTO_TEST_CASE(reports_the_first_non_positive_pivot) {
  // the Neumann Laplacian [1 -1; -1 2 -1; ...; -1 1] is singular (constants): the last pivot vanishes
  const Index n = 30;
  BandedCholesky chol;
  chol.reset(n, 1);
  for (Index i = 0; i < n; ++i) {
    chol.lower(i, i) = (i == 0 || i == n - 1) ? 1.0 : 2.0;
    if (i > 0) chol.lower(i, i - 1) = -1.0;
  }
  BOOST_TEST(chol.factorize() == n - 1);
  chol.reset(3, 1);
  chol.lower(0, 0) = 1.0;
  chol.lower(1, 1) = -1.0;
  chol.lower(2, 2) = 1.0;
  BOOST_TEST(chol.factorize() == 1);
  // and which of several interleaved systems failed
  chol.reset(2, 1, 3);
  for (Index s = 0; s < 3; ++s) chol.lower(0, 0, s) = chol.lower(1, 1, s) = 1.0;
  chol.lower(1, 0, 2) = 1.0;  // [1 1; 1 1] is singular
  Index system = -1;
  BOOST_TEST(chol.factorize(1e-13, &system) == 1);
  BOOST_TEST(system == 2);
}
