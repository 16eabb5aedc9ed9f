#pragma once
//! Every controller the library builds, as one typed spec: a controller is its options. io reads
//! and writes a spec by visiting it, the planner produces one, make_controller builds it.
//! A new controller adds its header and source and one alternative here.
#include <memory>
#include <variant>

#include "psofnn/control/computed_torque.hpp"
#include "psofnn/control/fnn_controller.hpp"
#include "psofnn/control/pid.hpp"

namespace psofnn {

//! One controller's options (each alternative names itself by its kType).
struct ControllerSpec : std::variant<PidOptions, ComputedTorqueOptions, FnnControllerSpec> {
  using variant::variant;
};

//! The controller of `spec` on the nominal model; throws InvalidInputError for invalid options.
std::unique_ptr<Controller> make_controller(const ControllerSpec& spec, const RobotModel& nominal);

}  // namespace psofnn
