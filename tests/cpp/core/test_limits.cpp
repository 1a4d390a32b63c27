// The memory limit (core/limits.hpp) and the C++ entry points that allocate from a user's size: each refuses a
// size over the limit with an InvalidArgument naming the argument, before allocating.
#define BOOST_TEST_MODULE core_limits
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <limits>
#include <string>

#include "hmmotion/core/error.hpp"
#include "hmmotion/core/limits.hpp"
#include "hmmotion/core/rng.hpp"
#include "hmmotion/hmm/forward_backward.hpp"
#include "hmmotion/hmm/sampling.hpp"
#include "hmmotion/trajectory/durations.hpp"
#include "hmmotion/trajectory/resample.hpp"
#include "hmmotion/trajectory/windows.hpp"

using namespace hmmotion;

namespace {
// the argument an InvalidArgument names, and that its message mentions the limit
template <class F>
std::string refused(F&& f) {
  try {
    f();
  } catch (const InvalidArgument& e) {
    return e.argument();
  }
  return "(not refused)";
}

struct Limit {  // a temporary limit, restored afterwards
  std::uint64_t old = max_bytes();
  explicit Limit(std::uint64_t b) { set_max_bytes(b); }
  ~Limit() { set_max_bytes(old); }
};
}  // namespace

BOOST_AUTO_TEST_CASE(limit_is_settable_and_checks_without_overflow) {
  const std::uint64_t old = max_bytes();
  BOOST_TEST(old > 0u);
  {
    Limit l(1000);
    BOOST_TEST(max_bytes() == 1000u);
    BOOST_CHECK_NO_THROW(check_allocation("n", 100, 10.0, "items"));
    BOOST_TEST(refused([] { check_allocation("n", 101, 10.0, "items"); }) == "n");
    BOOST_TEST(refused([] { check_allocation("n", 1e300, 1e300, "items"); }) == "n");  // inf estimate
    BOOST_TEST(refused([] { check_allocation("n", -1, 8.0, "items"); }) == "n");
    BOOST_TEST(refused([] { check_allocation("n", std::nan(""), 8.0, "items"); }) == "n");
    try {
      check_allocation("n_frames", 1e9, 8.0, "frames");
    } catch (const InvalidArgument& e) {
      const std::string m = e.what();
      BOOST_TEST(m.find("n_frames: 1000000000 frames need about") == 0u, m);
      BOOST_TEST(m.find("memory limit") != std::string::npos, m);
    }
  }
  BOOST_TEST(max_bytes() == old);
  BOOST_TEST(refused([] { set_max_bytes(0); }) == "max_bytes");
}

BOOST_AUTO_TEST_CASE(entry_points_refuse_sizes_over_the_limit_naming_the_argument) {
  // (the default limit, 8 GiB unless HMMOTION_MAX_BYTES says otherwise)
  BOOST_TEST(refused([] { hmm::Topology::ergodic(1000000); }) == "n_states");
  BOOST_TEST(refused([] { hmm::Topology::left_to_right(1000000); }) == "n_states");
  auto model = hmm::GaussianHMM::make(hmm::Topology::ergodic(2), 3, hmm::CovarianceType::Diagonal);
  Rng rng(1);
  VectorI states;
  MatrixR obs;
  BOOST_TEST(refused([&] { hmm::sample(model, Index(1) << 40, rng, states, obs); }) == "n_samples");
  Vector d(3);
  d << 1e12, 1e12, 1e12;
  BOOST_TEST(refused([&] { trajectory::state_frame_counts(d, -1); }) == "durations");
  d << 1.0, 2.0, 3.0;
  BOOST_TEST(refused([&] { trajectory::state_frame_counts(d, Index(1) << 40); }) == "n_frames");
  d << 1e300, 1e300, 1e300;
  BOOST_TEST(refused([&] { trajectory::state_frame_counts(d, -1); }) == "durations");  // beyond 64 bits
  VectorI order(2), counts(2);
  order << 0, 1;
  counts << (Index(1) << 40), 1;
  BOOST_TEST(refused([&] { trajectory::state_sequence(order, counts); }) == "counts");
  MatrixR x = MatrixR::Zero(3, 2);
  BOOST_TEST(refused([&] { trajectory::resample(x, Index(1) << 40); }) == "n");
  const hmm::PreparedModel prepared(model);
  hmm::Workspace ws;
  BOOST_TEST(refused([&] { ws.reserve(prepared, Index(1) << 40); }) == "X");
  // sizes within the limit still work
  BOOST_CHECK_NO_THROW(hmm::sample(model, 100, rng, states, obs));
  BOOST_TEST(obs.rows() == 100);
}

BOOST_AUTO_TEST_CASE(frame_periods_outside_a_sane_range_are_refused_and_features_stay_finite) {
  const std::vector<std::vector<double>> w = {{1.0}, {-0.5, 0.0, 0.5}, {1.0, -2.0, 1.0}};
  for (double dt : {1e-300, 1e-10, 1e10, 0.0, -1.0, std::numeric_limits<double>::infinity()})
    BOOST_TEST(refused([&] { trajectory::DeltaWindows(w, dt); }) == "dt", "dt = " << dt);
  BOOST_CHECK_NO_THROW(trajectory::DeltaWindows(w, 1e-9));
  const trajectory::DeltaWindows tiny(w, 1e-9);
  MatrixR x(4, 1);
  x << 0.0, 1e300, -1e300, 0.0;
  BOOST_TEST(refused([&] { trajectory::dynamic_features(tiny, x); }) == "x");
}
