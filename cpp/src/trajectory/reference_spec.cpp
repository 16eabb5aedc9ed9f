#include "psofnn/trajectory/reference_spec.hpp"

namespace psofnn {

std::unique_ptr<Trajectory> make_reference(const ReferenceSpec& spec) {
  return std::visit([](const auto& s) { return make_reference(s); }, spec);
}

}  // namespace psofnn
