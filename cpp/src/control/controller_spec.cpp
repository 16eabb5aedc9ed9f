#include "psofnn/control/controller_spec.hpp"

namespace psofnn {

std::unique_ptr<Controller> make_controller(const ControllerSpec& spec, const RobotModel& nominal) {
  return std::visit([&](const auto& s) { return make_controller(s, nominal); }, spec);
}

}  // namespace psofnn
