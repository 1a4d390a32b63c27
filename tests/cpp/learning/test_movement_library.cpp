#define BOOST_TEST_MODULE learning_movement_library
#include <boost/test/unit_test.hpp>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <thread>

#include "hmmotion/core/error.hpp"
#include "hmmotion/core/rng.hpp"
#include "hmmotion/learning/movement_library.hpp"

using namespace hmmotion;
using namespace hmmotion::learning;

namespace {

constexpr double kPi = 3.14159265358979323846;

/// n reaching-like 3-D examples: a bump between a random start and end, T samples
std::vector<MatrixR> reaches(int n, Index T, Rng& rng, Vector& durations) {
  std::vector<MatrixR> out;
  durations.resize(n);
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d s, e;
    for (int k = 0; k < 3; ++k) {
      s(k) = rng.normal();
      e(k) = 2.0 + rng.normal();
    }
    const double amp = 0.5 + rng.uniform();
    MatrixR y(T, 3);
    for (Index t = 0; t < T; ++t) {
      const double u = static_cast<double>(t) / (T - 1);
      const double sm = u * u * (3 - 2 * u);
      y.row(t) = (s + sm * (e - s)).transpose();
      y(t, 2) += amp * std::sin(kPi * u) + 0.01 * rng.normal();
    }
    out.push_back(y);
    durations(i) = 1.0 + rng.uniform();
  }
  return out;
}

SeqList views(const std::vector<MatrixR>& ys) {
  SeqList v;
  for (const auto& y : ys) v.push_back(as_seq(y));
  return v;
}

}  // namespace

BOOST_AUTO_TEST_CASE(tricube_by_hand) {
  BOOST_TEST(MovementLibrary::tricube(0.0) == 1.0);
  BOOST_TEST(MovementLibrary::tricube(0.5) == 0.669921875);  // (1 - 1/8)^3 = (7/8)^3
  BOOST_TEST(MovementLibrary::tricube(-0.5) == 0.669921875);
  BOOST_TEST(std::abs(MovementLibrary::tricube(0.9) - std::pow(1 - 0.729, 3)) < 1e-15);
  BOOST_TEST(MovementLibrary::tricube(1.0) == 0.0);
  BOOST_TEST(MovementLibrary::tricube(3.0) == 0.0);
}

BOOST_AUTO_TEST_CASE(bandwidths_and_distances_by_hand) {
  // 1-D examples given by coefficients; queries [x_start, x_end, T] chosen so the distances are 3-4-5 triangles
  std::vector<MatrixR> coef(3, MatrixR::Zero(4, 1));
  MatrixR Q(3, 3);
  Q << 0, 0, 1,  //
      3, 4, 1,   // ||q1 - q0|| = 5
      0, 0, 2;   // ||q2 - q0|| = 1, ||q2 - q1|| = sqrt(9 + 16 + 1)
  MovementLibrarySettings st;
  const MovementLibrary lib = MovementLibrary::from_coefficients(coef, Q, st);
  BOOST_TEST(lib.bandwidths()(0) == 1.0);
  BOOST_TEST(std::abs(lib.bandwidths()(1) - 5.0) < 1e-15);  // min(5, sqrt(26))
  BOOST_TEST(lib.bandwidths()(2) == 1.0);
  Vector q(3);
  q << 0, 0, 1.5;
  BOOST_TEST(lib.distance(0, q) == 0.5);
  BOOST_TEST(lib.distance(2, q) == 0.5);
  BOOST_TEST(std::abs(lib.distance(1, q) - std::sqrt(25.25) / 5.0) < 1e-15);
  const MovementQueryResult r = lib.query(q);
  BOOST_TEST(r.weights(0) == 0.669921875);
  BOOST_TEST(r.weights(2) == 0.669921875);
  BOOST_TEST(r.weights(1) == MovementLibrary::tricube(std::sqrt(25.25) / 5.0));
  // query scaling: weighting T by 2 doubles the T differences
  st.query_scale = Vector::Ones(3);
  st.query_scale(2) = 2.0;
  const MovementLibrary scaled = MovementLibrary::from_coefficients(coef, Q, st);
  BOOST_TEST(scaled.bandwidths()(0) == 2.0);
  BOOST_TEST(scaled.distance(0, q) == 0.5);
}

