#pragma once
//! Every reference the library builds, as one typed spec: io reads and writes a spec by visiting it,
//! the planner produces one, make_reference builds it. A new reference adds its header and source
//! and one alternative here.
#include <memory>
#include <variant>

#include "psofnn/trajectory/bspline.hpp"
#include "psofnn/trajectory/quintic.hpp"
#include "psofnn/trajectory/scurve.hpp"
#include "psofnn/trajectory/shaped.hpp"

namespace psofnn {

//! One reference's spec (each alternative names itself by its kType).
struct ReferenceSpec : std::variant<QuinticSpec, BSplineSpec, SCurveSpec, ShapedSpec> {
  using variant::variant;
};

//! The reference of `spec`; throws InvalidInputError for an invalid one.
std::unique_ptr<Trajectory> make_reference(const ReferenceSpec& spec);

}  // namespace psofnn
