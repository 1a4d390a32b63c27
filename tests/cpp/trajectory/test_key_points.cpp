#define BOOST_TEST_MODULE trajectory_key_points
#include <boost/test/unit_test.hpp>

#include <cmath>

#include "hmmotion/core/error.hpp"
#include "hmmotion/trajectory/key_points.hpp"

using namespace hmmotion;
using namespace hmmotion::trajectory;

namespace {
/// minimum-jerk position profile on [0, 1]
double mj(double u) { return u * u * u * (10 - 15 * u + 6 * u * u); }
}  // namespace

BOOST_AUTO_TEST_CASE(an_l_shaped_path_with_a_stop_has_start_corner_and_end) {
  // right 10 units, stop, up 5 units: each leg a minimum-jerk profile of 50 samples
  MatrixR y(101, 2);
  for (Index s = 0; s <= 50; ++s) y.row(s) << 10 * mj(s / 50.0), 0;
  for (Index s = 51; s <= 100; ++s) y.row(s) << 10, 5 * mj((s - 50) / 50.0);
  const KeyPoints kp = detect_key_points(y, 0.01, KeyPointSettings{});
  BOOST_TEST_REQUIRE(kp.index.size() == 3u);
  BOOST_TEST(kp.index[0] == 0);
  BOOST_TEST(kp.index[2] == 100);
  BOOST_TEST(std::abs(kp.index[1] - 50) <= 1);
  BOOST_TEST((kp.kind[0] & kStart) != 0);
  BOOST_TEST((kp.kind[2] & kEnd) != 0);
  BOOST_TEST((kp.kind[1] & kVelocityMinimum) != 0);
  // a straight line at constant speed has only its ends
  MatrixR line(60, 3);
  for (Index s = 0; s < 60; ++s) line.row(s) << s, 2.0 * s, -s;
  const KeyPoints l = detect_key_points(line, 0.1, KeyPointSettings{});
  BOOST_TEST(l.index.size() == 2u);
  // a corner at constant speed: a direction change, no velocity minimum
  MatrixR corner(81, 2);
  for (Index s = 0; s <= 40; ++s) corner.row(s) << s, 0;
  for (Index s = 41; s <= 80; ++s) corner.row(s) << 40, s - 40;
  const KeyPoints c = detect_key_points(corner, 1.0, KeyPointSettings{});
  BOOST_TEST_REQUIRE(c.index.size() == 3u);
  BOOST_TEST(c.index[1] == 40);
  BOOST_TEST(c.kind[1] == kDirectionChange);
  const MatrixR seq = key_point_sequence(corner, c);
  BOOST_TEST(seq.cols() == 3);
  BOOST_TEST(seq(1, 0) == 40.0);
  BOOST_TEST(seq(1, 2) == 0.5);
  BOOST_CHECK_THROW(detect_key_points(corner, 0.0, KeyPointSettings{}), InvalidArgument);
  KeyPointSettings bad;
  bad.angle_deg = 200;
  BOOST_CHECK_THROW(detect_key_points(corner, 1.0, bad), InvalidArgument);
  BOOST_CHECK_THROW(detect_key_points(corner.topRows(1), 1.0, KeyPointSettings{}), InvalidArgument);
}

BOOST_AUTO_TEST_CASE(interpolation_passes_through_the_points_without_overshoot) {
  MatrixR p(4, 1);
  p << 0, 1, 1, 3;
  Vector t(4);
  t << 0, 0.2, 0.7, 1.0;
  const MatrixR y = interpolate_through(p, t, 101);
  BOOST_TEST(y(0, 0) == 0.0);
  BOOST_TEST(y(100, 0) == 3.0);
  BOOST_TEST(std::abs(y(20, 0) - 1.0) < 1e-12);
  BOOST_TEST(std::abs(y(70, 0) - 1.0) < 1e-12);
  for (Index s = 20; s <= 70; ++s) BOOST_TEST(std::abs(y(s, 0) - 1.0) < 1e-12);  // flat between equal points
  for (Index s = 1; s < 101; ++s) BOOST_TEST(y(s, 0) >= y(s - 1, 0) - 1e-12);    // monotone data, monotone path
  Vector bad = t;
  bad(2) = 0.1;
  BOOST_CHECK_THROW(interpolate_through(p, bad, 10), InvalidArgument);
}
