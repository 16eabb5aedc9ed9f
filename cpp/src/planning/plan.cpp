#include "psofnn/planning/plan.hpp"

namespace psofnn {

LoopLog Plan::simulate() const { return simulate(loop_options.disturbances); }

LoopLog Plan::simulate(const DisturbanceOptions& disturbances) const {
  const std::unique_ptr<ControlLoop> loop = make_loop(disturbances);
  loop->run(loop->options().steps);
  return loop->log();
}

std::unique_ptr<ControlLoop> Plan::make_loop(const DisturbanceOptions& disturbances) const {
  if (!robot || !trajectory || !controller) throw InvalidInputError("plan: empty (plan or load one first)");
  LoopOptions options = loop_options;
  options.disturbances = disturbances;
  return std::make_unique<ControlLoop>(*robot, *trajectory, *controller, options);
}

RobustnessReport Plan::robustness(const std::vector<ScenarioPerturbation>& cases, double settle_band_mm,
                                  double vibration_cutoff_hz, const std::function<bool()>& keep_going) const {
  if (!robot || !trajectory || !controller) throw InvalidInputError("plan: empty (plan or load one first)");
  return evaluate_robustness(*robot, *trajectory, *controller, loop_options,
                             cases.empty() ? held_out_cases(robot->dof()) : cases, settle_band_mm, vibration_cutoff_hz,
                             keep_going);
}

}  // namespace psofnn

