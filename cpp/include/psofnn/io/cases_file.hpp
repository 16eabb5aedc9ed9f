#pragma once
//! The cases file of held-out robustness scenarios: a YAML list of maps with the keys of
//! ScenarioPerturbation (name required; a per-joint vector takes one number per joint or one
//! number for all), e.g.
//!   - {name: heavy, payload: 0.3, stiffness_scale: [0.8, 0.8, 0.7]}
//!   - {name: long_hold, extra_hold: 100, sensor_seed: 5}
//! Errors name the key path ("cases[1].payload: ...").
#include <string>
#include <string_view>
#include <vector>

#include "psofnn/io/yaml.hpp"
#include "psofnn/planning/scenarios.hpp"

namespace psofnn::io {

//! The cases of the list at `key` (at least one).
std::vector<ScenarioPerturbation> read_perturbations(const Key& key, int dof);
std::vector<ScenarioPerturbation> parse_perturbations(std::string_view text, int dof, std::string_view source = "cases");
std::vector<ScenarioPerturbation> load_perturbations(const std::string& path, int dof);
//! The list read_perturbations reads back to the same cases (exact numbers).
YAML::Node write_perturbations(const std::vector<ScenarioPerturbation>& cases);
std::string perturbations_to_yaml(const std::vector<ScenarioPerturbation>& cases);

}  // namespace psofnn::io
