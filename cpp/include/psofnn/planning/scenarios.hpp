#pragma once
//! Perturbed worlds of a move: a ScenarioPerturbation changes the plant (payload, joint stiffness
//! and damping, motor friction), the ripple (amplitude, phase, frequency), the encoders (noise
//! stream and level, resolution, delay), the hold, the move itself, and adds events in the hold (a
//! bump, a payload change). The planner tunes over a ScenarioFamily drawn from a seed; a plan is
//! judged on held-out perturbations outside that family (held_out_cases()) and on other moves
//! (held_out_moves()).
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "psofnn/control/control_loop.hpp"
#include "psofnn/planning/move.hpp"

namespace psofnn {

//! A closed range [min, max] a value is drawn from uniformly (min == max: that value).
struct Interval {
  double min = 0.0;  //!< lower end (units of the field)
  double max = 0.0;  //!< upper end (units of the field)

  //! Throws InvalidInputError naming `where` unless both ends are finite, min <= max and
  //! min >= lowest.
  void validate(const std::string& where, double lowest) const;
};

//! A link-side torque pulse on one joint in the hold (a bump against the arm or the instrument).
struct TorquePulse {
  double time = 0.0;       //!< start after the move's end [s], in [0, 1e4]
  double duration = 0.05;  //!< [s], in (0, 1e4]
  int joint = 0;           //!< joint index
  double amplitude = 0.0;  //!< torque on the link [N m], |amplitude| <= 1e6
};

//! Fewest and most encoder counts per revolution a perturbation accepts [-].
constexpr std::int64_t kMinEncoderCounts = 16;
constexpr std::int64_t kMaxEncoderCounts = std::int64_t{1} << 31;
//! Largest factor on the encoder noise a perturbation accepts [-].
constexpr double kMaxNoiseScale = 1e4;

//! One perturbation of a plan's scenario. Unset or empty fields keep the scenario's value. The
//! times of the hold's events count from the move's end (the loop's hold_start).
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
  std::optional<TorquePulse> bump;  //!< a link-side torque pulse in the hold
  //! The payload becomes mass [kg] at time [s] after the move's end (an instrument swap); time in
  //! [0, 1e4]
  std::optional<PayloadChange> payload_change;
  //! Encoder counts per revolution, every encoder (quantization = 2 pi / counts) [-], in
  //! [kMinEncoderCounts, kMaxEncoderCounts]
  std::optional<std::int64_t> encoder_counts;
  //! Measurement delay [cycles], in [0, kMaxSensorDelayCycles]
  std::optional<int> delay_cycles;
  double noise_scale = 1.0;  //!< factor on the link and motor encoder noise sigma [-], in [0, kMaxNoiseScale]
  //! Another move in place of the plan's: the method's reference rule makes its reference; the hold
  //! keeps its length and the ripple stops at the new move's end
  std::optional<Move> move;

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
//! ripple). Joints without flexibility ignore the stiffness and damping scales. A bump, a payload
//! change or another move needs options.hold_start (the move's end) set; the events must start
//! within the run, the move's ends lie within the joint limits.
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
  //! Drawn scenarios tuning_1 .. tuning_<moves> also make another move (draw_move() around the
  //! planned one, from a stream of their own), in [0, count - 1]: 0 tunes for the planned move only
  int moves = 0;
  double move_spread = 0.3;  //!< how far a drawn move reaches beyond the planned move's span [rad]

  //! Throws InvalidInputError naming family.<field>.
  void validate(int dof) const;
  //! count perturbations: an empty one (the nominal scenario, named "nominal") and count - 1 draws
  //! named "tuning_<k>", each with a sensor seed of its own, the first `moves` with a move around
  //! `planned`. The same for the same options.
  std::vector<ScenarioPerturbation> draw(const RobotModel& model, const Move& planned) const;
};

