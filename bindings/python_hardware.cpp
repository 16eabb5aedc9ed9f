#include "python_hardware.hpp"

#include <pybind11/numpy.h>

#include <string>
#include <utility>

#include "numpy.hpp"
#include "psofnn/io/remote_hardware.hpp"

namespace py = pybind11;

namespace psofnn::python {

namespace {
// `values` as dof numbers (NaN and inf kept: they are a failed encoder's values, for the supervisor).
VectorJ reply_values(const py::handle& values, int n, const std::string& what) {
  return joint_values(py::cast<DoubleArray>(values), n, what);
}

// A reply of `count` items.
py::tuple reply(const py::object& result, std::size_t count, const std::string& what) {
  if (!py::isinstance<py::tuple>(result) && !py::isinstance<py::list>(result)) {
    throw InvalidInputError(what + ": must return a tuple of " + std::to_string(count) + ", got " +
                            std::string(py::str(py::type::of(result).attr("__name__"))));
  }
  py::tuple items = py::tuple(result);
  if (items.size() != count) {
    throw InvalidInputError(what + ": must return a tuple of " + std::to_string(count) + ", got " +
                            std::to_string(items.size()) + " items");
  }
  return items;
}
}  // namespace

PythonHardware::PythonHardware(py::object robot, const RobotModel& model)
    : robot_(std::move(robot)), n_(model.dof()), dynamics_(model),
      q_(VectorJ::Zero(n_)), qd_(VectorJ::Zero(n_)), theta_(VectorJ::Zero(n_)) {
  for (const char* method : {"reset", "read", "write", "state"}) {
    if (!py::hasattr(robot_, method) || !PyCallable_Check(robot_.attr(method).ptr())) {
      throw InvalidInputError(std::string("hardware: must have a method ") + method +
                              "() (reset, read, write, state: docs/tutorial.md)");
    }
  }
}

template <typename F>
void PythonHardware::guarded(F&& f) noexcept {
  if (error_) return;
  try {
    f();
  } catch (py::error_already_set& e) {
    error_.emplace(std::move(e));
  } catch (const std::exception& e) {  // a bad reply: kept as the ValueError it is
    PyErr_SetString(PyExc_ValueError, e.what());
    error_.emplace();
  }
}

void PythonHardware::reset(const VectorJ& q_start, VectorJ& q, VectorJ& theta) {
  error_.reset();
  const py::tuple items = reply(robot_.attr("reset")(to_array(q_start)), 2, "hardware.reset");
  q = reply_values(items[0], n_, "hardware.reset: q");
  theta = reply_values(items[1], n_, "hardware.reset: theta");
  q_ = q;
  theta_ = theta;
  qd_.setZero();
}

void PythonHardware::read(double t, EncoderSample& sample) noexcept {
  sample.link_arrived.setConstant(false);
  sample.motor_arrived.setConstant(false);
  guarded([&] {
    const py::tuple items = reply(robot_.attr("read")(t), 2, "hardware.read");
    if (!items[0].is_none()) {
      sample.q = reply_values(items[0], n_, "hardware.read: q");
      sample.link_arrived.setConstant(true);
    }
    if (!items[1].is_none()) {
      sample.theta = reply_values(items[1], n_, "hardware.read: theta");
      sample.motor_arrived.setConstant(true);
    }
  });
}

HardwareStatus PythonHardware::write(double t, double period, const HardwareCommand& command) noexcept {
  guarded([&] {
    py::array_t<bool> brake(n_);
    for (int j = 0; j < n_; ++j) brake.mutable_at(j) = command.brake[j];
    robot_.attr("write")(t, period, to_array(command.tau), brake);
  });
  return error_ ? HardwareStatus::Diverged : HardwareStatus::Ok;
}

void PythonHardware::record(LoopLog& log, int k) noexcept {
  guarded([&] {
    const py::tuple items = reply(robot_.attr("state")(), 3, "hardware.state");
    q_ = reply_values(items[0], n_, "hardware.state: q");
    qd_ = reply_values(items[1], n_, "hardware.state: qd");
    theta_ = reply_values(items[2], n_, "hardware.state: theta");
  });
  log.q.row(k) = q_.transpose();
  log.qd.row(k) = qd_.transpose();
  log.theta.row(k) = theta_.transpose();
  record_placements(dynamics_, q_, log, k);
}

void raise_hardware_error(ControlLoop& loop) {
  if (auto* python = dynamic_cast<PythonHardware*>(&loop.hardware())) python->raise_pending();
}

void PythonHardware::raise_pending() {
  if (!error_) return;
  py::error_already_set e = std::move(*error_);
  error_.reset();
  throw e;
}

std::unique_ptr<Hardware> hardware_from(const py::object& hardware, const RobotModel& model, double timeout) {
  if (py::isinstance<py::str>(hardware)) {
    return std::make_unique<io::RemoteHardware>(
        model, io::open_transport(hardware.cast<std::string>(), io::TransportRole::Loop, "hardware"), timeout);
  }
  return std::make_unique<PythonHardware>(hardware, model);
}

}  // namespace psofnn::python
