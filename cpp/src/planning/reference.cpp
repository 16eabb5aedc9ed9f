#include "reference.hpp"

#include <cmath>
#include <vector>

namespace psofnn::planning_detail {

std::unique_ptr<Trajectory> quintic(const Eigen::VectorXd& q0, const Eigen::VectorXd& qf, double duration) {
  return std::make_unique<QuinticTrajectory>(q0, qf, duration);
}

std::unique_ptr<Trajectory> bspline(const Eigen::VectorXd& q0, const Eigen::VectorXd& qf, double duration,
                                    const Eigen::MatrixXd& interior) {
  return std::make_unique<BSplineTrajectory>(q0, qf, duration, interior);
}

std::unique_ptr<Trajectory> scurve(const RobotModel& model, const Eigen::VectorXd& q0, const Eigen::VectorXd& qf,
                                   double duration) {
  return std::make_unique<SCurveTrajectory>(q0, qf, model.limit(&JointLimits::qd_max),
                                            model.limit(&JointLimits::qdd_max), model.limit(&JointLimits::jerk_max),
                                            duration);
}

std::unique_ptr<Trajectory> shaped(const Eigen::VectorXd& q0, const Eigen::VectorXd& qf, double duration,
                                   const Mode& mode, Shaper shaper) {
  const double delay = shaper_impulses(shaper, mode.frequency_hz, mode.damping_ratio).times.back();
  require(duration > delay, "duration",
          "must exceed the " + to_string(shaper) + " shaper's delay " + format_value(delay) + " s of the first mode",
          duration);
  return std::make_unique<ShapedTrajectory>(QuinticTrajectory(q0, qf, duration - delay), mode.frequency_hz,
                                            mode.damping_ratio, shaper);
}

Mode robust_mode(const RobotModel& model, const Eigen::VectorXd& qf, const Interval& payloads) {
  Mode mean;
  for (const double mass : {payloads.min, payloads.max}) {
    const Mode m = first_mode(mass > 0.0 ? model.with_tool_payload(mass) : model, qf);
    mean.frequency_hz += 0.5 * m.frequency_hz;
    mean.damping_ratio += 0.5 * m.damping_ratio;
  }
  return mean;
}

std::unique_ptr<Trajectory> method_reference(const RobotModel& model, ReferenceKind kind, const Eigen::VectorXd& q0,
                                             const Eigen::VectorXd& qf, double duration,
                                             const Eigen::MatrixXd& interior, const Interval& payloads) {
  switch (kind) {
    case ReferenceKind::BSpline: return bspline(q0, qf, duration, interior);
    case ReferenceKind::SCurve: return scurve(model, q0, qf, duration);
    case ReferenceKind::Zvd: return shaped(q0, qf, duration, first_mode(model, qf), Shaper::Zvd);
    case ReferenceKind::Ei: return shaped(q0, qf, duration, robust_mode(model, qf, payloads), Shaper::Ei);
    case ReferenceKind::Quintic: break;
  }
  return quintic(q0, qf, duration);
}

Eigen::VectorXd travel_scale(const Eigen::VectorXd& q0, const Eigen::VectorXd& qf, const Move& move) {
  // Below this planned travel a ratio would blow the offsets up [rad or m].
  constexpr double kStill = 1e-6;
  Eigen::VectorXd scale = Eigen::VectorXd::Ones(q0.size());
  for (Eigen::Index j = 0; j < q0.size(); ++j) {
    const double travel = qf[j] - q0[j];
    if (std::abs(travel) > kStill) scale[j] = (move.q_goal[j] - move.q_start[j]) / travel;
  }
  return scale;
}

void transfer_interior(const Eigen::MatrixXd& interior, const Eigen::MatrixXd& planned_quintic,
                       const Eigen::MatrixXd& move_quintic, const Eigen::VectorXd& scale, Eigen::MatrixXd& out) {
  // Written so that the planned move itself (equal quintics, scale 1) gives `interior` bit for bit.
  for (Eigen::Index j = 0; j < out.cols(); ++j) {
    for (Eigen::Index i = 0; i < out.rows(); ++i) {
      const double offset = interior(i, j) - planned_quintic(i, j);
      out(i, j) = interior(i, j) + (move_quintic(i, j) - planned_quintic(i, j)) + offset * (scale[j] - 1.0);
    }
  }
}

std::unique_ptr<Trajectory> reference_for_move(const RobotModel& model, ReferenceKind kind, const Trajectory& planned,
                                               const Move& move) {
  const Eigen::VectorXd q0 = move.q_start, qf = move.q_goal;
  if (kind == ReferenceKind::Ei) {
    const auto* shaper = dynamic_cast<const ShapedTrajectory*>(&planned);
    if (shaper == nullptr) throw InvalidInputError("reference: the plan's method shapes an EI, but its reference is none");
    // The planned goal's nominal mode over the design mode, carried to the new goal.
    const Mode planned_nominal = first_mode(model, Eigen::VectorXd(planned.goal()));
    const Mode nominal = first_mode(model, qf);
    const Mode design{shaper->frequency_hz() * (nominal.frequency_hz / planned_nominal.frequency_hz),
                      shaper->damping_ratio() * (nominal.damping_ratio / planned_nominal.damping_ratio)};
    return shaped(q0, qf, move.duration, design, Shaper::Ei);
  }
  if (kind != ReferenceKind::BSpline) {
    return method_reference(model, kind, q0, qf, move.duration, Eigen::MatrixXd(), Interval());
  }
  const auto* spline = dynamic_cast<const BSplineTrajectory*>(&planned);
  if (spline == nullptr) {
    throw InvalidInputError("reference: the plan's method shapes a B-spline, but its reference is none");
  }
  const int k = spline->interior_count();
  const Eigen::VectorXd p0 = spline->start(), pf = spline->goal();
  const Eigen::MatrixXd planned_quintic = BSplineTrajectory::quintic_interior(p0, pf, k);
  const Eigen::MatrixXd move_quintic = BSplineTrajectory::quintic_interior(q0, qf, k);
  Eigen::MatrixXd interior(k, q0.size());
  transfer_interior(spline->interior(), planned_quintic, move_quintic, travel_scale(p0, pf, move), interior);
  return bspline(q0, qf, move.duration, interior);
}

void require_within_limits(const Trajectory& reference, const RobotModel& model, double period) {
  const std::vector<LimitViolation> v = check_limits(reference, model.limits(), period);
  if (v.empty()) return;
  throw InvalidInputError("reference: joint " + std::to_string(v.front().joint) + " " + v.front().quantity + " = " +
                          format_value(v.front().value) + " at t = " + format_value(v.front().time) +
                          " s exceeds its limit " + format_value(v.front().limit) +
                          " (lengthen the duration or move less)");
}

}  // namespace psofnn::planning_detail
