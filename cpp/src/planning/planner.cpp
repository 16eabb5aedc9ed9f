#include "psofnn/planning/planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "plan_problem_impl.hpp"

namespace psofnn {

using planning_detail::method_reference;
using planning_detail::quintic;
using planning_detail::require_within_limits;
using planning_detail::Scenario;

Planner::Planner(const RobotModel& robot, PlannerOptions options)
    : model_(std::make_shared<const RobotModel>(options.flexible ? robot : robot.rigid())),
      options_(std::move(options)) {
  options_.validate(model_->dof());
  // The motor-side law's additions depend on the model (a flexible joint to measure through).
  options_.pid.collocated.validate(*model_, "pid");
  options_.fnn.collocated.validate(*model_, "fnn");
}

PidOptions Planner::default_gains(const Eigen::Ref<const Eigen::VectorXd>& q_start) const {
  const int n = model_->dof();
  require_size(q_start.size(), n, "q_start");
  require_finite(q_start, "q_start");
  Dynamics dynamics(*model_);
  const MatrixJ& mass = dynamics.mass_matrix(VectorJ(q_start));
  const double w = 2.0 * M_PI * options_.bandwidth_hz;
  PidOptions o = options_.pid;
  VectorJ kp(n), kd(n);
  for (int j = 0; j < n; ++j) {
    const double inertia = mass(j, j) + model_->links()[j].flexibility.rotor_inertia;
    kp[j] = inertia * w * w;
    kd[j] = 2.0 * options_.damping_ratio * inertia * w;
  }
  const VectorJ ki = kp / options_.integral_time;
  if (!o.kp.size()) o.kp = kp;
  if (!o.ki.size()) o.ki = ki;
  if (!o.kd.size()) o.kd = kd;
  return o;
}

PidOptions Planner::pid(const Eigen::Ref<const Eigen::VectorXd>& q_start, bool link_feedback) const {
  PidOptions o = default_gains(q_start);
  // The method decides on the link-side PD: pid_link's starts at the options' gains or at zero.
  if (!link_feedback) {
    o.link_kp.resize(0);
    o.link_kd.resize(0);
  } else if (!o.link_kp.size()) {
    o.link_kp.setZero(model_->dof());
    o.link_kd.setZero(model_->dof());
  }
  return o;
}

ControllerSpec Planner::initial_spec(const Eigen::Ref<const Eigen::VectorXd>& q_start) const {
  const int n = model_->dof();
  const PidOptions gains = default_gains(q_start);
  const ControllerKind kind = options_.method.controller;
  if (kind == ControllerKind::Fnn) {
    FnnControllerOptions o = options_.fnn;
    if (!o.kp.size()) o.kp = gains.kp;
    if (!o.kd.size()) o.kd = gains.kd;
    if (options_.fnn_integral && !o.ki.size()) o.ki = gains.ki;
    return FnnControllerSpec{o, make_controller_networks(n, options_.network)};
  }
  if (kind == ControllerKind::ComputedTorque) {
    ComputedTorqueOptions o = options_.computed_torque;
    // The outer loop shapes the error dynamics directly (unit inertia): the same bandwidth as the PID.
    const double w = 2.0 * M_PI * options_.bandwidth_hz;
    if (!o.kp.size()) o.kp = VectorJ::Constant(n, w * w);
    if (!o.kd.size()) o.kd = VectorJ::Constant(n, 2.0 * options_.damping_ratio * w);
    if (!o.motor_kp.size()) o.motor_kp = gains.kp;
    if (!o.motor_kd.size()) o.motor_kd = gains.kd;
    return o;
  }
  return pid(q_start, kind == ControllerKind::PidLink);
}

std::unique_ptr<Controller> Planner::initial_controller(const Eigen::Ref<const Eigen::VectorXd>& q_start) const {
  return make_controller(initial_spec(q_start), *model_);
}

std::unique_ptr<Trajectory> Planner::reference(const Eigen::Ref<const Eigen::VectorXd>& q0,
                                               const Eigen::Ref<const Eigen::VectorXd>& qf, double duration) const {
  check_move(q0, qf, duration, 0.0);
  const Eigen::VectorXd a = q0, b = qf;
  return method_reference(*model_, options_.method.reference, a, b, duration, reference_interior(a, b),
                          shaper_payloads());
}

Eigen::MatrixXd Planner::reference_interior(const Eigen::VectorXd& q0, const Eigen::VectorXd& qf) const {
  return options_.method.reference == ReferenceKind::BSpline
             ? BSplineTrajectory::quintic_interior(q0, qf, options_.interior_points)
             : Eigen::MatrixXd(0, q0.size());
}

Interval Planner::shaper_payloads() const {
  const double plant = options_.loop.plant.payload;
  return {std::min(plant, options_.family.payload.min), std::max(plant, options_.family.payload.max)};
}

LoopOptions Planner::loop_options(double duration, double hold) const {
  LoopOptions o = options_.loop;
  o.steps = static_cast<int>(std::llround((duration + hold) / o.period)) + 1;
  o.hold_start = duration;
  std::vector<TorqueDisturbance> ripple;
  for (const RippleTerm& r : options_.ripple) {
    TorqueDisturbance d;
    d.amplitude = r.amplitude;
    d.frequency_hz = r.frequency_hz;
    d.stop = duration;
    ripple.push_back(d);
  }
  o.disturbances.torques.insert(o.disturbances.torques.begin(), ripple.begin(), ripple.end());
  o.validate(model_->dof());
  return o;
}

void Planner::check_move(const Eigen::Ref<const Eigen::VectorXd>& q_start,
                         const Eigen::Ref<const Eigen::VectorXd>& q_goal, double duration, double hold) const {
  // Sized before they become joint vectors, which hold at most kMaxDof.
  require_size(q_start.size(), model_->dof(), "q_start");
  require_size(q_goal.size(), model_->dof(), "q_goal");
  Move{q_start, q_goal, duration}.validate(*model_, "");
  require(std::isfinite(hold) && hold >= 0.0, "hold", "must be finite and >= 0 s", hold);
  const double cycles = (duration + hold) / options_.loop.period;
  require(cycles <= 1e7, "duration + hold", "must be at most 1e7 control periods", duration + hold);
}

Eigen::VectorXd Planner::solve_goal(const Eigen::Ref<const Eigen::VectorXd>& q_start,
                                    const Eigen::Matrix4d& goal_pose) const {
  require_size(q_start.size(), model_->dof(), "q_start");
  require_finite(q_start, "q_start");
  const Eigen::Isometry3d target = to_isometry(goal_pose, "goal_pose");
  Kinematics kinematics(*model_);
  IkOptions ik;
  ik.position_only = model_->dof() < 6;
  try {
    return kinematics.inverse(target, VectorJ(q_start), ik);
  } catch (const FailureError& e) {
    throw FailureError("plan: goal_pose unreachable (tool point " + format_value(target.translation().x()) + ", " +
                       format_value(target.translation().y()) + ", " + format_value(target.translation().z()) +
                       " m): " + e.what());
  }
}

Plan Planner::plan_to_pose(const Eigen::Ref<const Eigen::VectorXd>& q_start, const Eigen::Matrix4d& goal_pose,
                           double duration, double hold, const PsoCallback& callback) const {
  return plan(q_start, solve_goal(q_start, goal_pose), duration, hold, callback);
}

PlanProblem Planner::problem(const Eigen::Ref<const Eigen::VectorXd>& q_start,
                             const Eigen::Ref<const Eigen::VectorXd>& q_goal, double duration, double hold) const {
  check_move(q_start, q_goal, duration, hold);
  auto p = std::make_unique<PlanProblem::Impl>();
  const int n = model_->dof();
  p->model = model_;
  p->options = options_;
  p->q0 = q_start;
  p->qf = q_goal;
  p->duration = duration;
  p->loop = loop_options(duration, hold);

  // The untuned PID on the quintic of each scenario's move: every method's cost is normalized by
  // it, scenario by scenario.
  const std::unique_ptr<Controller> untuned = make_controller(pid(p->q0, false), *model_);
  const Move planned{p->q0, p->qf, duration};
  const bool shaping = options_.method.reference == ReferenceKind::BSpline;
  p->quintic_interior = reference_interior(p->q0, p->qf);
  p->perturbations = options_.family.draw(*model_, planned);
  std::vector<CostBreakdown> baseline_costs;
  for (const ScenarioPerturbation& perturbation : p->perturbations) {
    PerturbedScenario world = perturb(*model_, p->loop, perturbation);
    Scenario s;
    s.model = p->scenarios.empty() ? model_ : std::make_shared<const RobotModel>(std::move(world.model));
    s.loop = std::move(world.options);
    s.move = perturbation.move;
    const Move& move = s.move ? *s.move : planned;
    const std::unique_ptr<Trajectory> base = quintic(move.q_start, move.q_goal, move.duration);
    require_within_limits(*base, *model_, p->loop.period);
    const std::vector<bool> moving = moving_links(*model_, *base);
    if (s.move && shaping) {
      s.quintic_interior = reference_interior(move.q_start, move.q_goal);
      s.travel_scale = planning_detail::travel_scale(p->q0, p->qf, move);
    }
    ControlLoop baseline_loop(*s.model, *base, *untuned, s.loop);
    baseline_loop.run(s.loop.steps);
    // The scales, like every cost, come from the cycles before a fault.
    s.baseline = baseline_loop.log().fault_cycle == 0
                     ? baseline_loop.evaluate(options_.settle_band_mm, options_.vibration_cutoff_hz)
                     : baseline_loop.evaluate_before_fault(options_.settle_band_mm, options_.vibration_cutoff_hz);
    s.cost = std::make_unique<CostModel>(*s.model, options_.weights, s.baseline, s.loop.steps, moving);
    TrajectorySample sample;
    std::vector<std::uint8_t> reference_out(s.loop.steps);
    s.cost->reference_limits(*base, s.loop.period, sample, reference_out);
    s.baseline_cost = run_cost(baseline_loop, *s.cost, reference_out, options_.settle_band_mm, options_.vibration_cutoff_hz);
    baseline_costs.push_back(s.baseline_cost);
    p->scenarios.push_back(std::move(s));
  }
  p->baseline = p->scenarios.front().baseline;
  aggregate(baseline_costs, options_.family.worst_weight, p->baseline_cost);

  p->reference = method_reference(*model_, options_.method.reference, p->q0, p->qf, duration, p->quintic_interior,
                                  shaper_payloads());
  if (!shaping) require_within_limits(*p->reference, *model_, p->loop.period);
  p->controller = initial_controller(p->q0);
  p->tunes = options_.method.tuned;

  p->layout.parameters = p->tunes ? searched_parameters(*p->controller, options_.fnn_search) : 0;
  p->layout.interior_points = shaping ? options_.interior_points : 0;
  p->layout.dof = n;
  SearchSpace space = search_space(*p->controller, p->layout, p->q0, p->qf, p->quintic_interior, options_);
  p->lower = std::move(space.lower);
  p->upper = std::move(space.upper);
  p->guess = std::move(space.guess);
  p->names = std::move(space.names);
  PlanProblem problem(std::move(p));
  problem.set_workers(1);
  return problem;
}

Plan Planner::plan(const Eigen::Ref<const Eigen::VectorXd>& q_start, const Eigen::Ref<const Eigen::VectorXd>& q_goal,
                   double duration, double hold, const PsoCallback& callback) const {
  const auto started = std::chrono::steady_clock::now();
  PlanProblem problem = this->problem(q_start, q_goal, duration, hold);
  Plan plan;
  if (problem.tunes()) {
    AdaptivePso pso(problem.lower(), problem.upper(), options_.pso);
    pso.set_initial_guess(problem.initial_guess());
    problem.set_workers(pso.max_workers());
    const PsoResult result = pso.minimize(
        [&problem](const Eigen::Ref<const Eigen::VectorXd>& x, int worker) { return problem.cost(x, worker); },
        callback);
    plan = problem.make_plan(result.x);
    plan.pso = result;
  } else {
    plan = problem.make_plan(Eigen::VectorXd());
  }
  plan.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return plan;
}

}  // namespace psofnn
