#include "psofnn/planning/plan_problem.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "plan_problem_impl.hpp"

namespace psofnn {

using planning_detail::Scenario;
using planning_detail::Worker;

namespace {

// How many of the scenario costs have term `term` above zero.
int scenarios_with(const std::vector<CostBreakdown>& costs, double CostBreakdown::*term) {
  return static_cast<int>(std::count_if(costs.begin(), costs.end(), [&](const CostBreakdown& c) { return c.*term > 0.0; }));
}

// Four significant digits: enough for a sentence.
std::string short_number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", value);
  return text;
}

}  // namespace

std::vector<std::string> plan_warnings(const Plan& plan) {
  std::vector<std::string> out;
  const std::string of = " of " + std::to_string(plan.scenario_costs.size()) + " tuning scenarios";
  if (plan.cost.total > plan.baseline_cost.total) {
    out.push_back("the plan's cost " + short_number(plan.cost.total) + " is above the untuned PID's " +
                  short_number(plan.baseline_cost.total) +
                  " on the same scenarios: more particles or iterations, or another method, may do better");
  }
  if (const int n = scenarios_with(plan.scenario_costs, &CostBreakdown::limit); n > 0) {
    out.push_back("the plan's reference leaves a joint limit (q, qd, qdd or jerk) in " + std::to_string(n) + of);
  }
  if (const int n = scenarios_with(plan.scenario_costs, &CostBreakdown::fault); n > 0) {
    out.push_back("the plan's loop faults (enters its safe state) in " + std::to_string(n) + of);
  }
  return out;
}

void PlanProblem::Impl::evaluate(Worker& w) const {
  // Scenarios on the planned move share its reference at the same period (the family perturbs the
  // robot and the disturbances, not the limits); a scenario with a move of its own has its own.
  // Each is checked once per plan, or once per evaluation when the PSO shapes it.
  if (layout.interior_points > 0 || !w.reference_checked) {
    for (std::size_t k = 0; k < scenarios.size(); ++k) {
      if (reference_slot(k) != k) continue;
      scenarios[k].cost->reference_limits(w.loops[k]->reference(), scenarios[k].loop.period, w.sample,
                                          w.reference_out[k]);
    }
    w.reference_checked = true;
  }
  for (std::size_t k = 0; k < scenarios.size(); ++k) {
    ControlLoop& loop = *w.loops[k];
    loop.reset();
    loop.run_until_fault(scenarios[k].loop.steps);
    const std::vector<std::uint8_t>& out = w.reference_out[reference_slot(k)];
    w.costs[k] = run_cost(loop, *scenarios[k].cost, out, options.settle_band_mm, options.vibration_cutoff_hz);
  }
  aggregate(w.costs, options.family.worst_weight, w.total);
}

Worker PlanProblem::Impl::make_worker(const Trajectory& trajectory, const Controller& c) const {
  Worker w;
  for (const Scenario& s : scenarios) {
    const std::unique_ptr<Trajectory> own =
        s.move ? planning_detail::reference_for_move(*model, options.method.reference, trajectory, *s.move) : nullptr;
    w.loops.push_back(std::make_unique<ControlLoop>(*s.model, own ? *own : trajectory, c, s.loop));
    w.splines.push_back(dynamic_cast<BSplineTrajectory*>(&w.loops.back()->mutable_reference()));
    if (layout.interior_points > 0 && w.splines.back() == nullptr) {
      throw std::logic_error("PlanProblem: interior points are searched on a reference that is no B-spline");
    }
  }
  w.parameters = c.parameters();
  w.interior = quintic_interior;
  w.sample.q.setZero(model->dof());
  w.interiors.resize(scenarios.size());
  w.reference_out.resize(scenarios.size());
  for (std::size_t k = 0; k < scenarios.size(); ++k) {
    // [0] serves every scenario on the planned move, each as long as its own run.
    std::vector<std::uint8_t>& out = w.reference_out[reference_slot(k)];
    out.resize(std::max(out.size(), static_cast<std::size_t>(scenarios[k].loop.steps)));
    w.interiors[k] = scenarios[k].quintic_interior;
  }
  w.costs.assign(scenarios.size(), CostBreakdown());
  return w;
}