BOOST_AUTO_TEST_CASE(one_example_returns_it) {
  Rng rng(1);
  Vector T;
  const auto ys = reaches(1, 80, rng, T);
  for (bool through : {false, true}) {
    MovementLibrarySettings st;
    st.fit.n_basis = 12;
    st.fit.through_ends = through;
    st.ends_from_samples = through;
    const MovementLibrary lib(views(ys), T, MatrixR(), st);
    BOOST_TEST(std::isinf(lib.bandwidths()(0)));
    const MovementQueryResult r = lib.query(Vector(lib.queries().row(0).transpose()));
    BOOST_TEST((r.coef - lib.coefficients()[0]).cwiseAbs().maxCoeff() < 1e-12);
    BOOST_TEST(r.duration == T(0));
    // any other query: the example moved onto the new ends (still weight 1)
    Vector q = lib.queries().row(0).transpose();
    q.head(3).array() += 0.3;
    const MovementQueryResult s = lib.query(q);
    BOOST_TEST(s.weights(0) == 1.0);
    BOOST_TEST((lib.basis().basis(0.0) * s.coef - q.head(3).transpose()).norm() < 1e-12);
  }
}

BOOST_AUTO_TEST_CASE(examples_are_reproduced_and_ends_are_exact) {
  Rng rng(2);
  Vector T;
  const auto ys = reaches(30, 120, rng, T);
  for (int mode = 0; mode < 2; ++mode) {
    MovementLibrarySettings st;
    st.fit.n_basis = 20;
    st.fit.through_ends = mode == 1;
    st.ends_from_samples = mode == 1;
    const MovementLibrary lib(views(ys), T, MatrixR(), st);
    for (Index i = 0; i < lib.n_examples(); ++i) {
      const Vector qi = lib.queries().row(i).transpose();
      const MovementQueryResult r = lib.query(qi);
      BOOST_TEST((r.coef - lib.coefficients()[i]).cwiseAbs().maxCoeff() < 1e-9);  // M(q_i) = M_i
      if (mode == 1) {                                                            // q_i holds the recorded ends
        BOOST_TEST((qi.head(3).transpose() - ys[i].row(0)).norm() == 0.0);
        BOOST_TEST((lib.basis().basis(0.0) * r.coef - ys[i].row(0)).cwiseAbs().maxCoeff() < 1e-9);
      }
    }
    // random queries between examples: start and end exact (with widening so that every query has support)
    st.support_widening = 2.0;
    const MovementLibrary wide(views(ys), T, MatrixR(), st);
    MovementQueryResult r;
    MovementQueryWorkspace ws;
    for (int k = 0; k < 50; ++k) {
      const Index i = k % 30, j = (k * 7 + 3) % 30;
      const double u = rng.uniform();
      Vector q = (1 - u) * wide.queries().row(i).transpose() + u * wide.queries().row(j).transpose();
      q.head(6).array() += 0.2 * rng.normal();
      wide.query(q, r, ws);
      const MatrixR m = wide.basis().sample(r.coef, 50);
      BOOST_TEST((m.row(0) - q.head(3).transpose()).cwiseAbs().maxCoeff() < 1e-9);
      BOOST_TEST((m.row(49) - q.segment(3, 3).transpose()).cwiseAbs().maxCoeff() < 1e-9);
    }
    // widening leaves the examples alone
    for (Index i = 0; i < wide.n_examples(); ++i)
      BOOST_TEST(
          (wide.query(Vector(wide.queries().row(i).transpose())).coef - wide.coefficients()[i]).cwiseAbs().maxCoeff() <
          1e-9);
  }
}

