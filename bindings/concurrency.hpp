// Thread safety of the Python objects whose calls release the GIL. Every such call may run in many Python
// threads at once, so an object shares nothing mutable between calls without a lock:
//   - read-only calls (score, decode, solve, ...) take a shared lock on the object's parameters and borrow a
//     workspace from the object's pool (one per concurrent call; returned afterwards, so a serial loop reuses
//     one workspace and allocates nothing);
//   - calls that change the object (setters, fit, a controller's step) take the exclusive lock, so they
//     serialise with each other and with the readers;
//   - locks are only ever taken with the GIL released (so a thread holding the GIL never waits for a lock whose
//     holder waits for the GIL, e.g. in a progress callback);
//   - long compiled loops poll for Ctrl-C (core/interrupt.hpp): the binding's check takes the GIL briefly, at
//     most every 50 ms, and calls PyErr_CheckSignals.
#pragma once

#include <pybind11/pybind11.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <shared_mutex>
#include <utility>
#include <vector>

#include "hmmotion/core/interrupt.hpp"
#include "hmmotion/core/types.hpp"

namespace hmmotion::bind {

namespace py = pybind11;

/// Workspaces of type W lent to concurrent calls. `Slot::version` records which parameter version the
/// workspace was prepared for (the owner bumps its version on every change), so a stale one is re-prepared.
template <typename W>
class WorkspacePool {
 public:
  struct Slot {
    W ws;
    std::uint64_t version = ~std::uint64_t{0};  ///< the owner's version this workspace was prepared for
    Index prepared_len = -1;                    ///< longest sequence it was prepared for
  };
  /// A borrowed slot, returned to the pool when the lease ends.
  class Lease {
   public:
    Lease(WorkspacePool& pool, std::unique_ptr<Slot> slot) : pool_(&pool), slot_(std::move(slot)) {}
    Lease(Lease&&) = default;
    Lease(const Lease&) = delete;
    ~Lease() {
      if (slot_ && !discard_) pool_->give_back(std::move(slot_));
    }
    /// Free the workspace when the lease ends instead of keeping it idle (e.g. one grown very large).
    void discard() { discard_ = true; }
    Slot* operator->() const { return slot_.get(); }
    Slot& operator*() const { return *slot_; }

   private:
    WorkspacePool* pool_;
    std::unique_ptr<Slot> slot_;
    bool discard_ = false;
  };

  explicit WorkspacePool(size_t keep = 8) : keep_(keep) {}
  WorkspacePool(const WorkspacePool&) = delete;

  /// A free slot (or a new one when all are lent out). `make` builds a new workspace: W() by default.
  template <typename Make>
  Lease borrow(Make&& make) {
    {
      std::lock_guard<std::mutex> lk(m_);
      if (!free_.empty()) {
        std::unique_ptr<Slot> s = std::move(free_.back());
        free_.pop_back();
        return Lease(*this, std::move(s));
      }
    }
    return Lease(*this, std::unique_ptr<Slot>(new Slot{make()}));
  }
  Lease borrow() {
    return borrow([] { return W(); });
  }
  /// Drop every idle workspace (e.g. after the owner's structure changed).
  void clear() {
    std::lock_guard<std::mutex> lk(m_);
    free_.clear();
  }

 private:
  void give_back(std::unique_ptr<Slot> s) {
    std::lock_guard<std::mutex> lk(m_);
    if (free_.size() < keep_) free_.push_back(std::move(s));  // at most `keep` idle workspaces stay allocated
  }
  std::mutex m_;
  std::vector<std::unique_ptr<Slot>> free_;
  size_t keep_;
};

/// Run f() with the GIL released and a shared (reader) lock on `m`; returns f's result.
template <typename F>
auto read_locked(std::shared_mutex& m, F&& f) -> decltype(f()) {
  py::gil_scoped_release release;
  std::shared_lock<std::shared_mutex> lk(m);
  return f();
}

/// Run f() with the GIL released and the exclusive (writer) lock on `m`; returns f's result.
template <typename M, typename F>
auto write_locked(M& m, F&& f) -> decltype(f()) {
  py::gil_scoped_release release;
  std::unique_lock<M> lk(m);
  return f();
}

/// Ctrl-C for the compiled loops of one call: while alive (on the thread that released the GIL), long loops
/// polling hmmotion::poll_interrupt() get a check that takes the GIL at most every 50 ms and runs Python's
/// signal handlers; a pending KeyboardInterrupt (or any exception a handler raised) stops the loop with
/// hmmotion::Interrupted, which the module translates back into that Python exception.
class InterruptScope {
 public:
  InterruptScope() : scope_([this] { return check(); }) {}

 private:
  bool check() {
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < std::chrono::milliseconds(50)) return false;
    last_ = now;
    py::gil_scoped_acquire acquire;
    return PyErr_CheckSignals() != 0;  // the error indicator stays set for the translator
  }
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
  ScopedInterruptCheck scope_;
};

}  // namespace hmmotion::bind
