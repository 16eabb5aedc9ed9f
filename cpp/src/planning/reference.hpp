#pragma once
// The references a plan tracks (private to the planning layer; psofnn/io/loop_config.hpp writes them).
#include <Eigen/Core>
#include <memory>

#include "psofnn/algorithm/modes.hpp"
#include "psofnn/model/robot_model.hpp"
#include "psofnn/trajectory/limits.hpp"
#include "psofnn/trajectory/reference_spec.hpp"

namespace psofnn::planning_detail {

std::unique_ptr<Trajectory> quintic(const Eigen::VectorXd& q0, const Eigen::VectorXd& qf, double duration);
std::unique_ptr<Trajectory> bspline(const Eigen::VectorXd& q0, const Eigen::VectorXd& qf, double duration,
                                    const Eigen::MatrixXd& interior);
// With the model's limits.
std::unique_ptr<Trajectory> scurve(const RobotModel& model, const Eigen::VectorXd& q0, const Eigen::VectorXd& qf,
                                   double duration);
// A quintic shortened by the shaper's delay, so the shaped move still arrives after `duration`.
std::unique_ptr<Trajectory> zvd(const Eigen::VectorXd& q0, const Eigen::VectorXd& qf, double duration,
                                const Mode& mode);

// Throws InvalidInputError naming the first joint limit the reference leaves, sampled every period.
void require_within_limits(const Trajectory& reference, const RobotModel& model, double period);

}  // namespace psofnn::planning_detail
