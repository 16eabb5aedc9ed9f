#pragma once
//! A saved plan is a loop config (psofnn_rt runs it) with the plan's method under
//! `plan: {controller: .., reference: .., tuned: .., tuning_scenarios: [..]}`, the last the
//! scenarios it was tuned on (a cases-file list, nominal first).
#include <string>
#include <vector>

#include "psofnn/planning/planner.hpp"

namespace psofnn::io {

//! The loop config of a plan; every number reads back to the same double, so the saved run
//! reproduces simulate() bit for bit.
std::string plan_to_yaml(const Plan& plan);
//! Writes plan_to_yaml(plan) to path; throws InvalidInputError when it cannot.
void save_plan(const Plan& plan, const std::string& path);
//! Reads a loop config back as a plan: robot, reference, controller, scenario and the tuning
//! scenarios when the file lists them; metrics re-simulated, no PSO history or scenario costs.
//! `plan: {method: NAME}` (a preset name, as written before) still reads; without `plan:` the
//! method follows from the controller and the reference.
Plan load_plan(const std::string& path, const std::vector<std::string>& preset_dirs = {});

}  // namespace psofnn::io