BOOST_AUTO_TEST_CASE(the_projection_matches_a_dense_kkt_solve) {
  Rng rng(4);
  Vector T;
  const auto ys = reaches(12, 90, rng, T);
  MovementLibrarySettings st;
  st.fit.n_basis = 10;
  st.support_widening = 3.0;  // many examples with weight
  const MovementLibrary lib(views(ys), T, MatrixR(), st);
  const Index N = 10, D = 3, n = lib.n_examples();
  for (int k = 0; k < 10; ++k) {
    Vector q = 0.5 * (lib.queries().row(k).transpose() + lib.queries().row((k + 5) % n).transpose());
    q.head(6).array() += 0.5 * rng.normal();
    const MovementQueryResult r = lib.query(q);
    BOOST_TEST((r.weights.array() > 0).count() >= 2);
    // unknowns x = vec(b) (row-major: x[k D + d] = b(k, d)); min sum_i w_i ||b_i - b||^2 s.t. B(0) b = x_s, B(1) b =
    // x_e
    const Index nx = N * D, nc = 2 * D;
    Matrix K = Matrix::Zero(nx + nc, nx + nc);
    Vector rhs = Vector::Zero(nx + nc);
    for (Index i = 0; i < n; ++i)
      for (Index a = 0; a < N; ++a)
        for (Index d = 0; d < D; ++d) {
          K(a * D + d, a * D + d) += 2.0 * r.weights(i);
          rhs(a * D + d) += 2.0 * r.weights(i) * lib.coefficients()[i](a, d);
        }
    const RowVector B0 = lib.basis().basis(0.0), B1 = lib.basis().basis(1.0);
    for (Index d = 0; d < D; ++d) {
      for (Index a = 0; a < N; ++a) {
        K(nx + d, a * D + d) = K(a * D + d, nx + d) = B0(a);
        K(nx + D + d, a * D + d) = K(a * D + d, nx + D + d) = B1(a);
      }
      rhs(nx + d) = q(d);
      rhs(nx + D + d) = q(D + d);
    }
    const Vector x = Eigen::FullPivLU<Matrix>(K).solve(rhs);
    double err = 0.0;
    for (Index a = 0; a < N; ++a)
      for (Index d = 0; d < D; ++d) err = std::max(err, std::abs(x(a * D + d) - r.coef(a, d)));
    BOOST_TEST(err < 1e-10);
  }
}

BOOST_AUTO_TEST_CASE(user_query_features_take_part_in_the_distance) {
  Rng rng(6);
  Vector T;
  const auto ys = reaches(2, 50, rng, T);
  // the same ends and duration for both, told apart only by the feature
  std::vector<MatrixR> same = {ys[0], ys[0]};
  for (Index t = 1; t + 1 < 50; ++t) same[1](t, 2) += std::sin(kPi * t / 49.0);
  Vector TT = Vector::Constant(2, 1.5);
  MovementLibrarySettings st;
  st.fit.n_basis = 8;
  st.fit.through_ends = true;
  st.ends_from_samples = true;
  BOOST_CHECK_THROW(MovementLibrary(views(same), TT, MatrixR(), st), InvalidArgument);  // a_i = 0
  MatrixR f(2, 1);
  f << 0.0, 1.0;
  const MovementLibrary lib(views(same), TT, f, st);
  BOOST_TEST(lib.query_size() == 8);
  BOOST_TEST(lib.n_features() == 1);
  for (Index i = 0; i < 2; ++i)
    BOOST_TEST(
        (lib.query(Vector(lib.queries().row(i).transpose())).coef - lib.coefficients()[i]).cwiseAbs().maxCoeff() <
        1e-9);
  Vector q = lib.queries().row(0).transpose();
  q(7) = 0.5;  // halfway: equal weights
  const MovementQueryResult r = lib.query(q);
  BOOST_TEST(std::abs(r.weights(0) - r.weights(1)) < 1e-15);
}

