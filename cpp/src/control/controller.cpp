#include "psofnn/control/controller.hpp"

#include <cmath>
#include <string>

#include "psofnn/control/controller_spec.hpp"

namespace psofnn {

std::vector<std::string> Controller::parameter_names() const {
  std::vector<std::string> names;
  for (const ParameterBlock& b : parameter_blocks()) {
    if (b.rows == 0) names.push_back(b.name);
    for (int r = 0; r < b.rows; ++r) {
      const std::string row = b.name + "[" + std::to_string(r) + "]";
      if (b.columns == 0) names.push_back(row);
      for (int c = 0; c < b.columns; ++c) names.push_back(row + "[" + std::to_string(c) + "]");
    }
  }
  return names;
}

void Controller::check_parameters(const Eigen::Ref<const Eigen::VectorXd>& p, Eigen::Index nonnegative) const {
  const Eigen::Index size = parameters().size();
  if (p.size() != size) require_size(p.size(), size, "controller parameters");
  for (Eigen::Index i = 0; i < size; ++i) {
    if (!std::isfinite(p[i]) || (i < nonnegative && p[i] < 0.0)) {
      const std::string what = i < nonnegative ? "must be finite and >= 0" : "must be finite";
      require(false, "controller parameters[" + std::to_string(i) + "] (" + parameter_names()[i] + ")", what, p[i]);
    }
  }
}

ControllerSpec Controller::spec() const {
  throw FailureError("controller: not one of ControllerSpec's alternatives, so it cannot be described or written");
}

}  // namespace psofnn
