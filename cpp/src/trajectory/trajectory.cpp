#include "psofnn/trajectory/trajectory.hpp"

#include "psofnn/trajectory/reference_spec.hpp"

namespace psofnn {

ReferenceSpec Trajectory::spec() const {
  throw FailureError("reference: not one of ReferenceSpec's alternatives, so it cannot be described or written");
}

}  // namespace psofnn
