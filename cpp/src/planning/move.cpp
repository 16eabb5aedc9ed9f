#include "psofnn/planning/move.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace psofnn {

namespace {

// Peak speed, acceleration and jerk of the quintic 10u^3 - 15u^4 + 6u^5 per unit travel and time.
constexpr double kQuinticPeakSpeed = 1.875;
constexpr double kQuinticPeakAcceleration = 5.773502691896258;
constexpr double kQuinticPeakJerk = 60.0;
// Head room of a drawn move's duration over the shortest within the limits (the shaped references
// and the transferred B-spline offsets move faster than the quintic).
constexpr double kDrawnDurationMargin = 1.25;

}  // namespace

void Move::validate(int dof, const std::string& where) const {
  const std::string prefix = where.empty() ? "" : where + ".";
  for (const auto& [q, name] : {std::pair{&q_start, "q_start"}, std::pair{&q_goal, "q_goal"}}) {
    require_size(q->size(), dof, prefix + name);
    require_finite(*q, prefix + name);
  }
  require(std::isfinite(duration) && duration > 0.0, prefix + "duration", "must be finite and > 0 s", duration);
}

void Move::validate(const RobotModel& model, const std::string& where) const {
  validate(model.dof(), where);
  const std::string prefix = where.empty() ? "" : where + ".";
  for (const auto& [q, name] : {std::pair{&q_start, "q_start"}, std::pair{&q_goal, "q_goal"}}) {
    for (int j = 0; j < model.dof(); ++j) {
      const JointLimits& l = model.links()[j].limits;
      require(!l.position_beyond((*q)[j]), prefix + name + "[" + std::to_string(j) + "]",
              "must lie within the joint limits [" + format_value(l.q_min) + ", " + format_value(l.q_max) + "] rad",
              (*q)[j]);
    }
  }
}

std::string Move::describe() const {
  return format_joints(q_start) + " -> " + format_joints(q_goal) + " rad in " + format_value(duration) + " s";
}

double shortest_quintic_duration(const RobotModel& model, const VectorJ& q_start, const VectorJ& q_goal) {
  double shortest = 0.0;
  for (int j = 0; j < model.dof(); ++j) {
    const JointLimits& l = model.links()[j].limits;
    const double travel = std::abs(q_goal[j] - q_start[j]);
    shortest = std::max({shortest, kQuinticPeakSpeed * travel / l.qd_max,
                         std::sqrt(kQuinticPeakAcceleration * travel / l.qdd_max),
                         std::cbrt(kQuinticPeakJerk * travel / l.jerk_max)});
  }
  return shortest;
}

Move draw_move(const RobotModel& model, const Move& nominal, double spread, std::mt19937_64& rng) {
  nominal.validate(model, "nominal move");
  require(std::isfinite(spread) && spread >= 0.0, "move_spread", "must be finite and >= 0 rad", spread);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int n = model.dof();
  Move m{VectorJ(n), VectorJ(n), nominal.duration};
  for (int j = 0; j < n; ++j) {
    const JointLimits& l = model.links()[j].limits;
    const double inset = 0.25 * spread;
    // Never narrower than the nominal move's own span, which lies within the limits.
    const double low = std::min(std::min(nominal.q_start[j], nominal.q_goal[j]),
                                std::max(l.q_min + inset, std::min(nominal.q_start[j], nominal.q_goal[j]) - spread));
    const double high = std::max(std::max(nominal.q_start[j], nominal.q_goal[j]),
                                 std::min(l.q_max - inset, std::max(nominal.q_start[j], nominal.q_goal[j]) + spread));
    m.q_start[j] = low + (high - low) * unit(rng);
    m.q_goal[j] = low + (high - low) * unit(rng);
  }
  m.duration = std::max(nominal.duration, kDrawnDurationMargin * shortest_quintic_duration(model, m.q_start, m.q_goal));
  return m;
}

}  // namespace psofnn
