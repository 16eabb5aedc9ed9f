#pragma once
//! The control loop's preallocated record of a run.
#include <cstdint>

#include "psofnn/common.hpp"
#include "psofnn/control/fault.hpp"

namespace psofnn {

//! Preallocated record of a run, one row per control cycle (row k at t = k period, before the
//! cycle's plant step). Matrices are row-major so each row is one cycle.
struct LoopLog {
  using Rows = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  //! Rows sized capacity x columns, everything zero, size 0.
  LoopLog(int dof, int capacity, double period);

  int dof = 0;              //!< joints
  int size = 0;             //!< rows filled so far
  double period = 0.0;      //!< control period [s]
  Eigen::VectorXd t;        //!< cycle time [s]
  Rows q_ref;               //!< reference link angles [rad]
  Rows qd_ref;              //!< reference speeds [rad/s]
  Rows q;                   //!< true link angles [rad]
  Rows qd;                  //!< true link speeds [rad/s]
  Rows theta;               //!< true motor angles [rad]
  Rows tau;                 //!< torque sent to the actuators [N m]
  Rows tool;                //!< tool point in the base frame (x, y, z) [m]
  Rows links;               //!< origins of link frames 1..dof, (x, y, z) per link [m]
  Eigen::Matrix<std::int32_t, Eigen::Dynamic, 1> faults;  //!< FaultCode bits detected in the cycle
  FaultCode first_fault = FaultCode::None;  //!< the fault that sent the loop to its safe state
  int fault_cycle = -1;     //!< its cycle, -1 when none

  int capacity() const { return static_cast<int>(t.size()); }
  void clear();
  //! Bytes a log of `capacity` rows of a `dof`-joint loop holds.
  static double bytes(int dof, int capacity);
};

}  // namespace psofnn
