#pragma once
//! A planned move (docs/design.md §5–7): the reference, the tuned controller and the scenario, which
//! simulates itself, with the PSO's history and results (psofnn/io/plan_file.hpp saves it as the
//! loop config psofnn_rt runs).
#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "psofnn/control/control_loop.hpp"
#include "psofnn/learning/pso.hpp"
#include "psofnn/planning/cost.hpp"
#include "psofnn/planning/planner_options.hpp"
#include "psofnn/planning/scenarios.hpp"

namespace psofnn {

//! A planned move: reference, tuned controller, scenario, PSO history and results.
//! Copies share the immutable reference, controller and robot.
struct Plan {
  PlanMethod method;                                 //!< how it was planned
  std::shared_ptr<const RobotModel> robot;           //!< plant and nominal model (no payload)
  std::shared_ptr<const Trajectory> trajectory;      //!< the reference to track
  std::shared_ptr<const Controller> controller;      //!< tuned controller, before online learning
  LoopOptions loop_options;                          //!< scenario: period, steps, plant, sensors, disturbances
  Eigen::VectorXd decision;                          //!< best PSO position (empty without PSO)
  std::vector<std::string> decision_names;           //!< one name per decision entry
  Eigen::VectorXd decision_lower;                    //!< the PSO box the decision was searched in
  Eigen::VectorXd decision_upper;                    //!< (empty without PSO)
  //! The PSO run: history, evaluations, iterations, why it stopped (all zero or empty without PSO).
  PsoResult pso{};
  Metrics metrics;                                   //!< docs/design.md §6 metrics of simulate()
  CostBreakdown cost;                                //!< cost of simulate() with the plan's weights
  Metrics baseline;                                  //!< the untuned PID's metrics (the normalization)
  CostBreakdown baseline_cost;                       //!< the untuned PID's cost (each quality term = its weight)
  std::vector<ScenarioPerturbation> scenarios;       //!< the tuning set (nominal first); load() reads it back
  std::vector<CostBreakdown> scenario_costs;         //!< the plan's cost in each tuning scenario
  double seconds = 0.0;                              //!< wall time of plan() [s]
  //! What a user should know before running the plan (plan_warnings()), one sentence each; not
  //! saved: a loaded plan has none.
  std::vector<std::string> warnings;

  //! Where the move starts: the trajectory's start [rad].
  Eigen::VectorXd q_start() const;
  //! Where it ends: the trajectory's goal [rad].
  Eigen::VectorXd q_goal() const;
  //! The move's duration: the trajectory's [s].
  double duration() const;
  //! The hold after the move: the rest of the loop's steps, max(0, (steps - 1) period - duration()) [s].
  double hold() const;

  //! The nominal run (bit for bit what psofnn_rt gives for the saved plan).
  LoopLog simulate() const;
  //! The same run under other disturbances.
  LoopLog simulate(const DisturbanceOptions& disturbances) const;
  //! The same, asking keep_going after every cycle; throws InterruptedError when it returns false.
  LoopLog simulate(const DisturbanceOptions& disturbances, const std::function<bool()>& keep_going) const;
  //! The plan, unchanged, in each perturbed scenario (default: held_out_cases()); a case with a
  //! move runs reference_for(move); keep_going as for evaluate_robustness.
  RobustnessReport robustness(const std::vector<ScenarioPerturbation>& cases = {}, double settle_band_mm = kSettleBandMm,
                              double vibration_cutoff_hz = kVibrationCutoffHz,
                              const std::function<bool()>& keep_going = {}) const;
  //! The reference the plan's method makes for another move (ends within the joint limits): a
  //! B-spline keeps the tuned offsets from its quintic, each joint's scaled by the ratio of the
  //! travels; an S-curve, ZVD or quintic is made for the move afresh. For the planned move it is the
  //! plan's own reference.
  std::unique_ptr<Trajectory> reference_for(const Move& move) const;
  //! The loop simulate() runs, before its first cycle (to run it in parts, e.g. checking for Ctrl-C).
  std::unique_ptr<ControlLoop> make_loop(const DisturbanceOptions& disturbances) const;
};  // saved and loaded by psofnn/io/plan_file.hpp

//! What the planner says about a planned move, from its costs: a cost above the untuned PID's, a
//! reference that leaves a joint limit, a loop that faults (a measured angle beyond its limit is a
//! fault), each with the number of tuning scenarios.
std::vector<std::string> plan_warnings(const Plan& plan);

}  // namespace psofnn
