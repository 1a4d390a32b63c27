#define BOOST_TEST_MODULE trajectory_path_adaptation
#include <boost/test/unit_test.hpp>

#include <Eigen/LU>
#include <cmath>

#include "hmmotion/core/error.hpp"
#include "hmmotion/trajectory/path_adaptation.hpp"

using namespace hmmotion;
using namespace hmmotion::trajectory;

namespace {
constexpr double kPi = 3.14159265358979323846;

/// an arc from a to b bulging by h * |b - a| to the left of the start-end line (2-D)
MatrixR arc(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double h, Index T) {
  const Eigen::Vector2d u = (b - a), n(-u(1), u(0));
  MatrixR y(T, 2);
  for (Index s = 0; s < T; ++s) {
    const double t = static_cast<double>(s) / (T - 1);
    y.row(s) = (a + t * u + h * std::sin(kPi * t) * n).transpose();
  }
  return y;
}
}  // namespace

BOOST_AUTO_TEST_CASE(frames_map_e1_to_the_direction) {
  for (const Eigen::Vector3d& v : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d(0, 1, 0),
                                   Eigen::Vector3d(Eigen::Vector3d(1, 2, -2) / 3.0)}) {
    const Matrix R = frame_of_direction(v);
    BOOST_TEST((R.col(0) - v).norm() < 1e-12);
    BOOST_TEST((R.transpose() * R - Matrix::Identity(3, 3)).norm() < 1e-12);
    BOOST_TEST(std::abs(R.determinant() - 1.0) < 1e-12);
  }
  BOOST_CHECK_THROW(frame_of_direction(Vector::Ones(3)), InvalidArgument);
  BOOST_CHECK_THROW(frame_of_direction(Vector::Ones(4) / 2.0), InvalidArgument);
}

BOOST_AUTO_TEST_CASE(an_arc_learned_in_one_direction_is_reproduced_in_another) {
  // two demonstrations of the same arc shape, in different places, directions and sizes (201 samples resample
  // to 101 exactly: every other sample)
  const MatrixR d1 = arc({0, 0}, {10, 0}, 0.2, 101), d2 = arc({5, 5}, {5, 25}, 0.2, 201);
  PathAdaptationSettings st;
  st.n_samples = 101;
  const PathAdaptation pa({as_seq(d1), as_seq(d2)}, st);
  // in the normalised frame the difference is the bump h sin(pi t) on the second axis
  for (Index s = 0; s < 101; ++s) {
    const double t = s / 100.0;
    BOOST_TEST(std::abs(pa.difference()(s, 0)) < 1e-9);
    BOOST_TEST(std::abs(pa.difference()(s, 1) - 0.2 * std::sin(kPi * t)) < 1e-9);
  }
  // a new start and end: the same arc there, ends exact
  const MatrixR want = arc({-3, 1}, {-3, -7}, 0.2, 101);
  const MatrixR got = pa.reproduce(Eigen::Vector2d(-3, 1), Eigen::Vector2d(-3, -7), 101);
  BOOST_TEST((got - want).cwiseAbs().maxCoeff() < 1e-9);
  BOOST_TEST((got.row(0) - want.row(0)).norm() == 0.0);
  BOOST_TEST((got.row(100) - want.row(100)).norm() == 0.0);
  // the minimum-jerk reference changes Delta but not a demonstration reproduced at its own ends
  st.reference = ReferencePath::MinimumJerk;
  const PathAdaptation mj({as_seq(d1)}, st);
  BOOST_TEST((mj.reproduce(Eigen::Vector2d(0, 0), Eigen::Vector2d(10, 0), 101) - d1).cwiseAbs().maxCoeff() < 1e-9);
  BOOST_TEST(std::abs(mj.difference()(50, 0) - (0.5 - 0.5)) < 1e-12);           // rho(1/2) = 1/2
  BOOST_TEST(std::abs(mj.difference()(25, 0) - (0.25 - 0.103515625)) < 1e-12);  // rho(1/4) = 53/512
}

BOOST_AUTO_TEST_CASE(three_d_and_bad_input) {
  MatrixR y(50, 3);
  for (Index s = 0; s < 50; ++s) {
    const double t = s / 49.0;
    y.row(s) << t, 2 * t, std::sin(kPi * t);
  }
  PathAdaptationSettings st;
  st.n_samples = 99;  // 50 -> 99 -> 50 resamples exactly
  const PathAdaptation pa({as_seq(y)}, st);
  const Vector a = y.row(0).transpose(), b = y.row(49).transpose();
  BOOST_TEST((pa.reproduce(a, b, 50) - y).cwiseAbs().maxCoeff() < 1e-9);
  BOOST_CHECK_THROW(pa.reproduce(a, a, 50), InvalidArgument);
  BOOST_CHECK_THROW(pa.reproduce(Vector::Zero(2), b, 50), InvalidArgument);
  BOOST_CHECK_THROW(pa.reproduce(a, b, 1), InvalidArgument);
  MatrixR closed = y;
  closed.row(49) = closed.row(0);
  BOOST_CHECK_THROW(PathAdaptation({as_seq(closed)}, PathAdaptationSettings{}), InvalidArgument);
  BOOST_CHECK_THROW(PathAdaptation(SeqList{}, PathAdaptationSettings{}), InvalidArgument);
}