//! The documented held-out set, disjoint from the default ScenarioFamily: payload 0 and 0.3 kg,
//! stiffness x0.75 and x1.25, damping x0.5 and x2, ripple phase +pi/2 and +pi, ripple frequency x0.75
//! and x1.3, ripple amplitude x2, motor Coulomb friction 0.01 N m, another sensor seed, a 60 s hold,
//! two combinations, then the hold's disturbances: a 0.5 N m, 50 ms link-side bump on joint 2 (the
//! last joint of a smaller arm) and an instrument swap to 0.3 kg, each 0.5 s into a hold 1 s longer,
//! 4096-count encoders, a 2-cycle measurement delay and 20 x the encoder noise. The first 16 keep
//! their order, so results of the earlier set compare case by case. See docs/tutorial.md, "Robust
//! planning and held-out robustness".
std::vector<ScenarioPerturbation> held_out_cases(int dof);

//! count held-out moves "move_1" .. around `planned` (draw_move() with `spread`), from a stream no
//! tuning family draws from; nothing else changed.
std::vector<ScenarioPerturbation> held_out_moves(const RobotModel& model, const Move& planned, int count = 5,
                                                 std::uint64_t seed = 1, double spread = 0.3);

//! The reference a plan's method makes for another move (Plan::reference_for).
using MoveReference = std::function<std::unique_ptr<Trajectory>(const Move&)>;

//! The outcome of one perturbed run.
struct CaseResult {
  ScenarioPerturbation perturbation;       //!< what was changed
  bool faulted = false;                    //!< the loop entered its safe state
  FaultCode first_fault = FaultCode::None; //!< the fault that did it
  double fault_time = -1.0;                //!< its time [s]; -1 when none
  Metrics metrics;                         //!< section 6 metrics of the whole run
  //! largest |qd| of any joint over the last kEndWindow of the run left to itself: kRunOn past its
  //! configured end, and a faulted one until brake_delay + kFaultSettle after its fault [rad/s]
  double end_speed = 0.0;
  double end_range = 0.0;  //!< largest peak-to-peak q of any joint over that run's last kEndRangeWindow [rad]
  FaultCode run_on_fault = FaultCode::None;  //!< a first fault in that run-on (not in `faulted`)
  double limit_excess = 0.0;  //!< largest excursion of any joint beyond its position limits [rad]; 0 inside
};

//! The end of a run whose end_speed is judged [s] (or the whole run when shorter).
constexpr double kEndWindow = 0.1;
//! The end of a run whose end_range is judged [s]: a joint that keeps swinging or turning shows a
//! range there, one that merely chatters a small one.
constexpr double kEndRangeWindow = 0.5;
//! How long a run goes on past its configured end before its end state is judged [s]: time for the
//! hold's motion check (hold_motion_time 2 s) to see an oscillation that outlasts the run, and for
//! its brake (brake_delay 2 s) and kFaultSettle. The metrics stay those of the configured run.
constexpr double kRunOn = 6.0;
//! How long a faulted run is given after its brake's delay before its end state is judged [s]:
//! the safe state's goal of rest within 1.5 s (docs/safety.md).
constexpr double kFaultSettle = 1.5;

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
//! each run deterministic); a case with a move runs reference_for(move) instead. Throws
//! InvalidInputError for an invalid or empty case list, or a move without reference_for.
//! keep_going, when set, is called on the calling thread every 1,000 cycles; once it returns
//! false the evaluation stops and throws InterruptedError.
RobustnessReport evaluate_robustness(const RobotModel& model, const Trajectory& reference, const Controller& controller,
                                     const LoopOptions& options, const std::vector<ScenarioPerturbation>& cases,
                                     double settle_band_mm = kSettleBandMm,
                                     double vibration_cutoff_hz = kVibrationCutoffHz,
                                     const std::function<bool()>& keep_going = {},
                                     const MoveReference& reference_for = {});

// The cases file is read and written by psofnn/io/cases_file.hpp.

}  // namespace psofnn
