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

void require_within_limits(const Trajectory& reference, const RobotModel& model, double period) {
  const std::vector<LimitViolation> v = check_limits(reference, model.limits(), period);
  if (v.empty()) return;
  throw InvalidInputError("reference: joint " + std::to_string(v.front().joint) + " " + v.front().quantity + " = " +
                          format_value(v.front().value) + " at t = " + format_value(v.front().time) +
                          " s exceeds its limit " + format_value(v.front().limit) +
                          " (lengthen the duration or move less)");
}

}  // namespace psofnn::planning_detail
