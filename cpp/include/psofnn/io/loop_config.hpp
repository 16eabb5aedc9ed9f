#pragma once
//! The loop config file (YAML) that psofnn_rt runs and Plan.save writes:
//!
//!   robot: paper3                 # preset name, a robot file path (relative to this file) or a map
//!   plant: {flexible: true, payload: 0.1, viscous_friction: 0.0, coulomb_friction: 0.0,
//!           coulomb_velocity: 0.001, substeps: 1, velocity_limit: 1000,
//!           brake_torque: 2 tau_max, brake_frequency_hz: 50}
//!   sensors: {noise: 2.0e-5, link_noise: .., motor_noise: .., quantization: 0,
//!             velocity_cutoff_hz: 200, seed: 1}
//!   disturbances:
//!     seed: 2
//!     torques:                    # type sine|step|noise, joint: index or all, side: motor|link
//!       - {type: sine, amplitude: 0.05, frequency_hz: 3, phase: 0, joint: all, start: 0, stop: 1.5}
//!     payload_changes: [{time: 2.0, mass: 0.3}]
//!   faults: [{type: sensor_nan|sensor_missing|sensor_stuck, encoder: link|motor, joint: 0, start: 1.0, stop: 1.1},
//!            {type: sensor_jump, offset: 0.5, ...}, {type: sensor_drift, rate: 0.2, ...}]   # [rad], [rad/s]
//!   safety: {mode: hold|zero_torque, kp: 20, kd: 1, torque_tolerance: 1e-9, joint_limit_margin: 0,
//!            deflection_limit: 1.5, stuck_time: 0.05, stuck_torque: 0.5, speed_limit: 8,
//!            tracking_limit: 1.5, saturation_time: 0.2, monitor_angle: 0.25, monitor_speed: 1,
//!            brake_delay: 2}   # any threshold .inf: that check off
//!   controller:                   # type pid | computed_torque | fnn
//!     type: fnn
//!     kp: [40, 40, 10]            # a number is used for every joint
//!     kd: [1, 1, 0.3]
//!     learning_rate: 0.01
//!     learning: {leakage: 0.01, normalized: true, dead_zone: 0, memberships: false, projection: true,
//!                weight_range: 0.2}       # the defaults
//!     network: {...}              # FuzzyNeuralNetwork::to_yaml, a list of them (one per joint),
//!                                 # or rules/seed/error_range/rate_range/per_joint
//!   reference:                    # type quintic | bspline | scurve | shaped
//!     {type: quintic, q0: [0, 0.3, -0.6], qf: [1.0, 0.9, -1.2], duration: 1.5}
//!   period: 0.001
//!   steps: 3000
//!   hold_start: 1.5               # default: the reference's duration
//!   plan: {controller: fnn, reference: bspline, tuned: true}   # a saved plan's method (io/plan_file
//!                                 # reads it); the loop ignores it
//!
//! Every error names the key path, e.g. "controller.kp[2]: must be finite and >= 0, got -1".
//! The readers and the writers of every part sit side by side here.
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "psofnn/control/control_loop.hpp"
#include "psofnn/control/controller_spec.hpp"
#include "psofnn/trajectory/reference_spec.hpp"
#include "psofnn/io/yaml.hpp"

namespace psofnn::io {

//! Everything a loop config describes, ready to build a ControlLoop.
struct LoopConfig {
  std::unique_ptr<RobotModel> robot;       //!< the robot (rigid when plant.flexible is false)
  std::unique_ptr<Trajectory> reference;   //!< the reference move
  std::unique_ptr<Controller> controller;  //!< configured on `robot` (the nominal model)
  LoopOptions options;                     //!< period, steps, plant, sensors, disturbances, ...

  //! A loop over copies of these parts.
  std::unique_ptr<ControlLoop> make_loop() const;
};

//! A config from its root map. base_dir: where relative robot paths start; preset_dirs: folders
//! searched for "<name>.yaml" when `robot` is a bare name. Throws InvalidInputError naming the key.
LoopConfig read_loop_config(const Key& root, const std::string& base_dir = ".",
                            const std::vector<std::string>& preset_dirs = {});
//! read_loop_config of config text; errors start with `source`.
LoopConfig parse_loop_config(std::string_view text, const std::string& base_dir = ".",
                             const std::vector<std::string>& preset_dirs = {},
                             std::string_view source = "<string>");
//! The folders searched for robot presets, in order: `first` (e.g. psofnn_rt's --data-dir), then
//! $PSOFNN_DATA_DIR when set and not empty, then `installed` (the package's presets). psofnn_rt and
//! the Python package search alike.
std::vector<std::string> preset_search_path(std::vector<std::string> first, const std::vector<std::string>& installed);
//! Reads a config file; relative robot paths start at its folder.
LoopConfig load_loop_config(const std::string& path, const std::vector<std::string>& preset_dirs = {});

//! The loop option keys (period, steps, hold_start, plant, sensors, disturbances, faults, safety)
//! of a map (an undefined key reads as the defaults); other keys are rejected and
//! `plant.flexible` is not accepted here.
LoopOptions read_loop_options(const Key& root, int dof);
//! The `disturbances:` map alone.
DisturbanceOptions read_disturbances(const Key& key);
//! The spec of the map of `controller:` (its `type:` tag names the alternative, its keys the fields of
//! the alternative's table), validated for the nominal model.
ControllerSpec read_controller_spec(const Key& key, const RobotModel& nominal);
//! make_controller of read_controller_spec.
std::unique_ptr<Controller> read_controller(const Key& key, const RobotModel& nominal);
//! The spec of the map of `reference:` (scurve limits default to the model's), checked by building it.
ReferenceSpec read_reference_spec(const Key& key, const RobotModel& model);
//! make_reference of read_reference_spec.
std::unique_ptr<Trajectory> read_reference(const Key& key, const RobotModel& model);
//! The map of `reference:` that read_reference_spec reads back to this spec, bit for bit, on
//! `model` (S-curve limits equal to the model's are left out).
YAML::Node write_reference_spec(const ReferenceSpec& spec, const RobotModel& model);
//! write_reference_spec of the reference's spec().
YAML::Node write_reference(const Trajectory& reference, const RobotModel& model);
//! The networks of `controller.network`: a saved network, a list of saved networks (one per joint),
//! or rules/seed/error_range/rate_range/per_joint.
std::vector<FuzzyNeuralNetwork> read_networks(const Key& key, int dof);

//! The loop option keys of `options` added to `root` (plant.flexible from `flexible`).
void write_loop_options(YAML::Node& root, const LoopOptions& options, bool flexible);
//! The map of `disturbances:`.
YAML::Node write_disturbances(const DisturbanceOptions& disturbances);
//! The map of `controller:` that read_controller_spec reads back to this spec.
YAML::Node write_controller_spec(const ControllerSpec& spec);
//! write_controller_spec of the controller's spec().
YAML::Node write_controller(const Controller& controller);

}  // namespace psofnn::io
