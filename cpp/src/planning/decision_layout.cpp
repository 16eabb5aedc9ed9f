#include "psofnn/planning/decision_layout.hpp"

#include <algorithm>
#include <cmath>

namespace psofnn {

namespace {

// The learning rate's box: [0, kLearningRateRange x its default], at least [0, kLearningRateFloor]
// (the default is often 0: no learning).
constexpr double kLearningRateRange = 4.0;
constexpr double kLearningRateFloor = 0.1;
// The least half-width of an interior point's box, for a joint that does not move [rad].
constexpr double kMinInteriorRange = 0.01;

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

namespace {

struct Box {
  Eigen::VectorXd lower, upper;
};

// The box of every entry of c's parameters(), sized per kind from its block's scale.
Box parameter_box(const Controller& c, const PlannerOptions& options) {
  const Eigen::VectorXd& p = c.parameters();
  Box box{Eigen::VectorXd(p.size()), Eigen::VectorXd(p.size())};
  constexpr double kWidthFactor = kMembershipReach * kMembershipReach;
  Eigen::Index first = 0;
  for (const ParameterBlock& b : c.parameter_blocks()) {
    auto lower = box.lower.segment(first, b.size());
    auto upper = box.upper.segment(first, b.size());
    const auto value = p.segment(first, b.size());
    switch (b.kind) {
      case ParameterKind::Gain:
      case ParameterKind::IntegralGain:
        lower.setZero();
        upper = (b.kind == ParameterKind::Gain ? options.gain_range : options.integral_range) * b.scale;
        break;
      case ParameterKind::LearningRate:
        lower.setZero();
        upper = (kLearningRateRange * value).cwiseMax(kLearningRateFloor);
        break;
      case ParameterKind::Centre:
        lower = value - kMembershipReach * b.scale;
        upper = value + kMembershipReach * b.scale;
        break;
      case ParameterKind::Width:
        lower = (value / kWidthFactor).cwiseMax(b.scale);
        upper = kWidthFactor * value;
        break;
      case ParameterKind::Weight:
        upper = options.fnn_weight_range * b.scale;
        lower = -upper;
        break;
    }
    first += b.size();
  }
  return box;
}

}  // namespace

SearchSpace search_space(const Controller& c, const DecisionLayout& layout, const Eigen::VectorXd& q0,
                         const Eigen::VectorXd& qf, const Eigen::MatrixXd& quintic_interior,
                         const PlannerOptions& options) {
  const Box bounds = parameter_box(c, options);
  const std::vector<std::string> names = c.parameter_names();
  const int size = layout.size(), na = layout.parameters, n = layout.dof;
  SearchSpace s{Eigen::VectorXd(size), Eigen::VectorXd(size), Eigen::VectorXd(size), {}};
  s.lower.head(na) = bounds.lower.head(na);
  s.upper.head(na) = bounds.upper.head(na);
  s.guess.head(na) = c.parameters().head(na).cwiseMax(bounds.lower.head(na)).cwiseMin(bounds.upper.head(na));
  s.names.assign(names.begin(), names.begin() + na);
  for (int r = 0; r < layout.interior_points; ++r) {
    for (int j = 0; j < n; ++j) {
      const double range = std::max(options.interior_range * std::abs(qf[j] - q0[j]), kMinInteriorRange);
      const int i = na + r * n + j;
      s.guess[i] = quintic_interior(r, j);
      s.lower[i] = s.guess[i] - range;
      s.upper[i] = s.guess[i] + range;
      s.names.push_back("interior[" + std::to_string(r) + "][" + std::to_string(j) + "]");
    }
  }
  return s;
}

void unpack(const DecisionLayout& layout, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::VectorXd& p,
            Eigen::MatrixXd& interior) {
  p.head(layout.parameters) = x.head(layout.parameters);
  for (int r = 0; r < layout.interior_points; ++r) {
    for (int j = 0; j < layout.dof; ++j) interior(r, j) = x[layout.parameters + r * layout.dof + j];
  }
}

}  // namespace psofnn
