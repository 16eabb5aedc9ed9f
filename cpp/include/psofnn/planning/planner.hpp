#pragma once
//! The PSO-NN planner (docs/design.md §5–7): builds the scenario of a move, tunes a controller (and
//! optionally the reference's shape) with the adaptive PSO on whole simulated moves, and returns a Plan
//! that simulates itself (psofnn/io/plan_file.hpp saves it as the loop config psofnn_rt runs).
#include <Eigen/Geometry>
#include <memory>

#include "psofnn/algorithm/kinematics.hpp"
#include "psofnn/algorithm/modes.hpp"
#include "psofnn/control/control_loop.hpp"
#include "psofnn/learning/pso.hpp"
#include "psofnn/planning/cost.hpp"
#include "psofnn/planning/plan.hpp"
#include "psofnn/planning/plan_problem.hpp"
#include "psofnn/planning/planner_options.hpp"
#include "psofnn/planning/scenarios.hpp"

namespace psofnn {

//! Plans a move the way docs/design.md §5–7 describe; the choices a robotics engineer makes here:
//! - Scenario: the plant runs the robot's flexible model with an unmodelled tool payload, motor-side
//!   torque ripple while moving and noisy dual encoders; every controller's nominal model is the robot
//!   without the payload (the computed torque's model too).
//! - Cost: see CostWeights; normalized by the untuned PID on the quintic in the same scenario, so the
//!   costs of different methods planned for the same move compare directly.
//! - Decision vector: the controller's parameters() entries the method searches (all of them for PID
//!   and computed torque; for the FNN controller per FnnSearch: gains, learning rate and the network,
//!   which then keeps learning online from the PSO's values), then the B-spline interior points when
//!   shaping, in the box of search_space() (planning/decision_layout.hpp). Particle 0
//!   starts at the untuned controller and the quintic, so the result is never worse than them.
//! - References: the quintic (pid, computed_torque, fnn; the B-spline starts as it), the double-S
//!   profile at the model's limits stretched to the duration, and a ZVD-shaped quintic for the first
//!   mode at the goal whose base is shortened by the shaper's delay so that it too arrives at the
//!   duration. Every fixed reference must respect the joint limits (else InvalidInputError).
class Planner {
 public:
  //! Validates the options against the robot (which is copied).
  Planner(const RobotModel& robot, PlannerOptions options = PlannerOptions());

  const PlannerOptions& options() const { return options_; }
  //! The plant's model (the robot, or its rigid variant when options().flexible is false).
  const RobotModel& model() const { return *model_; }

  //! Plans the move q_start -> q_goal in `duration` [s] > 0, then `hold` [s] >= 0 at the goal.
  //! Both ends must lie within the joint limits. callback: called after each PSO iteration;
  //! returning false stops the search and keeps the best so far.
  Plan plan(const Eigen::Ref<const Eigen::VectorXd>& q_start, const Eigen::Ref<const Eigen::VectorXd>& q_goal,
            double duration, double hold, const PsoCallback& callback = {}) const;
  //! The same with the goal as a tool pose (4 x 4 in the base frame), reached by IK from q_start
  //! within the joint limits (position only for chains of fewer than 6 joints). Throws FailureError
  //! when the pose is unreachable.
  Plan plan_to_pose(const Eigen::Ref<const Eigen::VectorXd>& q_start, const Eigen::Matrix4d& goal_pose,
                    double duration, double hold, const PsoCallback& callback = {}) const;
  //! The PSO problem plan() solves (one worker built).
  PlanProblem problem(const Eigen::Ref<const Eigen::VectorXd>& q_start, const Eigen::Ref<const Eigen::VectorXd>& q_goal,
                      double duration, double hold) const;
  //! The IK used by plan_to_pose.
  Eigen::VectorXd solve_goal(const Eigen::Ref<const Eigen::VectorXd>& q_start, const Eigen::Matrix4d& goal_pose) const;

  //! options().loop for a move of `duration` followed by `hold`: its steps and hold window, the
  //! ripple (stopping at `duration`) ahead of the loop's own torques.
  LoopOptions loop_options(double duration, double hold) const;
  //! The spec of the method's untuned controller for a move from q_start (the PSO's initial guess).
  ControllerSpec initial_spec(const Eigen::Ref<const Eigen::VectorXd>& q_start) const;
  //! make_controller of initial_spec(q_start).
  std::unique_ptr<Controller> initial_controller(const Eigen::Ref<const Eigen::VectorXd>& q_start) const;
  //! The motor-side PID gains at q_start (the options' gains where given, else derived).
  PidOptions default_gains(const Eigen::Ref<const Eigen::VectorXd>& q_start) const;
  //! The method's reference from q0 to qf arriving after `duration` (quintic interior when shaped).
  std::unique_ptr<Trajectory> reference(const Eigen::Ref<const Eigen::VectorXd>& q0,
                                        const Eigen::Ref<const Eigen::VectorXd>& qf, double duration) const;

 private:
  void check_move(const Eigen::Ref<const Eigen::VectorXd>& q_start, const Eigen::Ref<const Eigen::VectorXd>& q_goal,
                  double duration, double hold) const;
  PidOptions pid(const Eigen::Ref<const Eigen::VectorXd>& q_start, bool link_feedback) const;
  // The B-spline reference's interior points on the quintic from q0 to qf; none for other references.
  Eigen::MatrixXd reference_interior(const Eigen::VectorXd& q0, const Eigen::VectorXd& qf) const;
  // The tool payloads the EI reference is designed over: the nominal one and the family's range [kg].
  Interval shaper_payloads() const;

  std::shared_ptr<const RobotModel> model_;
  PlannerOptions options_;
};

}  // namespace psofnn
