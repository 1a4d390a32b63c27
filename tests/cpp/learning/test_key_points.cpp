#define BOOST_TEST_MODULE learning_key_points
#include <boost/test/unit_test.hpp>

#include "hmmotion/core/error.hpp"
#include "hmmotion/learning/key_points.hpp"

using namespace hmmotion;
using namespace hmmotion::learning;

BOOST_AUTO_TEST_CASE(common_key_points_of_hand_made_sequences) {
  // [value, normalised time]: every sequence has the start (0), a middle point near 5 and the end (10); two of the
  // six also have an extra point near 2 at t = 0.2
  std::vector<MatrixR> seqs;
  for (int i = 0; i < 6; ++i) {
    const double e = 0.05 * (i - 2.5);
    if (i < 2) {
      MatrixR x(4, 2);
      x << 0 + e, 0, 2 + e, 0.2, 5 + e, 0.5 + 0.1 * e, 10 + e, 1;
      seqs.push_back(x);
    } else {
      MatrixR x(3, 2);
      x << 0 + e, 0, 5 + e, 0.5 + 0.1 * e, 10 + e, 1;
      seqs.push_back(x);
    }
  }
  SeqList views;
  for (const auto& x : seqs) views.push_back(as_seq(x));
  CommonKeyPointSettings st;
  const CommonKeyPointResult r = common_key_points(views, st);
  BOOST_TEST(r.model.n_states() == 4);
  BOOST_TEST_REQUIRE(r.common_states.size() == 3u);
  BOOST_TEST(r.points.rows() == 3);
  BOOST_TEST(std::abs(r.points(0, 0) - 0.0) < 0.1);
  BOOST_TEST(std::abs(r.points(1, 0) - 5.0) < 0.1);
  BOOST_TEST(std::abs(r.points(2, 0) - 10.0) < 0.1);
  BOOST_TEST(std::abs(r.points(1, 1) - 0.5) < 0.02);
  // the two sequences with the extra point visit a state the others skip
  BOOST_TEST(r.paths[0].size() == 4);
  BOOST_TEST(r.paths[0](1) != r.paths[0](2));
  for (size_t i = 1; i < r.history.size(); ++i) BOOST_TEST(r.history[i] >= r.history[i - 1] - 1e-8);
  // "almost every": a third of the sequences is enough, so the extra state is common too
  st.min_fraction = 1.0 / 3.0;
  const CommonKeyPointResult all = common_key_points(views, st);
  BOOST_TEST(all.common_states.size() == 4u);
  BOOST_TEST(std::abs(all.points(1, 0) - 1.9) < 1e-9);  // 2 + the mean offset of the two sequences that have it
  st.min_fraction = 0;
  BOOST_CHECK_THROW(common_key_points(views, st), InvalidArgument);
  BOOST_CHECK_THROW(common_key_points(SeqList{}, CommonKeyPointSettings{}), InvalidArgument);
}
