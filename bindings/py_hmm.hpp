// The compiled HMM object shared by the binding files (bind_hmm.cpp defines the Python class HMMModel;
// bind_learning.cpp takes it as an argument).
#pragma once

#include <pybind11/pybind11.h>

#include <cstdint>
#include <mutex>
#include <shared_mutex>
#include <string>

#include "concurrency.hpp"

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

/// "auto" / "reference" / "scalar" / "avx2" (hmm/kernels.hpp); Avx2 checked against the CPU here, so the error
/// comes before any work.
inline hmm::Kernels kernels_from(const std::string& s) {
  const hmm::Kernels k = hmm::kernels_from_string(s, "kernels");
  hmm::use_avx2(k);
  return k;
}

/// Baum-Welch settings from the Python arguments (params: letters of "stmc"; callback: None or f(it, ll) -> bool).
inline hmm::TrainSettings settings_from(int n_iter, double tol, const std::string& algo, const std::string& params,
                                        const pybind11::object& callback, const std::string& kernels = "auto") {
  hmm::TrainSettings st;
  st.n_iter = n_iter;
  st.tol = tol;
  st.algorithm = algorithm_from(algo);
  st.kernels = kernels_from(kernels);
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

/// A model shared by any number of Python threads (bindings/concurrency.hpp): the parameters under a
/// reader/writer lock, one PreparedModel (the derived values, stamped with the model's version and re-prepared by
/// the first read-only call after a change) shared by the concurrent read-only calls, one scratch workspace per
/// concurrent call from a pool, training serialised and done on a copy that is committed only when it finishes (so
/// an interrupted or failed fit leaves the model as it was). Every change of `model` goes through update, assign or
/// commit_unlocked_gil, which touch() it (a new version), so `prepared` is never used stale (it would throw).
struct PyHMM {
  hmm::GaussianHMM model;              ///< guarded by mtx
  mutable std::shared_mutex mtx;       ///< shared: reading the model; exclusive: changing it
  std::mutex train_mtx;                ///< one training at a time (it owns train_ws)
  hmm::TrainWorkspace train_ws;        ///< training scratch, under train_mtx
  WorkspacePool<hmm::Workspace> pool;  ///< scratch of the read-only calls (any slot serves any model version)
  std::mutex prepared_mtx;             ///< guards re-preparing `prepared` (readers share the model's lock)
  hmm::PreparedModel prepared;         ///< model's derived values; read-only between two changes of model

  /// Workspaces whose per-frame buffers exceed this are freed after the call instead of kept idle.
  static constexpr double kKeepBytes = 64.0 * (1 << 20);

  /// f(const model&, const PreparedModel&, Workspace&) with the GIL released and the shared lock held; for
  /// sequences up to `max_len` frames (the passes grow the workspace to each sequence themselves).
  template <typename F>
  auto with_workspace(Index max_len, F&& f) {
    return read_locked(mtx, [&] {
      {
        // the model cannot change while the shared lock is held, so once prepared for its version, `prepared` is
        // only read until the last reader is gone (a writer waits for it)
        std::lock_guard<std::mutex> lk(prepared_mtx);
        if (prepared.version() != model.version()) prepared.prepare(model);
      }
      auto lease = pool.borrow();
      const double bytes = 8.0 * 8.0 * static_cast<double>(max_len) * static_cast<double>(model.n_states());
      if (bytes > kKeepBytes) lease.discard();
      return f(static_cast<const hmm::GaussianHMM&>(model), static_cast<const hmm::PreparedModel&>(prepared),
               lease->ws);
    });
  }
  /// f(const model&) with the GIL released and the shared lock held.
  template <typename F>
  auto read(F&& f) const {
    return read_locked(mtx, [&] { return f(static_cast<const hmm::GaussianHMM&>(model)); });
  }
  /// A copy of the model (for callers that hand it to C++ code outside the lock).
  hmm::GaussianHMM snapshot() const {
    return read([](const hmm::GaussianHMM& m) { return m; });
  }
  /// Set parameters through a validated copy, so a bad value leaves the model untouched. `f` must not touch
  /// Python objects (it runs without the GIL).
  template <typename F>
  void update(F&& f) {
    write_locked(mtx, [&] {
      hmm::GaussianHMM copy = model;
      f(copy);
      copy.validate();
      model = std::move(copy);
      model.touch();
    });
  }
  /// Replace the model (no validation: for trusted results such as a marginal or a loaded file).
  void assign(hmm::GaussianHMM m) {
    write_locked(mtx, [&] {
      model = std::move(m);
      model.touch();
    });
  }
  /// Free the training workspace if it grew past kKeepBytes (a long sequence), so a fitted model does not keep
  /// its training buffers. Under train_mtx.
  void trim_train_ws() {
    if (8.0 * 8.0 * static_cast<double>(train_ws.fb.log_b.size()) > kKeepBytes) train_ws = hmm::TrainWorkspace{};
  }
  /// For callers that already released the GIL and hold train_mtx: a copy of the model, and its replacement.
  hmm::GaussianHMM snapshot_unlocked_gil() const {
    std::shared_lock<std::shared_mutex> lk(mtx);
    return model;
  }
  void commit_unlocked_gil(hmm::GaussianHMM m) {
    std::unique_lock<std::shared_mutex> lk(mtx);
    model = std::move(m);
    model.touch();
  }
  /// Training: f(GaussianHMM& copy, TrainWorkspace&) with the GIL released, Ctrl-C polled, one training at a
  /// time per model; the copy replaces the model when f returns (not when it throws).
  template <typename F>
  auto train(F&& f) {
    py::gil_scoped_release release;
    InterruptScope interrupt;
    std::lock_guard<std::mutex> one_training(train_mtx);
    hmm::GaussianHMM copy = snapshot_unlocked_gil();
    struct Trim {  // also when f throws
      PyHMM& p;
      ~Trim() { p.trim_train_ws(); }
    } trim{*this};
    auto r = f(copy, train_ws);
    commit_unlocked_gil(std::move(copy));
    return r;
  }
};

}  // namespace hmmotion::bind