BOOST_AUTO_TEST_CASE(bad_queries_and_libraries_give_typed_errors) {
  Rng rng(8);
  Vector T;
  const auto ys = reaches(5, 60, rng, T);
  MovementLibrarySettings st;
  st.fit.n_basis = 8;
  const MovementLibrary lib(views(ys), T, MatrixR(), st);
  auto arg_of = [&](const Vector& q) {
    try {
      lib.query(q);
    } catch (const InvalidArgument& e) {
      return e.argument();
    }
    return std::string("none");
  };
  Vector q = lib.queries().row(0).transpose();
  BOOST_TEST(arg_of(Vector::Zero(6)) == "query");  // wrong length
  Vector bad = q;
  bad(1) = std::numeric_limits<double>::quiet_NaN();
  BOOST_TEST(arg_of(bad) == "query");
  bad = q;
  bad(6) = 0.0;
  BOOST_TEST(arg_of(bad) == "query");  // T <= 0
  bad(6) = -1.0;
  BOOST_TEST(arg_of(bad) == "query");
  bad = q;
  bad.head(3).array() += 1e3;  // far from everything: no support (literal reading)
  BOOST_TEST(arg_of(bad) == "query");
  BOOST_TEST(arg_of(q) == "none");
  BOOST_CHECK_THROW(MovementLibrary(SeqList{}, Vector(), MatrixR(), st), InvalidArgument);  // empty library
  try {
    MovementLibrary(SeqList{}, Vector(), MatrixR(), st);
  } catch (const InvalidArgument& e) {
    BOOST_TEST(e.argument() == "examples");
  }
  BOOST_CHECK_THROW(MovementLibrary(views(ys), Vector::Ones(4), MatrixR(), st), InvalidArgument);
  Vector negT = T;
  negT(2) = -1;
  BOOST_CHECK_THROW(MovementLibrary(views(ys), negT, MatrixR(), st), InvalidArgument);
  st.support_widening = 0.5;
  BOOST_CHECK_THROW(MovementLibrary(views(ys), T, MatrixR(), st), InvalidArgument);
  st.support_widening = 0.0;
  st.query_scale = Vector::Ones(3);
  BOOST_CHECK_THROW(MovementLibrary(views(ys), T, MatrixR(), st), InvalidArgument);
  st.query_scale = Vector();
  st.fit.n_basis = 80;  // longer than the examples
  try {
    MovementLibrary(views(ys), T, MatrixR(), st);
    BOOST_TEST(false);
  } catch (const InvalidArgument& e) {
    BOOST_TEST(e.argument() == "examples");
  }
}

BOOST_AUTO_TEST_CASE(queries_from_many_threads_agree) {
  Rng rng(9);
  Vector T;
  const auto ys = reaches(30, 100, rng, T);
  MovementLibrarySettings st;
  st.fit.n_basis = 20;
  st.support_widening = 2.0;
  const MovementLibrary lib(views(ys), T, MatrixR(), st);
  std::vector<Vector> qs;
  for (int k = 0; k < 64; ++k) {
    Vector q = lib.queries().row(k % 30).transpose();
    q.head(6).array() += 0.3 * rng.normal();
    qs.push_back(q);
  }
  std::vector<MatrixR> serial;
  for (const auto& q : qs) serial.push_back(lib.query(q).coef);
  std::vector<std::vector<MatrixR>> par(4);
  std::vector<std::thread> th;
  for (int t = 0; t < 4; ++t)
    th.emplace_back([&, t] {
      MovementQueryResult r;
      MovementQueryWorkspace ws;
      for (int rep = 0; rep < 20; ++rep)
        for (const auto& q : qs) {
          lib.query(q, r, ws);
          if (rep == 0) par[t].push_back(r.coef);
        }
    });
  for (auto& x : th) x.join();
  for (int t = 0; t < 4; ++t)
    for (size_t k = 0; k < qs.size(); ++k) BOOST_TEST((par[t][k] - serial[k]).cwiseAbs().maxCoeff() == 0.0);
}

