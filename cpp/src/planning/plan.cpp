#include "psofnn/planning/plan.hpp"

#include <algorithm>

#include "reference.hpp"

namespace psofnn {

namespace {

// A default-constructed plan holds no move.
void require_move(const Plan& plan) {
  if (!plan.robot || !plan.trajectory || !plan.controller) {
    throw InvalidInputError("plan: empty (plan or load one first)");
  }
}

}  // namespace

Eigen::VectorXd Plan::q_start() const {
  require_move(*this);
  return trajectory->start();
}

Eigen::VectorXd Plan::q_goal() const {
  require_move(*this);
  return trajectory->goal();
}

double Plan::duration() const {
  require_move(*this);
  return trajectory->duration();
}

double Plan::hold() const { return std::max(0.0, (loop_options.steps - 1) * loop_options.period - duration()); }

LoopLog Plan::simulate() const { return simulate(loop_options.disturbances); }

LoopLog Plan::simulate(const DisturbanceOptions& disturbances) const {
  return simulate(disturbances, [] { return true; });
}

LoopLog Plan::simulate(const DisturbanceOptions& disturbances, const std::function<bool()>& keep_going) const {
  const std::unique_ptr<ControlLoop> loop = make_loop(disturbances);
  bool stopped = false;
  loop->run(loop->options().steps, [&] {
    stopped = !keep_going();
    return !stopped;
  });
  if (stopped) throw InterruptedError("simulate: stopped");
  return loop->log();
}

std::unique_ptr<ControlLoop> Plan::make_loop(const DisturbanceOptions& disturbances) const {
  require_move(*this);
  LoopOptions options = loop_options;
  options.disturbances = disturbances;
  return std::make_unique<ControlLoop>(*robot, *trajectory, *controller, options);
}

RobustnessReport Plan::robustness(const std::vector<ScenarioPerturbation>& cases, double settle_band_mm,
                                  double vibration_cutoff_hz, const std::function<bool()>& keep_going) const {
  require_move(*this);
  return evaluate_robustness(*robot, *trajectory, *controller, loop_options,
                             cases.empty() ? held_out_cases(robot->dof()) : cases, settle_band_mm, vibration_cutoff_hz,
                             keep_going, [this](const Move& move) { return reference_for(move); });
}

std::unique_ptr<Trajectory> Plan::reference_for(const Move& move) const {
  require_move(*this);
  move.validate(*robot, "move");
  return planning_detail::reference_for_move(*robot, method.reference, *trajectory, move);
}

}  // namespace psofnn

