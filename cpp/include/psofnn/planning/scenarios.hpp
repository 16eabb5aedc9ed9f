#pragma once
//! Perturbed worlds of one move: a ScenarioPerturbation changes the plant (payload, joint stiffness
//! and damping, motor friction), the ripple (amplitude, phase, frequency), the sensor noise stream
//! and the hold. The planner tunes over a ScenarioFamily drawn from a seed; a plan is judged on
//! held-out perturbations outside that family (held_out_cases()).
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "psofnn/control/control_loop.hpp"

namespace psofnn {

//! A closed range [min, max] a value is drawn from uniformly (min == max: that value).
struct Interval {
  double min = 0.0;  //!< lower end (units of the field)
  double max = 0.0;  //!< upper end (units of the field)

  //! Throws InvalidInputError naming `where` unless both ends are finite, min <= max and
  //! min >= lowest.
  void validate(const std::string& where, double lowest) const;
};

//! One perturbation of a plan's scenario. Unset or empty fields keep the scenario's value.
struct ScenarioPerturbation {
  std::string name;                //!< label in reports
  std::optional<double> payload;   //!< tool payload [kg]
  VectorJ stiffness_scale;         //!< factor on each joint's stiffness [-]; empty: 1
  VectorJ damping_scale;           //!< factor on each joint's spring damping [-]; empty: 1
  VectorJ viscous_friction;        //!< motor-side viscous friction per joint [N m s/rad]
  VectorJ coulomb_friction;        //!< motor-side Coulomb friction per joint [N m]
  double ripple_scale = 1.0;       //!< factor on every sine disturbance's amplitude [-]
  double ripple_phase = 0.0;       //!< added to every sine disturbance's phase [rad]
  double ripple_frequency_scale = 1.0;  //!< factor on every sine disturbance's frequency [-]
  //! Sensor noise stream (the disturbance stream takes sensor_seed + 1).
  std::optional<std::uint64_t> sensor_seed;
  double extra_hold = 0.0;         //!< added to the hold after the move [s]

  //! Throws InvalidInputError naming `where`.<field> for a wrong size or value.
  void validate(int dof, const std::string& where = "perturbation") const;
  //! One line, e.g. "payload_0.25: payload=0.25 kg".
  std::string describe() const;
};

//! A plant model and loop options with a perturbation applied.
struct PerturbedScenario {
  RobotModel model;     //!< the plant (stiffness and damping scaled)
  LoopOptions options;  //!< payload, friction, ripple, seeds and log length changed
};

//! Applies p to the plant `model` and the loop options of a move (their sine disturbances are the
//! ripple). Joints without flexibility ignore the stiffness and damping scales.
PerturbedScenario perturb(const RobotModel& model, const LoopOptions& options, const ScenarioPerturbation& p);

//! Most scenarios a family holds (each multiplies every evaluation's simulated moves).
constexpr int kMaxTuningScenarios = 256;

//! The randomized scenario set a plan is tuned on: count scenarios, the nominal one first, the others
//! drawn once per plan from seed, independently per field (stiffness and damping per joint). The PSO
//! cost of a particle aggregates its cost over the set (see CostWeights and worst_weight).
struct ScenarioFamily {
  int count = 1;              //!< scenarios K, the nominal included (1: the nominal only; at most kMaxTuningScenarios)
  std::uint64_t seed = 7;     //!< stream of the draws (not the sensor seeds of the nominal scenario)
  //! Each quality term of the cost is (mean + worst_weight * worst) / (1 + worst_weight) over the
  //! set; the penalties (limits, saturation, faults) take their worst scenario [-].
  double worst_weight = 1.0;
  Interval payload{0.05, 0.2};             //!< tool payload [kg]
  Interval stiffness_scale{0.85, 1.15};    //!< per joint [-]
  Interval damping_scale{0.7, 1.4};        //!< per joint [-]
  Interval viscous_friction{0.0, 0.005};   //!< motor side, per joint [N m s/rad]
  Interval ripple_scale{0.5, 1.5};         //!< ripple amplitude factor [-]
  Interval ripple_phase{-0.7853981633974483, 0.7853981633974483};  //!< ripple phase offset [rad]
  Interval ripple_frequency_scale{0.9, 1.1};  //!< ripple frequency factor [-]
  double extra_hold = 0.0;  //!< longer hold of every drawn scenario [s]

  //! Throws InvalidInputError naming family.<field>.
  void validate(int dof) const;
  //! count perturbations: an empty one (the nominal scenario, named "nominal") and count - 1 draws
  //! named "tuning_<k>", each with a sensor seed of its own. The same for the same options.
  std::vector<ScenarioPerturbation> draw(int dof) const;
};

//! The documented held-out set, disjoint from the default ScenarioFamily: payload 0 and 0.3 kg,
//! stiffness x0.75 and x1.25, damping x0.5 and x2, ripple phase +pi/2 and +pi, ripple frequency x0.75
//! and x1.3, ripple amplitude x2, motor Coulomb friction 0.01 N m, another sensor seed, a 60 s hold,
//! and two combinations. See docs/tutorial.md, "Robust planning and held-out robustness".
std::vector<ScenarioPerturbation> held_out_cases(int dof);

//! The outcome of one perturbed run.
struct CaseResult {
  ScenarioPerturbation perturbation;       //!< what was changed
  bool faulted = false;                    //!< the loop entered its safe state
  FaultCode first_fault = FaultCode::None; //!< the fault that did it
  double fault_time = -1.0;                //!< its time [s]; -1 when none
  Metrics metrics;                         //!< section 6 metrics of the whole run
};

//! Mean and worst over the cases of the scalar tool metrics.
struct RobustnessSummary {
  double tool_rms_mm = 0.0;      //!< RMS tool displacement error (frame 3 on paper3) [mm]
  double tool_peak_mm = 0.0;     //!< [mm]
  double jitter_peak_mm = 0.0;   //!< peak residual jitter in the hold window [mm]
  double jitter_rms_mm = 0.0;    //!< [mm]
  double static_error_mm = 0.0;  //!< [mm]
  double max_rms_error = 0.0;    //!< largest per-joint RMS tracking error [rad]
};

//! A plan's robustness evaluation: one result per case, the number of faulted cases, mean and worst.
struct RobustnessReport {
  std::vector<CaseResult> cases;  //!< in the order given
  int faults = 0;                 //!< cases that faulted
  RobustnessSummary mean;         //!< over every case (faulted ones included)
  RobustnessSummary worst;        //!< the largest value of each field
};

//! Runs the controller unchanged on the reference in each perturbed scenario (cases in parallel,
//! each run deterministic). Throws InvalidInputError for an invalid or empty case list.
//! keep_going, when set, is called on the calling thread every 1,000 cycles; once it returns
//! false the evaluation stops and throws InterruptedError.
RobustnessReport evaluate_robustness(const RobotModel& model, const Trajectory& reference, const Controller& controller,
                                     const LoopOptions& options, const std::vector<ScenarioPerturbation>& cases,
                                     double settle_band_mm = 0.1,
                                     double vibration_cutoff_hz = kVibrationCutoffHz,
                                     const std::function<bool()>& keep_going = {});

// The cases file is read and written by psofnn/io/cases_file.hpp.

}  // namespace psofnn
