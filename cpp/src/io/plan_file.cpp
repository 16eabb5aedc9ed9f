#include "psofnn/io/plan_file.hpp"

#include <cmath>
#include <filesystem>
#include <optional>

#include "psofnn/io/cases_file.hpp"
#include "psofnn/io/loop_config.hpp"
#include "psofnn/io/robot_file.hpp"

namespace psofnn::io {

namespace {

// The kind of a loaded reference (a shaped one is the ZVD's or the EI's); none for a reference the planner does not build.
std::optional<ReferenceKind> reference_kind(const Trajectory& reference) {
  return std::visit(
      [](const auto& spec) -> std::optional<ReferenceKind> {
        using Spec = std::decay_t<decltype(spec)>;
        if constexpr (std::is_same_v<Spec, QuinticSpec>) return ReferenceKind::Quintic;
        if constexpr (std::is_same_v<Spec, BSplineSpec>) return ReferenceKind::BSpline;
        if constexpr (std::is_same_v<Spec, SCurveSpec>) return ReferenceKind::SCurve;
        if constexpr (std::is_same_v<Spec, ShapedSpec>) {
          return spec.shaper == Shaper::Ei ? ReferenceKind::Ei : ReferenceKind::Zvd;
        }
        return std::nullopt;
      },
      reference.spec());
}

// The kind of a loaded controller; none for a controller the planner does not build.
std::optional<ControllerKind> controller_kind(const Controller& controller) {
  return std::visit(
      [](const auto& spec) -> std::optional<ControllerKind> {
        using Spec = std::decay_t<decltype(spec)>;
        if constexpr (std::is_same_v<Spec, PidOptions>) {
          return spec.link_feedback() ? ControllerKind::PidLink : ControllerKind::Pid;
        }
        if constexpr (std::is_same_v<Spec, ComputedTorqueOptions>) return ControllerKind::ComputedTorque;
        if constexpr (std::is_same_v<Spec, FnnControllerSpec>) return ControllerKind::Fnn;
        return std::nullopt;
      },
      controller.spec());
}

// The method of a saved plan's `plan:` map: controller, reference and tuned.
PlanMethod read_method(const Key& plan) {
  plan.map({"controller", "reference", "tuned", "tuning_scenarios"});
  const PlanMethod method{plan.required("controller").choice(kControllerKindNames),
                          plan.required("reference").choice(kReferenceKindNames), plan.required("tuned").boolean()};
  method.validate(plan.path() + ".");
  return method;
}

// The method of a loop config without `plan:`: its controller and reference, tuned but for the FNN
// on the quintic (the untuned fnn preset); none when the planner does not build one of them.
std::optional<PlanMethod> inferred_method(const Controller& controller, const Trajectory& reference) {
  const std::optional<ControllerKind> c = controller_kind(controller);
  const std::optional<ReferenceKind> r = reference_kind(reference);
  if (!c || !r) return std::nullopt;
  return PlanMethod{*c, *r, *c != ControllerKind::Fnn || *r != ReferenceKind::Quintic};
}

}  // namespace

std::string plan_to_yaml(const Plan& plan) {
  if (!plan.robot || !plan.trajectory || !plan.controller) throw InvalidInputError("plan: empty (plan or load one first)");
  YAML::Node root(YAML::NodeType::Map);
  YAML::Node meta(YAML::NodeType::Map);
  meta["controller"] = to_string(plan.method.controller);
  meta["reference"] = to_string(plan.method.reference);
  meta["tuned"] = plan.method.tuned;
  if (!plan.scenarios.empty()) meta["tuning_scenarios"] = write_perturbations(plan.scenarios);
  root["plan"] = meta;
  root["robot"] = write_robot(*plan.robot);
  write_loop_options(root, plan.loop_options, plan.robot->is_flexible());
  root["controller"] = write_controller(*plan.controller);
  root["reference"] = write_reference(*plan.trajectory, *plan.robot);
  return "# Loop config for psofnn_rt (" + printable(plan.robot->name()) + ", " + std::to_string(plan.robot->dof()) +
         " joints); every number reads back exactly, so the run is reproduced bit for bit.\n" + emit_yaml(root);
}

void save_plan(const Plan& plan, const std::string& path) { write_file(path, plan_to_yaml(plan), "plan.save"); }

PlanConfig parse_plan_config(std::string_view text, const std::string& base_dir,
                             const std::vector<std::string>& preset_dirs, std::string_view source) {
  const YAML::Node root = parse_yaml(text, source);
  if (!root.IsMap()) throw InvalidInputError(printable(source) + ": a loop config must be a YAML mapping");
  const Key top(root, "");
  return located(printable(source), [&] {
    PlanConfig config{read_loop_config(top, base_dir, preset_dirs), {}, {}};
    config.method = top.has("plan") ? read_method(top["plan"])
                                    : inferred_method(*config.loop.controller, *config.loop.reference);
    if (top.has("plan") && top["plan"].has("tuning_scenarios")) {
      config.tuning_scenarios = read_perturbations(top["plan"]["tuning_scenarios"], config.loop.robot->dof());
    }
    return config;
  });
}

PlanConfig load_plan_config(const std::string& path, const std::vector<std::string>& preset_dirs) {
  const std::string text = read_file(path, "loop config");
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  return parse_plan_config(text, dir.empty() ? "." : dir.string(), preset_dirs, path);
}

Plan load_plan(const std::string& path, const std::vector<std::string>& preset_dirs,
               const std::function<bool()>& keep_going) {
  PlanConfig config = load_plan_config(path, preset_dirs);
  Plan plan;
  if (!config.method) {
    throw InvalidInputError(path + ": names no method the planner builds (its controller or reference is none of "
                            "the planner's); add `plan:` or run it as a loop config");
  }
  plan.method = *config.method;
  plan.scenarios = std::move(config.tuning_scenarios);
  plan.robot = std::move(config.loop.robot);
  plan.trajectory = std::move(config.loop.reference);
  plan.controller = std::move(config.loop.controller);
  plan.loop_options = config.loop.options;
  if (!plan.loop_options.hold_start) plan.loop_options.hold_start = plan.duration();
  const LoopLog log = plan.simulate(plan.loop_options.disturbances, keep_going);
  plan.metrics = evaluate(log, *plan.robot, *plan.loop_options.hold_start);
  return plan;
}

}  // namespace psofnn::io
