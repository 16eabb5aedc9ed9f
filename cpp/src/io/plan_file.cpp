#include "psofnn/io/plan_file.hpp"

#include <cmath>
#include <filesystem>

#include "psofnn/io/loop_config.hpp"
#include "psofnn/io/robot_file.hpp"

namespace psofnn::io {

std::string plan_to_yaml(const Plan& plan) {
  if (!plan.robot || !plan.trajectory || !plan.controller) throw InvalidInputError("plan: empty (plan or load one first)");
  YAML::Node root(YAML::NodeType::Map);
  YAML::Node meta(YAML::NodeType::Map);
  meta["method"] = to_string(plan.method);
  root["plan"] = meta;
  root["robot"] = write_robot(*plan.robot);
  write_loop_options(root, plan.loop_options, plan.robot->is_flexible());
  root["controller"] = write_controller(*plan.controller);
  root["reference"] = write_reference(*plan.trajectory, *plan.robot);
  return "# Loop config for psofnn_rt (" + printable(plan.robot->name()) + ", " + std::to_string(plan.robot->dof()) +
         " joints); every number reads back exactly, so the run is reproduced bit for bit.\n" + emit_yaml(root);
}

void save_plan(const Plan& plan, const std::string& path) { write_file(path, plan_to_yaml(plan), "plan.save"); }

Plan load_plan(const std::string& path, const std::vector<std::string>& preset_dirs) {
  const std::string text = read_file(path, "plan");
  const YAML::Node root = parse_yaml(text, path);
  if (!root.IsMap()) throw InvalidInputError(printable(path) + ": a plan must be a YAML mapping");
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  LoopConfig config = located(printable(path), [&] {
    return read_loop_config(Key(root, ""), dir.empty() ? "." : dir.string(), preset_dirs);
  });
  Plan plan;
  if (!config.plan_method.empty()) {
    try {
      plan.method = plan_method_from_string(config.plan_method);
    } catch (const InvalidInputError& e) {
      throw InvalidInputError(printable(path) + ": plan." + e.what());
    }
  } else {
    const std::string type = config.controller->type();
    const bool link = type == "pid" && static_cast<const Pid&>(*config.controller).options().link_feedback();
    plan.method = link                        ? PlanMethod::PidLink
                  : type == "pid"             ? PlanMethod::Pid
                  : type == "computed_torque" ? PlanMethod::ComputedTorque
                                              : PlanMethod::Fnn;
  }
  plan.robot = std::move(config.robot);
  plan.trajectory = std::move(config.reference);
  plan.controller = std::move(config.controller);
  plan.loop_options = config.options;
  if (std::isnan(plan.loop_options.hold_start)) plan.loop_options.hold_start = plan.duration();
  const LoopLog log = plan.simulate();
  plan.metrics = evaluate(log, *plan.robot, plan.loop_options.hold_start);
  return plan;
}

}  // namespace psofnn::io
