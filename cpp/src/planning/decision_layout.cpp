#include "psofnn/planning/decision_layout.hpp"

namespace psofnn {

namespace {

bool searched(ParameterKind kind, FnnSearch search) {
  if (search == FnnSearch::All) return true;
  if (search == FnnSearch::Membership) return kind != ParameterKind::Weight;
  return kind == ParameterKind::Gain || kind == ParameterKind::IntegralGain || kind == ParameterKind::LearningRate;
}

}  // namespace

int searched_parameters(const Controller& c, FnnSearch search) {
  int count = 0;
  for (const ParameterBlock& b : c.parameter_blocks()) {
    if (!searched(b.kind, search)) break;
    count += b.size();
  }
  return count;
}

ParameterBounds search_box(const Controller& c, const PlannerOptions& options) {
  ParameterBounds box = c.parameter_bounds();
  Eigen::Index first = 0;
  for (const ParameterBlock& b : c.parameter_blocks()) {
    auto lower = box.lower.segment(first, b.size());
    auto upper = box.upper.segment(first, b.size());
    if (b.kind == ParameterKind::Gain || b.kind == ParameterKind::IntegralGain) {
      lower.setZero();
      upper = (b.kind == ParameterKind::Gain ? options.gain_range : options.integral_range) * b.scale;
    } else if (b.kind == ParameterKind::Weight) {
      const Eigen::VectorXd centre = 0.5 * (lower + upper);
      const Eigen::VectorXd half = 0.5 * options.fnn_weight_range * (upper - lower);
      lower = centre - half;
      upper = centre + half;
    }
    first += b.size();
  }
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
