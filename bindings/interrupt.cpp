#include "interrupt.hpp"

#include <algorithm>
#include <chrono>
#include <memory>
#include <mutex>
#include <unordered_set>

namespace py = pybind11;

namespace psofnn::python {

int run_interruptible(ControlLoop& loop, int steps) {
  bool interrupted = false;
  const int done = loop.run(steps, [&] {
    interrupted = PyErr_CheckSignals() != 0;
    return !interrupted;
  });
  if (interrupted) throw py::error_already_set();
  return done;
}

std::function<bool()> python_keep_going() {
  auto next_check = std::make_shared<std::chrono::steady_clock::time_point>();
  return [next_check] {
    const auto now = std::chrono::steady_clock::now();
    if (now < *next_check) return true;
    *next_check = now + std::chrono::milliseconds(kSignalCheckIntervalMs);
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() == 0) return true;
    PyErr_Clear();  // raised again as KeyboardInterrupt from the InterruptedError
    return false;
  };
}

namespace {
std::mutex busy_mutex;
std::unordered_set<const void*>& busy_objects() {
  static std::unordered_set<const void*> objects;
  return objects;
}
}  // namespace

ExclusiveUse::ExclusiveUse(const void* object, const char* what) : object_(object) {
  const std::lock_guard<std::mutex> lock(busy_mutex);
  if (!busy_objects().insert(object).second) {
    throw Error(std::string(what) +
                ": already in use (by another thread, or from inside its own callback); this object is not thread-safe: use one per thread");
  }
}

ExclusiveUse::~ExclusiveUse() {
  const std::lock_guard<std::mutex> lock(busy_mutex);
  busy_objects().erase(object_);
}

}  // namespace psofnn::python