BOOST_AUTO_TEST_CASE(kth_neighbour_bandwidths_by_hand) {
  // the 3-4-5 library of bandwidths_and_distances_by_hand: distances d01 = 5, d02 = 1, d12 = sqrt(26)
  std::vector<MatrixR> coef(3, MatrixR::Zero(4, 1));
  MatrixR Q(3, 3);
  Q << 0, 0, 1,  //
      3, 4, 1,   //
      0, 0, 2;
  MovementLibrarySettings st;
  st.bandwidth_neighbours = 2;
  const MovementLibrary lib = MovementLibrary::from_coefficients(coef, Q, st);
  BOOST_TEST(lib.bandwidth_neighbours() == 2);
  BOOST_TEST(std::abs(lib.bandwidths()(0) - 5.0) < 1e-15);              // second nearest of 0: example 1
  BOOST_TEST(std::abs(lib.bandwidths()(1) - std::sqrt(26.0)) < 1e-15);  // second nearest of 1: example 2
  BOOST_TEST(std::abs(lib.bandwidths()(2) - std::sqrt(26.0)) < 1e-15);
  st.bandwidth_neighbours = 7;  // more than there are: capped at the farthest
  const MovementLibrary capped = MovementLibrary::from_coefficients(coef, Q, st);
  BOOST_TEST(std::abs(capped.bandwidths()(0) - 5.0) < 1e-15);
  const auto refused = [&](const MovementLibrarySettings& bad) {  // the argument the typed error names
    try {
      MovementLibrary::from_coefficients(coef, Q, bad);
    } catch (const InvalidArgument& e) {
      return e.argument();
    }
    return std::string("none");
  };
  st.bandwidth_neighbours = -1;
  BOOST_TEST(refused(st) == "bandwidth_neighbours");
  st.bandwidth_neighbours = 0;
  st.bandwidth_candidates = {0};
  BOOST_TEST(refused(st) == "bandwidth_candidates");
  st.bandwidth_candidates = {1};
  BOOST_TEST(refused(st) == "none");
}

BOOST_AUTO_TEST_CASE(linear_end_correction_is_exact_and_keeps_the_examples) {
  Rng rng(12);
  Vector T;
  const auto ys = reaches(20, 100, rng, T);
  MovementLibrarySettings st;
  st.fit.n_basis = 12;
  st.support_widening = 2.0;
  st.end_correction = EndCorrection::LinearBlend;
  const MovementLibrary lib(views(ys), T, MatrixR(), st);
  // the correction is the straight line: B(t) (g e1 + (1 - g) e0) = (1 - t) e0 + t e1, so the ends are exact
  for (Index i = 0; i < lib.n_examples(); ++i) {
    const Vector qi = lib.queries().row(i).transpose();
    BOOST_TEST((lib.query(qi).coef - lib.coefficients()[i]).cwiseAbs().maxCoeff() < 1e-9);  // M(q_i) = M_i, k = 1
  }
  MovementLibrarySettings proj = st;
  proj.end_correction = EndCorrection::Projection;
  const MovementLibrary plib(views(ys), T, MatrixR(), proj);
  for (int k = 0; k < 30; ++k) {
    Vector q = lib.queries().row(k % 20).transpose();
    q.head(6).array() += 0.3 * rng.normal();
    const MovementQueryResult r = lib.query(q), p = plib.query(q);
    const MatrixR m = lib.basis().sample(r.coef, 41);
    BOOST_TEST((m.row(0) - q.head(3).transpose()).cwiseAbs().maxCoeff() < 1e-9);
    BOOST_TEST((m.row(40) - q.segment(3, 3).transpose()).cwiseAbs().maxCoeff() < 1e-9);
    // both start from the same weighted mean: their difference is a straight line minus the projection's bend
    BOOST_TEST((r.weights - p.weights).cwiseAbs().maxCoeff() == 0.0);
    const MatrixR diff = lib.basis().sample(MatrixR(r.coef - p.coef), 41);
    BOOST_TEST(diff.allFinite());
  }
}

