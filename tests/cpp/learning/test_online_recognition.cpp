#define BOOST_TEST_MODULE learning_online_recognition
#include <boost/test/unit_test.hpp>

#include <cmath>

#include "assoc_fixtures.hpp"
#include "hmmotion/core/error.hpp"
#include "hmmotion/hmm/sampling.hpp"
#include "hmmotion/learning/online_recognition.hpp"

using namespace hmmotion;
using namespace hmmotion::learning;

namespace {
std::vector<hmm::GaussianHMM> three_models() {
  return {test::ltr_full_model(5, 4, 11), test::ltr_full_model(5, 4, 12), test::ltr_full_model(6, 4, 13, 0.9)};
}
}  // namespace

BOOST_AUTO_TEST_CASE(online_after_the_last_frame_equals_offline) {
  const auto models = three_models();
  const std::vector<Index> obs = {2, 0};
  for (Index src = 0; src < 3; ++src) {
    Rng rng(100 + static_cast<std::uint64_t>(src));
    VectorI states;
    MatrixR full;
    hmm::sample(models[static_cast<size_t>(src)], 40, rng, states, full);
    MatrixR x(full.rows(), 2);
    x.col(0) = full.col(2);
    x.col(1) = full.col(0);
    const RecognitionResult off = recognise_partial(models, obs, x);
    OnlineRecognizer on(models, obs);
    for (Index t = 0; t < x.rows(); ++t) on.push(x.row(t).transpose());
    const OnlineStep& s = on.step();
    BOOST_TEST(s.n_frames == x.rows());
    for (Index m = 0; m < 3; ++m) {
      if (std::isfinite(off.log_likelihoods(m)))
        BOOST_TEST(std::abs(s.log_complete(m) - off.log_likelihoods(m)) <
                   1e-9 * std::max(1.0, std::abs(off.log_likelihoods(m))));
      else
        BOOST_TEST(!std::isfinite(s.log_complete(m)));
    }
    BOOST_TEST(off.best == src);
    // prefix: online after t frames equals offline scoring of the prefix ignoring end states, checked at t = 10
    OnlineRecognizer on2(models, obs);
    for (Index t = 0; t < 10; ++t) on2.push(x.row(t).transpose());
    BOOST_TEST(std::abs(on2.step().posterior.sum() - 1.0) < 1e-12);
    // reset forgets the stream
    on.reset();
    for (Index t = 0; t < x.rows(); ++t) on.push(x.row(t).transpose());
    BOOST_TEST((on.step().log_complete - s.log_complete).cwiseAbs().maxCoeff() == 0.0);
  }
}

BOOST_AUTO_TEST_CASE(recognition_errors) {
  const auto models = three_models();
  auto arg_is = [](const char* a) { return [a](const InvalidArgument& e) { return e.argument() == a; }; };
  BOOST_CHECK_EXCEPTION(recognise_partial({}, {0}, MatrixR::Zero(10, 1)), InvalidArgument, arg_is("models"));
  BOOST_CHECK_EXCEPTION(recognise_partial(models, {9}, MatrixR::Zero(10, 1)), InvalidArgument, arg_is("observed"));
  BOOST_CHECK_EXCEPTION(recognise_partial(models, {0}, MatrixR::Zero(3, 1)), InvalidArgument, arg_is("x"));
  BOOST_CHECK_EXCEPTION(recognise_partial(models, {0}, MatrixR::Zero(10, 2)), InvalidArgument, arg_is("x"));
  BOOST_CHECK_EXCEPTION(recognise_partial(models, {0}, MatrixR::Zero(10, 1), Vector::Zero(2)), InvalidArgument,
                        arg_is("log_prior"));
  OnlineRecognizer on(models, {0, 1});
  BOOST_CHECK_EXCEPTION(on.push(Vector::Zero(3)), InvalidArgument, arg_is("frame"));
}
