#include "psofnn/planning/decision_layout.hpp"

namespace psofnn {

int searched_parameters(const Controller& c, PlanMethod method, FnnSearch search, int dof) {
  const int total = static_cast<int>(c.parameters().size());
  if (!uses_fnn(method) || search == FnnSearch::All) return total;
  const auto& fnn = dynamic_cast<const FnnController&>(c);
  const int gains = 2 * dof + 1;
  return search == FnnSearch::Gains ? gains : gains + 2 * fnn.network().inputs() * fnn.network().rules();
}

ParameterBounds search_box(const Controller& c, const PlannerOptions& options, const Eigen::VectorXd& scale, int dof) {
  ParameterBounds box = c.parameter_bounds();
  const Eigen::Index gains = scale.size();
  box.lower.head(gains).setZero();
  box.upper.head(gains) = options.gain_range * scale;
  if (dynamic_cast<const Pid*>(&c) != nullptr) box.upper.segment(dof, dof) = options.integral_range * scale.segment(dof, dof);
  if (!uses_fnn(options.method)) return box;
  const auto& fnn = dynamic_cast<const FnnController&>(c);
  const Eigen::Index weights = fnn.network().rules() * fnn.network().outputs();
  const Eigen::Index first = box.lower.size() - weights;
  const Eigen::VectorXd centre = 0.5 * (box.lower + box.upper).segment(first, weights);
  const Eigen::VectorXd half = 0.5 * options.fnn_weight_range * (box.upper - box.lower).segment(first, weights);
  box.lower.segment(first, weights) = centre - half;
  box.upper.segment(first, weights) = centre + half;
  return box;
}

void unpack(const DecisionLayout& layout, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::VectorXd& p,
            Eigen::MatrixXd& interior) {
  p.head(layout.parameters) = x.head(layout.parameters);
  for (int r = 0; r < layout.interior_points; ++r) {
    for (int j = 0; j < layout.dof; ++j) interior(r, j) = x[layout.parameters + r * layout.dof + j];
  }
}

}  // namespace psofnn
