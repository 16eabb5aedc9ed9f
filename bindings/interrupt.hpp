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

//! A keep-going hook for C++ code running without the GIL: false once Ctrl-C (a pending Python
//! signal) arrived; takes the GIL at most every 50 ms. Call it on the thread that released the GIL.
std::function<bool()> python_keep_going();

//! Cycles between two looks for Ctrl-C (about 10 ms of simulation).
constexpr int kCyclesPerSignalCheck = 1000;

//! loop.run(steps) in chunks with Ctrl-C checked between them; without the GIL while a chunk runs
//! when release_gil (the loop must then be owned by the caller alone). Returns the cycles run.
int run_interruptible(ControlLoop& loop, int steps, bool release_gil);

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
