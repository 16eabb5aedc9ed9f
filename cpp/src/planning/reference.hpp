#pragma once
// The references a plan tracks, each with the YAML map that rebuilds it exactly (private to the
// planning layer).
#include <Eigen/Core>
#include <memory>
#include <string>

#include "psofnn/algorithm/modes.hpp"
#include "psofnn/model/robot_model.hpp"
#include "psofnn/trajectory/trajectory.hpp"

namespace psofnn::planning_detail {

// A reference together with the YAML map that rebuilds it exactly.
struct Reference {
  std::unique_ptr<Trajectory> trajectory;
  std::string yaml;
};

Reference quintic(const Eigen::VectorXd& q0, const Eigen::VectorXd& qf, double duration);
Reference bspline(const Eigen::VectorXd& q0, const Eigen::VectorXd& qf, double duration,
                  const Eigen::MatrixXd& interior);
// The model's limits, which the YAML leaves implicit (parse_reference defaults to them).
Reference scurve(const RobotModel& model, const Eigen::VectorXd& q0, const Eigen::VectorXd& qf, double duration);
// A quintic shortened by the shaper's delay, so the shaped move still arrives after `duration`.
Reference zvd(const Eigen::VectorXd& q0, const Eigen::VectorXd& qf, double duration, const Mode& mode);

// Throws InvalidInputError naming the first joint limit the reference leaves, sampled every period.
void require_within_limits(const Trajectory& reference, const RobotModel& model, double period);

}  // namespace psofnn::planning_detail
