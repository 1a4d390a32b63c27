#define BOOST_TEST_MODULE trajectory_windows
#include <boost/test/unit_test.hpp>

#include "dense_reference.hpp"
#include "hmmotion/core/error.hpp"

using namespace hmmotion;
using namespace hmmotion::trajectory;
using namespace hmmotion::trajectory::testing;

BOOST_AUTO_TEST_CASE(orders_and_scaling_follow_the_moments) {
  const DeltaWindows w = DeltaWindows::standard(0.1);
  BOOST_TEST(w.size() == 3);
  BOOST_TEST(w.order(0) == 0);
  BOOST_TEST(w.order(1) == 1);
  BOOST_TEST(w.order(2) == 2);
  BOOST_TEST(w.scaled(1)[2] == 0.5 / 0.1, boost::test_tools::tolerance(1e-14));
  BOOST_TEST(w.scaled(2)[1] == -2.0 / 0.01, boost::test_tools::tolerance(1e-14));
  // an acceleration window without a velocity window is still scaled by 1/dt^2
  const DeltaWindows pa({{1.0}, {1.0, -2.0, 1.0}}, 0.5);
  BOOST_TEST(pa.order(1) == 2);
  BOOST_TEST(pa.scaled(1)[0] == 4.0, boost::test_tools::tolerance(1e-14));
  const DeltaWindows wide({{1.0}, {1.0, -8.0, 0.0, 8.0, -1.0}}, 1.0);
  BOOST_TEST(wide.order(1) == 1);
  BOOST_TEST(wide.max_half_width() == 2);
}

BOOST_AUTO_TEST_CASE(features_are_exact_derivatives_of_a_quadratic_inside_and_agree_with_w) {
  const double dt = 0.02;
  const DeltaWindows w = DeltaWindows::standard(dt);
  const Index T = 50;
  MatrixR x(T, 2);
  for (Index t = 0; t < T; ++t) {
    const double s = t * dt;
    x.row(t) << 3.0 * s * s - s + 2.0, -0.5 * s * s;
  }
  const MatrixR o = dynamic_features(w, x);
  BOOST_TEST(o.rows() == T);
  BOOST_TEST(o.cols() == 6);
  for (Index t = 1; t + 1 < T; ++t) {
    const double s = t * dt;
    BOOST_TEST(o(t, 0) == x(t, 0));
    BOOST_TEST(o(t, 2) == 6.0 * s - 1.0, boost::test_tools::tolerance(1e-9));
    BOOST_TEST(o(t, 3) == -s, boost::test_tools::tolerance(1e-9));
    BOOST_TEST(o(t, 4) == 6.0, boost::test_tools::tolerance(1e-7));
    BOOST_TEST(o(t, 5) == -1.0, boost::test_tools::tolerance(1e-7));
  }
  // the features are W c with the same W that MLPG uses (boundary frames included)
  const Matrix W = dense_w(w, T, 2);
  Vector c(T * 2);
  for (Index t = 0; t < T; ++t) c.segment(t * 2, 2) = x.row(t).transpose();
  const Vector oc = W * c;
  for (Index t = 0; t < T; ++t)
    for (Index j = 0; j < 3; ++j)
      for (Index d = 0; d < 2; ++d) BOOST_TEST(std::abs(o(t, j * 2 + d) - oc(t * 6 + j * 2 + d)) < 1e-9);
}

BOOST_AUTO_TEST_CASE(bad_windows_and_inputs_are_rejected) {
  auto arg_of = [](auto&& f) {
    try {
      f();
    } catch (const InvalidArgument& e) {
      return e.argument();
    }
    return std::string("no error");
  };
  BOOST_TEST(arg_of([] { DeltaWindows({}, 1.0); }) == "windows");
  BOOST_TEST(arg_of([] { DeltaWindows({{1.0}, {-1.0, 1.0}}, 1.0); }) == "windows");
  BOOST_TEST(arg_of([] { DeltaWindows({{1.0}, {0.0, 0.0, 0.0}}, 1.0); }) == "windows");
  BOOST_TEST(arg_of([] { DeltaWindows({{std::nan("")}}, 1.0); }) == "windows");
  BOOST_TEST(arg_of([] { DeltaWindows({{1.0}}, 0.0); }) == "dt");
  BOOST_TEST(arg_of([] { DeltaWindows::standard(1.0, 4); }) == "count");
  const DeltaWindows w = DeltaWindows::standard(1.0);
  MatrixR x = MatrixR::Zero(4, 2);
  x(1, 1) = std::numeric_limits<double>::infinity();
  BOOST_TEST(arg_of([&] { dynamic_features(w, x); }) == "x");
  BOOST_TEST(arg_of([&] { dynamic_features(w, MatrixR::Zero(0, 2)); }) == "x");
}
