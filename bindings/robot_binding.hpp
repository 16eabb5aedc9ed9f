#pragma once
// The Python Robot: an immutable RobotModel with its own kinematics and dynamics workspaces.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <memory>
#include <string>

#include "psofnn/algorithm/dynamics.hpp"
#include "psofnn/algorithm/kinematics.hpp"
#include "psofnn/model/robot_model.hpp"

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

using DoubleArray = pybind11::array_t<double, pybind11::array::c_style | pybind11::array::forcecast>;

//! A 1-D joint vector of length n from Python, checked for size and finiteness.
VectorJ joint_vector(const DoubleArray& array, int n, const std::string& name);

}  // namespace psofnn::python
