#pragma once
// The state of a PlanProblem, which Planner::problem() builds (private to the planning layer).
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "psofnn/planning/cost.hpp"
#include "psofnn/planning/decision_layout.hpp"
#include "psofnn/planning/plan_problem.hpp"
#include "reference.hpp"

namespace psofnn {

namespace planning_detail {

// One tuning scenario: its plant, loop options, move and cost normalized by the untuned PID in it.
struct Scenario {
  std::shared_ptr<const RobotModel> model;
  LoopOptions loop;
  std::optional<Move> move;          // its own move (else the planned one), on the method's reference rule
  Eigen::MatrixXd quintic_interior;  // when shaping its own move: the quintic's interior of that move
  Eigen::VectorXd travel_scale;      // and the factors carrying the planned offsets to it
  std::unique_ptr<CostModel> cost;
  Metrics baseline;
  CostBreakdown baseline_cost;
};

// One PSO worker: a whole control loop per scenario and the buffers its evaluation fills.
struct Worker {
  std::vector<std::unique_ptr<ControlLoop>> loops;  // one per scenario
  std::vector<BSplineTrajectory*> splines;          // each loop's reference when it is shaped, else null
  Eigen::VectorXd parameters;
  Eigen::MatrixXd interior;                // of the planned move
  std::vector<Eigen::MatrixXd> interiors;  // per scenario with its own move: the transferred interior
  TrajectorySample sample;
  // CostModel::reference_limits of the worker's references: [0] the planned move's, [k] scenario k's
  // own move's (empty for the others, which share [0])
  std::vector<std::vector<std::uint8_t>> reference_out;
  bool reference_checked = false;  // reference_out holds the current references' verdicts
  std::vector<CostBreakdown> costs;  // per scenario
  CostBreakdown total;
};

}  // namespace planning_detail

struct PlanProblem::Impl {
  std::shared_ptr<const RobotModel> model;
  PlannerOptions options;
  LoopOptions loop;
  Eigen::VectorXd q0, qf;
  double duration = 0.0;
  Metrics baseline;
  CostBreakdown baseline_cost;
  std::vector<ScenarioPerturbation> perturbations;  // nominal first
  std::vector<planning_detail::Scenario> scenarios;  // one per perturbation
  std::unique_ptr<Trajectory> reference;  // the untuned reference (quintic interior when shaping)
  Eigen::MatrixXd quintic_interior;
  std::unique_ptr<Controller> controller;  // the untuned controller
  DecisionLayout layout;
  Eigen::VectorXd lower, upper, guess;
  std::vector<std::string> names;
  std::vector<planning_detail::Worker> workers;
  bool tunes = false;

  // Which of a worker's reference_out scenario k uses: its own when it has a move, else [0].
  std::size_t reference_slot(std::size_t k) const { return scenarios[k].move ? k : 0; }
  // Runs every scenario on worker w with its controller parameters and interior set; aggregates.
  void evaluate(planning_detail::Worker& w) const;
  // A worker with a loop per scenario over these reference and controller (allocates).
  planning_detail::Worker make_worker(const Trajectory& trajectory, const Controller& c) const;
};

}  // namespace psofnn
