// The compiled HMM object shared by the binding files (bind_hmm.cpp defines the Python class HMMModel;
// bind_learning.cpp takes it as an argument).
#pragma once

#include <string>

#include "hmmotion/core/error.hpp"
#include "hmmotion/hmm/baum_welch.hpp"
#include "hmmotion/hmm/forward_backward.hpp"
#include "hmmotion/hmm/model.hpp"

namespace hmmotion::bind {

inline hmm::Algorithm algorithm_from(const std::string& s) {
  if (s == "scaling" || s == "scaled") return hmm::Algorithm::Scaled;
  if (s == "log") return hmm::Algorithm::Log;
  throw InvalidArgument("algorithm", "expected \"scaling\" or \"log\", got \"" + s + "\"");
}

/// A model with its own workspace; the workspace is re-prepared lazily after any parameter change.
struct PyHMM {
  hmm::GaussianHMM model;
  hmm::TrainWorkspace ws;
  bool dirty = true;

  hmm::Workspace& fb(Index max_len) {
    if (dirty) {
      ws.fb.prepare(model, max_len);
      dirty = false;
    }
    return ws.fb;
  }
  // set one parameter through a validated copy, so a bad value leaves the model untouched
  template <typename F>
  void update(F&& f) {
    hmm::GaussianHMM copy = model;
    f(copy);
    copy.validate();
    model = std::move(copy);
    dirty = true;
  }
};

}  // namespace hmmotion::bind
