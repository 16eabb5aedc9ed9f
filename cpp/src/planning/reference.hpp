#pragma once
// The references a plan tracks (private to the planning layer; psofnn/io/loop_config.hpp writes them).
#include <Eigen/Core>
#include <memory>

#include "psofnn/algorithm/modes.hpp"
#include "psofnn/model/robot_model.hpp"
#include "psofnn/planning/move.hpp"
#include "psofnn/planning/planner_options.hpp"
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
std::unique_ptr<Trajectory> shaped(const Eigen::VectorXd& q0, const Eigen::VectorXd& qf, double duration,
                                   const Mode& mode, Shaper shaper);

// The EI's design mode at qf: the mean frequency and damping ratio of the first mode with the tool
// payload at either end of `payloads` [kg], whose middle its insensitive band is centred on.
Mode robust_mode(const RobotModel& model, const Eigen::VectorXd& qf, const Interval& payloads);

// The reference of `kind` from q0 to qf; interior: the B-spline's control points, payloads: the EI's
// design range [kg] (each unused otherwise).
std::unique_ptr<Trajectory> method_reference(const RobotModel& model, ReferenceKind kind, const Eigen::VectorXd& q0,
                                             const Eigen::VectorXd& qf, double duration,
                                             const Eigen::MatrixXd& interior, const Interval& payloads);

// The reference rule of a method on another move. A B-spline keeps the planned reference's offsets
// from its quintic interior, each joint's scaled by the ratio of the travels (unscaled where the
// planned move leaves the joint still); an EI keeps its design mode's ratio to the nominal first
// mode at the goal; the other references are made for the move afresh.
std::unique_ptr<Trajectory> reference_for_move(const RobotModel& model, ReferenceKind kind, const Trajectory& planned,
                                               const Move& move);

// Per joint: the factor reference_for_move applies to the planned B-spline's offsets.
Eigen::VectorXd travel_scale(const Eigen::VectorXd& q0, const Eigen::VectorXd& qf, const Move& move);

// out = move_quintic + (interior - planned_quintic) * diag(scale), without allocating.
void transfer_interior(const Eigen::MatrixXd& interior, const Eigen::MatrixXd& planned_quintic,
                       const Eigen::MatrixXd& move_quintic, const Eigen::VectorXd& scale, Eigen::MatrixXd& out);

// Throws InvalidInputError naming the first joint limit the reference leaves, sampled every period.
void require_within_limits(const Trajectory& reference, const RobotModel& model, double period);

}  // namespace psofnn::planning_detail
