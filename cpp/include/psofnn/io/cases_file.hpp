#pragma once
//! The cases file of held-out robustness scenarios: a YAML list of maps with the keys of
//! ScenarioPerturbation (name required; a per-joint vector takes one number per joint or one
//! number for all), e.g.
//!   - {name: heavy, payload: 0.3, stiffness_scale: [0.8, 0.8, 0.7]}
//!   - {name: long_hold, extra_hold: 100, sensor_seed: 5}
//!   - {name: bump, bump: {time: 0.5, duration: 0.05, joint: 2, amplitude: 0.5}, extra_hold: 1}
//!   - {name: swap, payload_change: {time: 0.5, mass: 0.3}}
//!   - {name: coarse_slow_noisy, encoder_counts: 4096, delay_cycles: 2, noise_scale: 20}
//! The times of bump and payload_change count from the move's end; bump.duration defaults to 0.05 s.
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
