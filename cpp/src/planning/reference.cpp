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

std::unique_ptr<Trajectory> zvd(const Eigen::VectorXd& q0, const Eigen::VectorXd& qf, double duration,
                                const Mode& mode) {
  const double delay = 1.0 / (mode.frequency_hz * std::sqrt(1.0 - mode.damping_ratio * mode.damping_ratio));
  require(duration > delay, "duration", "must exceed the ZVD delay " + format_value(delay) + " s of the first mode",
          duration);
  return std::make_unique<ShapedTrajectory>(QuinticTrajectory(q0, qf, duration - delay), mode.frequency_hz,
                                            mode.damping_ratio);
}

std::unique_ptr<Trajectory> method_reference(const RobotModel& model, ReferenceKind kind, const Eigen::VectorXd& q0,
                                             const Eigen::VectorXd& qf, double duration,
                                             const Eigen::MatrixXd& interior) {
  switch (kind) {
    case ReferenceKind::BSpline: return bspline(q0, qf, duration, interior);
    case ReferenceKind::SCurve: return scurve(model, q0, qf, duration);
    case ReferenceKind::Zvd: return zvd(q0, qf, duration, first_mode(model, qf));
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
  if (kind != ReferenceKind::BSpline) return method_reference(model, kind, q0, qf, move.duration, Eigen::MatrixXd());
  const auto* spline = dynamic_cast<const BSplineTrajectory*>(&planned);
  if (spline == nullptr) {
    throw InvalidInputError("reference: the plan's method shapes a B-spline, but its reference is none");
  }
  const int k = spline->interior_count();
  const Eigen::VectorXd p0 = spline->start(), pf = spline->goal();
  const Eigen::MatrixXd planned_quintic = BSplineTrajectory::quintic_interior(p0, pf, k);
  Eigen::MatrixXd interior = BSplineTrajectory::quintic_interior(q0, qf, k);
  transfer_interior(spline->interior(), planned_quintic, Eigen::MatrixXd(interior), travel_scale(p0, pf, move), interior);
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
