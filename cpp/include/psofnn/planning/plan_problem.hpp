#pragma once
//! The PSO problem of one move (docs/design.md §7): the box, the initial guess and the cost of a
//! decision vector, evaluated on a control loop per worker and scenario.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "psofnn/planning/cost.hpp"
#include "psofnn/planning/plan.hpp"
#include "psofnn/planning/scenarios.hpp"

namespace psofnn {

//! The PSO problem of one move: the box, the initial guess (the method's untuned controller and the
//! quintic's interior points) and the cost of a decision vector, each evaluated on its worker's own
//! control loop, built once. Made by Planner::problem().
class PlanProblem {
 public:
  struct Impl;
  explicit PlanProblem(std::unique_ptr<Impl> impl);
  PlanProblem(PlanProblem&&) noexcept;
  PlanProblem& operator=(PlanProblem&&) noexcept;
  ~PlanProblem();

  //! Decision entries: the searched controller parameters, then the interior points (row-major).
  int dimension() const;
  const Eigen::VectorXd& lower() const;
  const Eigen::VectorXd& upper() const;
  const Eigen::VectorXd& initial_guess() const;
  const std::vector<std::string>& names() const;
  //! Whether the method has anything to tune (the untuned FNN has not).
  bool tunes() const;
  //! The untuned PID's metrics, which normalize every cost term.
  const Metrics& baseline() const;
  //! The untuned PID's cost.
  const CostBreakdown& baseline_cost() const;
  //! The tuning scenarios (nominal first), each simulated by every cost() call.
  const std::vector<ScenarioPerturbation>& scenarios() const;

  //! Builds `count` >= 1 independent workspaces (allocates).
  void set_workers(int count);
  int workers() const;
  //! Cost of decision x on worker `worker`: sets the controller parameters and interior points,
  //! resets and runs the whole move in every scenario, evaluates and aggregates. Allocation-free;
  //! x must lie in the box.
  double cost(const Eigen::Ref<const Eigen::VectorXd>& x, int worker = 0);
  //! The breakdown of the last cost() on that worker (aggregated over the scenarios).
  const CostBreakdown& last_breakdown(int worker = 0) const;
  //! The same per scenario.
  const std::vector<CostBreakdown>& last_scenario_breakdowns(int worker = 0) const;
  //! The plan decision x gives (the initial guess when x is empty), simulated and evaluated.
  Plan make_plan(const Eigen::Ref<const Eigen::VectorXd>& x) const;

 private:
  std::unique_ptr<Impl> impl_;
};


}  // namespace psofnn
