#pragma once
//! A run recorded outside the loop (another simulator, a robot) as a LoopLog, so that its metrics
//! are the library's own: the tool point and the link origins follow from the model's kinematics.
#include "psofnn/control/log.hpp"
#include "psofnn/model/robot_model.hpp"

namespace psofnn {

//! One row per cycle (row k at t = k period), one column per joint.
struct RecordedRun {
  double period = 1e-3;  //!< control period [s]
  LoopLog::Rows q_ref;   //!< reference link angles [rad]
  LoopLog::Rows q;       //!< link angles [rad]
  LoopLog::Rows qd;      //!< link speeds [rad/s]
  LoopLog::Rows tau;     //!< actuator torques [N m]
  LoopLog::Rows qd_ref;  //!< reference speeds [rad/s]; empty: zeros
  LoopLog::Rows theta;   //!< motor angles [rad]; empty: zeros (a rigid arm has none of its own)

  //! InvalidInputError naming the field and the value: a period that is not finite and > 0, no
  //! rows or more than a log holds, a shape other than q's rows x dof, a value that is not finite.
  void validate(int dof) const;
};

//! The run as the log of a loop on `model`'s arm that never faulted (validates `run` first).
LoopLog make_log(const RobotModel& model, const RecordedRun& run);

}  // namespace psofnn