BOOST_AUTO_TEST_CASE(bandwidth_by_leave_one_out) {
  Rng rng(13);
  Vector T;
  const auto ys = reaches(15, 80, rng, T);
  MovementLibrarySettings st;
  st.fit.n_basis = 10;
  st.support_widening = 2.0;
  st.bandwidth_neighbours = 0;
  st.bandwidth_candidates = {1, 2, 4};
  const MovementLibrary lib(views(ys), T, MatrixR(), st);
  BOOST_TEST(lib.bandwidth_cv_candidates().size() == 3u);
  BOOST_TEST(lib.bandwidth_cv_error().size() == 3u);
  // the chosen k has the smallest error, and that error is the held-out error computed here by hand
  const auto& err = lib.bandwidth_cv_error();
  const size_t best = static_cast<size_t>(std::min_element(err.begin(), err.end()) - err.begin());
  BOOST_TEST(lib.bandwidth_neighbours() == lib.bandwidth_cv_candidates()[best]);
  const Index k = lib.bandwidth_neighbours();
  double byhand = 0.0;
  for (Index i = 0; i < 15; ++i) {
    std::vector<MatrixR> c;
    MatrixR Q(14, lib.query_size());
    Index r = 0;
    for (Index j = 0; j < 15; ++j)
      if (j != i) {
        c.push_back(lib.coefficients()[j]);
        Q.row(r++) = lib.queries().row(j);
      }
    MovementLibrarySettings sk = st;
    sk.bandwidth_neighbours = k;
    const MovementLibrary sub = MovementLibrary::from_coefficients(c, Q, sk);
    const MovementQueryResult a = sub.query(Vector(lib.queries().row(i).transpose()));
    const MatrixR e = lib.basis().sample(MatrixR(a.coef - lib.coefficients()[i]), 50);
    byhand += e.rowwise().norm().mean() / 15.0;
  }
  BOOST_TEST(std::abs(byhand - err[best]) < 1e-12);
  // the literal k = 1 reproduces the examples exactly; the chosen k only approximately: the library says which k
  st.bandwidth_candidates.clear();
  const MovementLibrary dflt(views(ys), T, MatrixR(), st);
  BOOST_TEST(dflt.bandwidth_cv_candidates().size() == 10u);  // 1 .. min(14, 10)
}

