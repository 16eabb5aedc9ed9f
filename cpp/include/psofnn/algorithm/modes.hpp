#pragma once
//! Vibration modes of a flexible-joint robot (docs/design.md §5): the lowest elastic mode with the
//! motor sides held, which the ZVD reference is shaped for.
#include <Eigen/Core>

#include "psofnn/model/robot_model.hpp"

namespace psofnn {

//! Natural frequency and damping ratio of a vibration mode.
struct Mode {
  double frequency_hz = 0.0;   //!< undamped natural frequency [Hz]
  double damping_ratio = 0.0;  //!< [-]
};

//! Lowest elastic mode of `model` at q with the motor sides held: K phi = w^2 M(q) phi over the
//! flexible joints, damping ratio phi' D phi / (2 w phi' M phi). Throws InvalidInputError for a rigid model.
Mode first_mode(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& q);

}  // namespace psofnn
