#pragma once
//! A saved plan is a loop config (psofnn_rt runs it) with the plan's method under
//! `plan: {controller: .., reference: .., tuned: .., tuning_scenarios: [..]}`, the last the
//! scenarios it was tuned on (a cases-file list, nominal first).
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "psofnn/io/loop_config.hpp"
#include "psofnn/planning/planner.hpp"

namespace psofnn::io {

//! The loop config of a plan; every number reads back to the same double, so the saved run
//! reproduces simulate() bit for bit.
std::string plan_to_yaml(const Plan& plan);
//! Writes plan_to_yaml(plan) to path; throws InvalidInputError when it cannot.
void save_plan(const Plan& plan, const std::string& path);
//! A loop config file with its `plan:` map read as load_plan reads it, so that every reader of a
//! saved plan (load_plan, psofnn_rt, ControlLoop.from_yaml) accepts and refuses the same files.
struct PlanConfig {
  LoopConfig loop;                                   //!< robot, reference, controller, loop options
  //! `plan:`'s method, or inferred from the parts; unset when they are not ones the planner builds
  //! (the config still runs as a loop, in psofnn_rt or ControlLoop.from_yaml; load_plan refuses it).
  std::optional<PlanMethod> method;
  std::vector<ScenarioPerturbation> tuning_scenarios;  //!< `plan.tuning_scenarios`, nominal first (may be empty)
};
//! The PlanConfig of config text; relative robot paths start at base_dir, errors start with `source`.
PlanConfig parse_plan_config(std::string_view text, const std::string& base_dir,
                             const std::vector<std::string>& preset_dirs, std::string_view source);
//! The PlanConfig of a file; relative robot paths start at its folder.
PlanConfig load_plan_config(const std::string& path, const std::vector<std::string>& preset_dirs = {});
//! Reads a loop config back as a plan: robot, reference, controller, scenario and the tuning
//! scenarios when the file lists them; metrics re-simulated, no PSO history or scenario costs.
//! Without `plan:` (a hand-written loop config) the method follows from the controller and the
//! reference. keep_going: as for Plan::simulate (the re-simulation of a long plan can take seconds).
Plan load_plan(const std::string& path, const std::vector<std::string>& preset_dirs = {},
               const std::function<bool()>& keep_going = [] { return true; });

}  // namespace psofnn::io