PlanProblem::PlanProblem(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
PlanProblem::PlanProblem(PlanProblem&&) noexcept = default;
PlanProblem& PlanProblem::operator=(PlanProblem&&) noexcept = default;
PlanProblem::~PlanProblem() = default;

int PlanProblem::dimension() const { return static_cast<int>(impl_->lower.size()); }
const Eigen::VectorXd& PlanProblem::lower() const { return impl_->lower; }
const Eigen::VectorXd& PlanProblem::upper() const { return impl_->upper; }
const Eigen::VectorXd& PlanProblem::initial_guess() const { return impl_->guess; }
const std::vector<std::string>& PlanProblem::names() const { return impl_->names; }
bool PlanProblem::tunes() const { return impl_->tunes; }
const Metrics& PlanProblem::baseline() const { return impl_->baseline; }
const CostBreakdown& PlanProblem::baseline_cost() const { return impl_->baseline_cost; }
const std::vector<ScenarioPerturbation>& PlanProblem::scenarios() const { return impl_->perturbations; }
int PlanProblem::workers() const { return static_cast<int>(impl_->workers.size()); }
const CostBreakdown& PlanProblem::last_breakdown(int worker) const { return impl_->workers.at(worker).total; }
const std::vector<CostBreakdown>& PlanProblem::last_scenario_breakdowns(int worker) const {
  return impl_->workers.at(worker).costs;
}

void PlanProblem::set_workers(int count) {
  require(count >= 1 && count <= 1024, "workers", "must be in [1, 1024]", count);
  Impl& p = *impl_;
  p.workers.clear();
  for (int i = 0; i < count; ++i) p.workers.push_back(p.make_worker(*p.reference, *p.controller));
}

double PlanProblem::cost(const Eigen::Ref<const Eigen::VectorXd>& x, int worker) {
  Impl& p = *impl_;
  if (worker < 0 || worker >= workers()) require(false, "worker", "must be in [0, workers())", worker);
  if (x.size() != dimension()) require_size(x.size(), dimension(), "decision");
  Worker& w = p.workers[worker];
  unpack(p.layout, x, w.parameters, w.interior);
  for (std::size_t k = 0; k < w.loops.size(); ++k) {
    w.loops[k]->controller().set_parameters(w.parameters);
    if (p.layout.interior_points == 0) continue;
    const Scenario& s = p.scenarios[k];
    if (s.move) {
      planning_detail::transfer_interior(w.interior, p.quintic_interior, s.quintic_interior, s.travel_scale,
                                         w.interiors[k]);
    }
    w.splines[k]->set_interior(s.move ? w.interiors[k] : w.interior);
  }
  p.evaluate(w);
  return w.total.total;
}

Plan PlanProblem::make_plan(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  const Impl& p = *impl_;
  std::unique_ptr<Controller> controller = p.controller->clone();
  std::unique_ptr<Trajectory> reference = p.reference->clone();
  Plan plan;
  if (x.size() > 0) {
    require_size(x.size(), dimension(), "decision");
    Eigen::VectorXd parameters = controller->parameters();
    Eigen::MatrixXd interior = p.quintic_interior;
    unpack(p.layout, x, parameters, interior);
    controller->set_parameters(parameters);
    if (p.layout.interior_points > 0) reference = planning_detail::bspline(p.q0, p.qf, p.duration, interior);
    plan.decision = x;
    plan.decision_names = p.names;
    plan.decision_lower = p.lower;
    plan.decision_upper = p.upper;
  }
  plan.method = p.options.method;
  plan.robot = p.model;
  plan.loop_options = p.loop;
  plan.baseline = p.baseline;
  plan.baseline_cost = p.baseline_cost;
  plan.trajectory = std::move(reference);
  plan.controller = std::move(controller);
  Worker w = p.make_worker(*plan.trajectory, *plan.controller);
  p.evaluate(w);
  // The plan's metrics are of its whole nominal run, the safe state included when it faults.
  ControlLoop& nominal = *w.loops.front();
  if (nominal.log().fault_cycle >= 0) {
    nominal.reset();
    nominal.run(p.scenarios.front().loop.steps);
  }
  plan.metrics = nominal.evaluate(p.options.settle_band_mm, p.options.vibration_cutoff_hz);
  plan.cost = w.total;
  plan.scenarios = p.perturbations;
  plan.scenario_costs = w.costs;
  plan.warnings = plan_warnings(plan);
  return plan;
}

}  // namespace psofnn
