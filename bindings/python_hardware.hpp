#pragma once
// A robot written in Python behind the loop's Hardware boundary, so that a user's own robot or
// simulator runs under the library's speed filter and safety supervisor without C++.
#include <pybind11/pybind11.h>

#include <memory>
#include <optional>

#include "psofnn/algorithm/dynamics.hpp"
#include "psofnn/control/control_loop.hpp"
#include "psofnn/control/hardware.hpp"
#include "psofnn/model/robot_model.hpp"

namespace psofnn::python {

//! The object's methods (docs/tutorial.md, "Your own robot"):
//!   reset(q_start) -> (q, theta)       the run starts at rest at q_start [rad]
//!   read(t) -> (q, theta)              the encoders at t [s]: dof values each, NaN for a failed value,
//!                                      None when that encoder set delivered nothing
//!   write(t, period, tau, brake)       applies tau [N m] for period [s]; brake: bool per joint
//!   state() -> (q, qd, theta)          the robot at the last read, for the log
//! The loop's contract holds: read() and write() never throw. What the object raises, or a reply of
//! the wrong shape, makes the cycle's values missing (the supervisor faults) and every later write
//! fail (the loop halts); it is kept for pending_error(), which the binding raises when the step or
//! run returns. Each call takes Python's allocations: step() is allocation-free only in C++.
class PythonHardware final : public Hardware {
 public:
  PythonHardware(pybind11::object robot, const RobotModel& model);
  int dof() const override { return n_; }
  void reset(const VectorJ& q_start, VectorJ& q, VectorJ& theta) override;
  void read(double t, EncoderSample& sample) noexcept override;
  HardwareStatus write(double t, double period, const HardwareCommand& command) noexcept override;
  void record(LoopLog& log, int k) noexcept override;

  bool failed() const { return error_.has_value(); }
  //! Raises what the object raised first (its own exception, or ValueError for a bad reply) and
  //! forgets it; nothing when nothing went wrong.
  void raise_pending();

 private:
  template <typename F>
  void guarded(F&& f) noexcept;

  pybind11::object robot_;
  int n_;
  Dynamics dynamics_;  // tool point and link origins at the recorded q
  VectorJ q_, qd_, theta_;
  std::optional<pybind11::error_already_set> error_;
};

//! What a Python hardware object raised in the loop's last call, raised now (nothing for another robot).
void raise_hardware_error(ControlLoop& loop);

//! The robot a binding's hardware= names: an endpoint string ("udp:HOST:PORT", "shm:NAME") for a
//! robot in another process (each request waiting up to `timeout` [s]), else a Python robot object.
std::unique_ptr<Hardware> hardware_from(const pybind11::object& hardware, const RobotModel& model, double timeout);

}  // namespace psofnn::python
