#include "reference.hpp"

#include <cmath>
#include <sstream>
#include <vector>

namespace psofnn::planning_detail {

namespace {

std::string number(double v) { return format_number(v); }

std::string list(const Eigen::Ref<const Eigen::VectorXd>& v) {
  std::string out = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) out += (i ? ", " : "") + number(v[i]);
  return out + "]";
}

// Every line of text indented by two spaces (a YAML block map nested under a key).
std::string indented(const std::string& text) {
  std::istringstream lines(text);
  std::string out;
  for (std::string line; std::getline(lines, line);) out += "  " + line + "\n";
  return out;
}

std::string ends_yaml(const Eigen::VectorXd& q0, const Eigen::VectorXd& qf) {
  return "q0: " + list(q0) + "\nqf: " + list(qf) + "\n";
}

Eigen::VectorXd joint_limit(const RobotModel& model, double JointLimits::*field) {
  Eigen::VectorXd v(model.dof());
  for (int j = 0; j < model.dof(); ++j) v[j] = model.links()[j].limits.*field;
  return v;
}

}  // namespace

Reference quintic(const Eigen::VectorXd& q0, const Eigen::VectorXd& qf, double duration) {
  return {std::make_unique<QuinticTrajectory>(q0, qf, duration),
          "type: quintic\n" + ends_yaml(q0, qf) + "duration: " + number(duration) + "\n"};
}

Reference bspline(const Eigen::VectorXd& q0, const Eigen::VectorXd& qf, double duration,
                  const Eigen::MatrixXd& interior) {
  std::string yaml = "type: bspline\n" + ends_yaml(q0, qf) + "duration: " + number(duration) + "\ninterior:\n";
  for (Eigen::Index r = 0; r < interior.rows(); ++r) yaml += "  - " + list(interior.row(r).transpose()) + "\n";
  if (interior.rows() == 0) yaml.replace(yaml.size() - 1, 1, " []\n");
  return {std::make_unique<BSplineTrajectory>(q0, qf, duration, interior), yaml};
}

Reference scurve(const RobotModel& model, const Eigen::VectorXd& q0, const Eigen::VectorXd& qf, double duration) {
  auto traj = std::make_unique<SCurveTrajectory>(q0, qf, joint_limit(model, &JointLimits::qd_max),
                                                 joint_limit(model, &JointLimits::qdd_max),
                                                 joint_limit(model, &JointLimits::jerk_max), duration);
  return {std::move(traj), "type: scurve\n" + ends_yaml(q0, qf) + "duration: " + number(duration) + "\n"};
}

Reference zvd(const Eigen::VectorXd& q0, const Eigen::VectorXd& qf, double duration, const Mode& mode) {
  const double delay = 1.0 / (mode.frequency_hz * std::sqrt(1.0 - mode.damping_ratio * mode.damping_ratio));
  require(duration > delay, "duration", "must exceed the ZVD delay " + format_value(delay) + " s of the first mode",
          duration);
  Reference base = quintic(q0, qf, duration - delay);
  std::string yaml = "type: shaped\nfrequency_hz: " + number(mode.frequency_hz) +
                     "\ndamping_ratio: " + number(mode.damping_ratio) + "\nbase:\n" + indented(base.yaml);
  return {std::make_unique<ShapedTrajectory>(*base.trajectory, mode.frequency_hz, mode.damping_ratio), yaml};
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
