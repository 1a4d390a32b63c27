// Cancellation of long computations (Ctrl-C from Python, a deadline, a GUI's stop button). Long loops call
// poll_interrupt() at iteration boundaries (an EM iteration, an initialisation pass, one target of a batch);
// it runs the check installed on the calling thread by a ScopedInterruptCheck, if any, and throws Interrupted
// when the check says stop. A loop that stops this way leaves its caller's inputs as they were only where the
// caller worked on a copy (the Python bindings train on a copy and commit it on success).
#pragma once

#include <functional>
#include <stdexcept>

namespace hmmotion {

/// Thrown by poll_interrupt() when the installed check asks to stop.
class Interrupted : public std::runtime_error {
 public:
  Interrupted() : std::runtime_error("interrupted") {}
};

/// Installs `check` for the calling thread for the scope's lifetime (scopes nest; the innermost wins).
/// `check` returns true to stop; it is called from poll_interrupt() on this thread only.
class ScopedInterruptCheck {
 public:
  explicit ScopedInterruptCheck(std::function<bool()> check);
  ~ScopedInterruptCheck();
  ScopedInterruptCheck(const ScopedInterruptCheck&) = delete;
  ScopedInterruptCheck& operator=(const ScopedInterruptCheck&) = delete;

 private:
  std::function<bool()> check_;
  const std::function<bool()>* previous_;
};

/// Throws Interrupted if a check is installed on this thread and returns true. Costs a thread-local load when
/// none is installed. Call it between iterations, never inside per-frame loops.
void poll_interrupt();

}  // namespace hmmotion
