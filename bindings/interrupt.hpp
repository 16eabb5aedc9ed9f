#pragma once
// Long calls from Python: Ctrl-C between chunks of work, and a clear error when an object that is
// not thread-safe is used by two threads at once.
#include <pybind11/pybind11.h>

#include <functional>
#include <string>

#include "psofnn/control/control_loop.hpp"

namespace psofnn::python {

//! Raises the pending Python exception (KeyboardInterrupt for Ctrl-C) when a signal handler asks
//! for it. Needs the GIL.
inline void check_signals() {
  if (PyErr_CheckSignals() != 0) throw pybind11::error_already_set();
}

//! Longest wait between two looks for Ctrl-C by python_keep_going [ms]. Asked after every cycle,
//! it stops a run within this plus one cycle (docs/design.md: a cycle's cost is bounded).
constexpr int kSignalCheckIntervalMs = 20;

//! A keep-going hook for C++ code running without the GIL: false once Ctrl-C (a pending Python
//! signal) arrived; takes the GIL at most every kSignalCheckIntervalMs. Call it on the thread that
//! released the GIL.
std::function<bool()> python_keep_going();

//! loop.run(steps) with the GIL held, Ctrl-C looked for after every cycle (raised as
//! KeyboardInterrupt; the log keeps the cycles run). Returns the cycles run.
int run_interruptible(ControlLoop& loop, int steps);

//! Marks `object` busy for the guard's lifetime. A second thread using it meanwhile gets
//! RuntimeError("<what>: already in use by another thread; ...") instead of corrupting it.
class ExclusiveUse {
 public:
  ExclusiveUse(const void* object, const char* what);
  ~ExclusiveUse();
  ExclusiveUse(const ExclusiveUse&) = delete;
  ExclusiveUse& operator=(const ExclusiveUse&) = delete;

 private:
  const void* object_;
};

}  // namespace psofnn::python
