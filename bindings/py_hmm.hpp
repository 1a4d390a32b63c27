// The compiled HMM object shared by the binding files (bind_hmm.cpp defines the Python class HMMModel;
// bind_learning.cpp takes it as an argument).
#pragma once

#include <pybind11/pybind11.h>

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

/// Baum-Welch settings from the Python arguments (params: letters of "stmc"; callback: None or f(it, ll) -> bool).
inline hmm::TrainSettings settings_from(int n_iter, double tol, const std::string& algo, const std::string& params,
                                 const pybind11::object& callback) {
  hmm::TrainSettings st;
  st.n_iter = n_iter;
  st.tol = tol;
  st.algorithm = algorithm_from(algo);
  for (char c : params)
    HMMOTION_CHECK_ARG(std::string("stmc").find(c) != std::string::npos, "params",
                       "expected letters from \"stmc\", got '", std::string(1, c), "'");
  st.update_startprob = params.find('s') != std::string::npos;
  st.update_transmat = params.find('t') != std::string::npos;
  st.update_means = params.find('m') != std::string::npos;
  st.update_covars = params.find('c') != std::string::npos;
  if (!callback.is_none())
    st.progress = [&callback](int it, double ll) {
      pybind11::gil_scoped_acquire acquire;
      pybind11::object r = callback(it, ll);
      return r.is_none() || r.cast<bool>();
    };
  return st;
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
