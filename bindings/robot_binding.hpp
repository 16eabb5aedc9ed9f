#pragma once
// The Python Robot: an immutable RobotModel with its own kinematics and dynamics workspaces.
#include <pybind11/pybind11.h>

#include <memory>

#include "psofnn/algorithm/dynamics.hpp"
#include "psofnn/algorithm/kinematics.hpp"
#include "psofnn/model/robot_model.hpp"
#include "numpy.hpp"

namespace psofnn::python {

class PyRobot {
 public:
  explicit PyRobot(RobotModel model)
      : model_(std::make_shared<const RobotModel>(std::move(model))),
        kinematics_(std::make_unique<Kinematics>(*model_)),
        dynamics_(std::make_unique<Dynamics>(*model_)) {}

  const RobotModel& model() const { return *model_; }
  Kinematics& kinematics() { return *kinematics_; }
  Dynamics& dynamics() { return *dynamics_; }

 private:
  std::shared_ptr<const RobotModel> model_;
  std::unique_ptr<Kinematics> kinematics_;
  std::unique_ptr<Dynamics> dynamics_;
};

//! The per-joint limits as Robot.limits names them, in its order.
inline const Field<JointLimits, double> kLimitFields[] = {
    {"q_min", &JointLimits::q_min},     {"q_max", &JointLimits::q_max},       {"qd_max", &JointLimits::qd_max},
    {"qdd_max", &JointLimits::qdd_max}, {"jerk_max", &JointLimits::jerk_max}, {"tau_max", &JointLimits::tau_max}};

}  // namespace psofnn::python