BOOST_AUTO_TEST_CASE(exact_residual_correction_reproduces_the_examples_for_k_above_one) {
  Rng rng(14);
  Vector T;
  const auto ys = reaches(25, 90, rng, T);
  for (const EndCorrection corr : {EndCorrection::Projection, EndCorrection::LinearBlend}) {
    MovementLibrarySettings st;
    st.fit.n_basis = 12;
    st.support_widening = 2.0;
    st.bandwidth_neighbours = 4;
    st.end_correction = corr;
    const MovementLibrary plain(views(ys), T, MatrixR(), st);
    st.residual_correction = ResidualCorrection::Exact;
    const MovementLibrary lib(views(ys), T, MatrixR(), st);
    BOOST_TEST(plain.residuals().empty());
    BOOST_TEST(lib.residuals().size() == 25u);
    const Index n = lib.n_examples(), N = lib.n_basis();
    double worst_plain = 0.0;
    for (Index i = 0; i < n; ++i) {
      const Vector qi = lib.queries().row(i).transpose();
      // k = 4 alone does not reproduce example i; the correction does, to rounding
      worst_plain = std::max(worst_plain, (plain.query(qi).coef - lib.coefficients()[i]).cwiseAbs().maxCoeff());
      BOOST_TEST((lib.query(qi).coef - lib.coefficients()[i]).cwiseAbs().maxCoeff() < 1e-9);
      const MatrixR m = lib.generate(qi, 90);
      BOOST_TEST((m - ys[i]).rowwise().norm().mean() < 0.05);  // the fitted example, close to its samples
    }
    BOOST_TEST(worst_plain > 1e-3);
    // a dense computation of the file comment's formula: LWR_k, + k = 1 residual interpolation, + eq. 4.14
    // (the projection by a KKT solve, the linear blend by its definition)
    Vector a1(n), ak(n);
    for (Index i = 0; i < n; ++i) {
      std::vector<double> d;
      for (Index j = 0; j < n; ++j)
        if (j != i) d.push_back((lib.queries().row(i) - lib.queries().row(j)).norm());
      std::sort(d.begin(), d.end());
      a1(i) = d[0];
      ak(i) = d[3];
    }
    BOOST_TEST((lib.bandwidths() - ak).cwiseAbs().maxCoeff() == 0.0);
    auto mean_k = [&](const Vector& q, double& s) {
      Vector d(n);
      for (Index i = 0; i < n; ++i) d(i) = (q.transpose() - lib.queries().row(i)).norm() / ak(i);
      s = std::max(1.0, 2.0 * d.minCoeff());
      MatrixR b = MatrixR::Zero(N, 3);
      double W = 0.0;
      for (Index i = 0; i < n; ++i) {
        const double w = MovementLibrary::tricube(d(i) / s);
        b += w * lib.coefficients()[i];
        W += w;
      }
      return MatrixR(b / W);
    };
    std::vector<MatrixR> r(n);
    double s = 0.0;
    for (Index i = 0; i < n; ++i) {
      r[i] = lib.coefficients()[i] - mean_k(Vector(lib.queries().row(i).transpose()), s);
      BOOST_TEST(s == 1.0);
      BOOST_TEST((r[i] - lib.residuals()[i]).cwiseAbs().maxCoeff() < 1e-12);
    }
    Matrix C(2, N);
    C.row(0) = lib.basis().basis(0.0);
    C.row(1) = lib.basis().basis(1.0);
    for (int t = 0; t < 40; ++t) {
      Vector q = lib.queries().row(t % n).transpose();
      q.head(6).array() += (t < 20 ? 0.05 : 0.4) * rng.normal();  // near an example (inside its k = 1 support) and far
      MatrixR b = mean_k(q, s);
      double W1 = 0.0;
      Vector w1(n);
      for (Index i = 0; i < n; ++i)
        W1 += (w1(i) = MovementLibrary::tricube((q.transpose() - lib.queries().row(i)).norm() / a1(i)));
      for (Index i = 0; i < n; ++i) b += (w1(i) / std::max(1.0, W1)) * r[i];
      MatrixR expect(N, 3);
      for (Index d = 0; d < 3; ++d) {
        const Eigen::Vector2d e(q(d), q(3 + d));
        if (corr == EndCorrection::Projection) {
          Matrix K = Matrix::Zero(N + 2, N + 2);
          K.topLeftCorner(N, N).setIdentity();
          K.topRightCorner(N, 2) = C.transpose();
          K.bottomLeftCorner(2, N) = C;
          Vector rhs(N + 2);
          rhs << b.col(d), e;
          expect.col(d) = K.partialPivLu().solve(rhs).head(N);
        } else {
          const Eigen::Vector2d res = C * b.col(d) - e;
          Vector g(N);
          for (Index k = 0; k < N; ++k) g(k) = (k - 1.0) / (N - 3.0);
          expect.col(d) = b.col(d) - (Vector::Ones(N) - g) * res(0) - g * res(1);
        }
      }
      const MovementQueryResult got = lib.query(q);
      BOOST_TEST((got.coef - expect).cwiseAbs().maxCoeff() < 1e-9);
      const MatrixR m = lib.basis().sample(got.coef, 41);
      BOOST_TEST((m.row(0) - q.head(3).transpose()).cwiseAbs().maxCoeff() < 1e-9);
      BOOST_TEST((m.row(40) - q.segment(3, 3).transpose()).cwiseAbs().maxCoeff() < 1e-9);
    }
  }
  // the setting is validated
  MovementLibrarySettings bad;
  bad.fit.n_basis = 12;
  bad.residual_correction = static_cast<ResidualCorrection>(7);
  std::string arg = "none";
  try {
    const MovementLibrary l(views(ys), T, MatrixR(), bad);
  } catch (const InvalidArgument& e) {
    arg = e.argument();
  }
  BOOST_TEST(arg == "residual_correction");
}
