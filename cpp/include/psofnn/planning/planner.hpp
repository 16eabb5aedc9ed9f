#pragma once
//! The PSO-NN planner (docs/design.md §5–7): builds the scenario of a move, tunes a controller (and
//! optionally the reference's shape) with the adaptive PSO on whole simulated moves, and returns a Plan
//! that simulates itself (psofnn/io/plan_file.hpp saves it as the loop config psofnn_rt runs).
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "psofnn/algorithm/kinematics.hpp"
#include "psofnn/control/control_loop.hpp"
#include "psofnn/learning/pso.hpp"
#include "psofnn/planning/scenarios.hpp"

namespace psofnn {

//! What a plan tunes and tracks. Every method runs the same scenario and, where it has parameters,
//! the same PSO budget.
enum class PlanMethod {
  PsoNn,           //!< FNN controller tuned by the PSO, B-spline reference shaped by default
  Pid,             //!< PSO-tuned PID on the quintic reference
  PidLink,         //!< PSO-tuned PID plus a link-side PD (the FNN controller's measurements), quintic
  ComputedTorque,  //!< PSO-tuned computed torque (nominal model, no payload) on the quintic
  Fnn,             //!< FNN controller at its default initialization, learning online; no PSO
  Quintic,         //!< reference variant: the quintic tracked by the PSO-tuned PID (same as Pid)
  SCurve,          //!< reference variant: jerk-limited double-S profile tracked by the PSO-tuned PID
  Zvd,             //!< reference variant: ZVD-shaped quintic (first mode at the goal) tracked by the PSO-tuned PID
};

std::string to_string(PlanMethod method);
//! "pso_nn", "pid", "pid_link", "computed_torque", "fnn", "quintic", "scurve", "zvd"; InvalidInputError
//! otherwise.
PlanMethod plan_method_from_string(const std::string& name);

//! Which part of the FNN controller's parameter vector the PSO searches (the rest stays at its
//! default initialization). Whatever is searched, the network keeps learning online from there.
enum class FnnSearch {
  All,         //!< gains, learning rate, centres, widths and output weights
  Membership,  //!< gains, learning rate, centres and widths; the weights start at zero
  Gains,       //!< kp, kd and the learning rate only
};

std::string to_string(FnnSearch search);
//! "all", "membership", "gains"; InvalidInputError otherwise.
FnnSearch fnn_search_from_string(const std::string& name);

//! One sinusoidal torque ripple component, applied on every joint (motor side) while moving.
struct RippleTerm {
  double amplitude = 0.0;     //!< [N m]
  double frequency_hz = 0.0;  //!< [Hz]
};

//! The simulated world of docs/design.md §5 (defaults: the paper3 scenario).
struct ScenarioOptions {
  double period = 1e-3;   //!< control period [s]
  bool flexible = true;   //!< plant with the robot's joint flexibility; false: its rigid variant
  double payload = 0.1;   //!< unmodelled point payload at the tool [kg]
  //! Ripple on every joint for 0 <= t < duration [N m, Hz].
  std::vector<RippleTerm> ripple{{0.05, 3.0}, {0.02, 7.0}};
  std::vector<TorqueDisturbance> extra_disturbances;  //!< further torques (steps, noise, ...) as given
  double encoder_noise = 2e-5;        //!< sigma of every motor and link encoder [rad]
  double velocity_cutoff_hz = 200.0;  //!< low-pass of the speed estimates [Hz]
  int substeps = 1;                   //!< RK4 steps per control period
  std::uint64_t seed = 1;             //!< sensor noise stream; the disturbance stream uses seed + 1
  //! The randomized set the PSO tunes on (this scenario first); count 1: this scenario only.
  ScenarioFamily family;

  //! Throws InvalidInputError naming scenario.<field>.
  void validate(int dof) const;
};

//! Weights of the PSO cost. Every quality term is normalized by the same term of the untuned
//! baseline (the default PID on the quintic reference in the same scenario, simulated once per
//! plan and scenario), so 1.0 means "as good as the untuned PID" and the default weights trade
//! comparable numbers. Per-joint and per-link terms are averaged over the joints or links after
//! normalization. Over a scenario set (ScenarioFamily) each quality term aggregates as
//! (mean + w worst) / (1 + w) and each penalty as its worst scenario, so a fault in any scenario
//! costs at least fault_penalty.
struct CostWeights {
  double tracking = 1.0;           //!< RMS joint tracking error (link side), per joint [-]
  //! RMS end displacement error of each link frame that moves in the reference (a frame on a base
  //! axis never does and is left out) [-]
  double end_displacement = 1.0;
  double jitter_peak = 0.5;        //!< peak tool vibration (above the cut-off) in the hold window [-]
  double jitter_rms = 0.5;         //!< RMS of the same [-]
  double static_error = 0.5;       //!< static tool error (the slow trend's final offset) [-]
  double torque_smoothness = 0.25; //!< mean |d tau|/dt per joint [-]
  //! Added once when the reference leaves a joint limit (q, qd, qdd, jerk) or a measured angle its
  //! range, plus this times the fraction of cycles concerned [-].
  double limit_penalty = 100.0;
  //! Times the fraction of cycles with some joint's command at its torque limit [-].
  double saturation_penalty = 10.0;
  //! Added once when the loop faulted (sensor, controller, diverged plant), plus this times the
  //! fraction of the planned run spent in the safe state; cycles a halted run did not reach count as
  //! faulted, and every fraction is over the planned cycles [-].
  double fault_penalty = 1000.0;

  //! Throws InvalidInputError naming weights.<field> (each finite and >= 0).
  void validate() const;
};

//! The weighted terms of one cost evaluation; total is their sum.
struct CostBreakdown {
  double tracking = 0.0;           //!< weighted normalized tracking term [-]
  double end_displacement = 0.0;   //!< [-]
  double jitter_peak = 0.0;        //!< [-]
  double jitter_rms = 0.0;         //!< [-]
  double static_error = 0.0;       //!< [-]
  double torque_smoothness = 0.0;  //!< [-]
  double limit = 0.0;              //!< joint-limit penalty [-]
  double saturation = 0.0;         //!< torque-saturation penalty [-]
  double fault = 0.0;              //!< fault penalty [-]
  double total = 0.0;              //!< the PSO's cost [-]
};

//! Everything a planner does, with safe defaults. Empty gain vectors are derived per joint from the
//! inertia the joint's motor drives at the start pose, J_j = M_jj(q_start) + B_j (link-side mass
//! matrix of the nominal model plus the rotor inertia), and one closed-loop bandwidth w = 2 pi
//! bandwidth_hz: kp = J w^2, kd = 2 damping_ratio J w, ki = kp / integral_time. So the untuned
//! baseline has the same dynamics on every joint of every robot, whatever its torque limits.
struct PlannerOptions {
  PlanMethod method = PlanMethod::PsoNn;  //!< what to tune and track
  ScenarioOptions scenario;                //!< plant, disturbances, sensors
  //! Budget and swarm: particles 30, iterations 1500, and the adaptive inertia rule with the library's
  //! other PSO defaults: on the planner's costs it beat the library's linear rule, eq 29 as printed
  //! and the previous c1 = c2 = 2, clamp 0.2 (README, PSO benchmarks).
  PsoOptions pso = [] {
    PsoOptions o;
    o.inertia = InertiaRule::Adaptive;
    return o;
  }();
  CostWeights weights;                     //!< cost terms
  //! The PSO also moves the B-spline interior control points; unset: on for pso_nn only.
  //! Not available for scurve and zvd (their shape is the point of the comparison).
  std::optional<bool> shape_trajectory;
  int interior_points = 4;       //!< free B-spline control points when shaping (>= 1)
  //! Search half-width of each interior point around the quintic's, as a fraction of the joint's
  //! travel |qf - q0| (at least 0.01 rad) [-].
  double interior_range = 0.1;
  FnnSearch fnn_search = FnnSearch::All;  //!< the FNN parameters the PSO searches
  //! Search box of the FNN output weights, as a fraction of the controller's own box (+-tau_max):
  //! a rule's weight is a torque, and a random particle should not apply the full actuator range [-].
  double fnn_weight_range = 0.1;
  int rules = 15;                   //!< fuzzy rules of the FNN
  std::uint64_t fnn_seed = 0;       //!< default initialization's Latin-hypercube stream
  double error_range = 0.05;        //!< default centres span +-error_range on the angle errors [rad]
  double rate_range = 0.5;          //!< and +-rate_range on the rate errors [rad/s]
  double fnn_learning_rate = 1e-3;  //!< online learning rate of the default FNN [-]
  //! Leakage, normalized rate and dead zone of the FNN's online learning (FnnControllerOptions').
  LearningRule fnn_learning = FnnControllerOptions().learning;
  bool fnn_projection = true;  //!< project the learned network onto its box (FnnControllerOptions)
  VectorJ kp;     //!< motor-side PD stiffness of pid/fnn/pso_nn [N m/rad]; empty: J w^2
  VectorJ ki;     //!< PID integral gain on the link-side error [N m/(rad s)]; empty: kp / integral_time
  VectorJ kd;     //!< motor-side PD damping [N m s/rad]; empty: 2 damping_ratio J w
  VectorJ ct_kp;  //!< computed-torque outer stiffness [1/s^2]; empty: w^2
  VectorJ ct_kd;  //!< computed-torque outer damping [1/s]; empty: 2 damping_ratio w
  double bandwidth_hz = 6.0;    //!< closed-loop bandwidth of the default gains [Hz]
  double damping_ratio = 0.6;   //!< damping ratio of the default gains [-]
  double integral_time = 2.0;   //!< integral time of the default PID [s]
  //! Search box of every controller gain: [0, gain_range x its default] (for the link-side gains of
  //! pid_link, which start at 0: x the motor-side default) [-].
  double gain_range = 16.0;
  //! Search box of the PID's integral gains: [0, integral_range x their default]. Wider than
  //! gain_range because the default integral time is long: at 16 x the tuned ki rested on the bound [-].
  double integral_range = 64.0;
  double settle_band_mm = 0.1;  //!< settling band of the metrics [mm]
  //! Cut-off between slow drift and vibration of the hold-window metrics (0: linear detrend) [Hz].
  double vibration_cutoff_hz = kVibrationCutoffHz;

  //! Throws InvalidInputError naming the first invalid field.
  void validate(int dof) const;
  //! Whether this method shapes the reference (the optional resolved).
  bool shapes_trajectory() const;
  std::string describe() const;
};

//! A planned move: reference, tuned controller, scenario, PSO history and results.
//! Copies share the immutable reference, controller and robot.
struct Plan {
  PlanMethod method = PlanMethod::PsoNn;             //!< how it was planned
  std::shared_ptr<const RobotModel> robot;           //!< plant and nominal model (no payload)
  std::shared_ptr<const Trajectory> trajectory;      //!< the reference to track
  std::shared_ptr<const Controller> controller;      //!< tuned controller, before online learning
  std::string reference_yaml;                        //!< the reference's YAML map (rebuilds it exactly)
  LoopOptions loop_options;                          //!< scenario: period, steps, plant, sensors, disturbances
  Eigen::VectorXd q_start;                           //!< [rad]
  Eigen::VectorXd q_goal;                            //!< [rad]
  double duration = 0.0;                             //!< move duration [s]
  double hold = 0.0;                                 //!< hold after the move [s]
  Eigen::VectorXd decision;                          //!< best PSO position (empty without PSO)
  std::vector<std::string> decision_names;           //!< one name per decision entry
  Eigen::VectorXd decision_lower;                    //!< the PSO box the decision was searched in
  Eigen::VectorXd decision_upper;                    //!< (empty without PSO)
  std::vector<double> history;                       //!< best cost after each PSO iteration
  int evaluations = 0;                               //!< PSO objective calls
  int iterations = 0;                                //!< PSO iterations done
  int converged_iteration = 0;                       //!< first iteration within 1 % of the final best
  bool stopped_early = false;                        //!< the progress callback stopped the PSO
  PsoStop pso_stop = PsoStop::Iterations;            //!< why the PSO ended (after `iterations`)
  Metrics metrics;                                   //!< docs/design.md §6 metrics of simulate()
  CostBreakdown cost;                                //!< cost of simulate() with the plan's weights
  Metrics baseline;                                  //!< the untuned PID's metrics (the normalization)
  CostBreakdown baseline_cost;                       //!< the untuned PID's cost (each quality term = its weight)
  std::vector<ScenarioPerturbation> scenarios;       //!< the tuning set (nominal first); empty after load()
  std::vector<CostBreakdown> scenario_costs;         //!< the plan's cost in each tuning scenario
  double seconds = 0.0;                              //!< wall time of plan() [s]

  //! The nominal run (bit for bit what psofnn_rt gives for the saved plan).
  LoopLog simulate() const;
  //! The same run under other disturbances.
  LoopLog simulate(const DisturbanceOptions& disturbances) const;
  //! The plan, unchanged, in each perturbed scenario (default: held_out_cases()); keep_going as
  //! for evaluate_robustness.
  RobustnessReport robustness(const std::vector<ScenarioPerturbation>& cases = {}, double settle_band_mm = 0.1,
                              double vibration_cutoff_hz = kVibrationCutoffHz,
                              const std::function<bool()>& keep_going = {}) const;
  //! The loop simulate() runs, before its first cycle (to run it in parts, e.g. checking for Ctrl-C).
  std::unique_ptr<ControlLoop> make_loop(const DisturbanceOptions& disturbances) const;
};  // saved and loaded by psofnn/io/plan_file.hpp

//! Natural frequency and damping ratio of a vibration mode.
struct Mode {
  double frequency_hz = 0.0;   //!< undamped natural frequency [Hz]
  double damping_ratio = 0.0;  //!< [-]
};

//! The PSO problem of one move: the box, the initial guess (the method's untuned controller and the
//! quintic's interior points) and the cost of a decision vector, each evaluated on its worker's own
//! control loop, built once. Made by Planner::problem().
class PlanProblem {
 public:
  struct Impl;
  explicit PlanProblem(std::unique_ptr<Impl> impl);
  PlanProblem(PlanProblem&&) noexcept;
  PlanProblem& operator=(PlanProblem&&) noexcept;
  ~PlanProblem();

  //! Decision entries: the searched controller parameters, then the interior points (row-major).
  int dimension() const;
  const Eigen::VectorXd& lower() const;
  const Eigen::VectorXd& upper() const;
  const Eigen::VectorXd& initial_guess() const;
  const std::vector<std::string>& names() const;
  //! Whether the method has anything to tune (the untuned FNN has not).
  bool tunes() const;
  //! The untuned PID's metrics, which normalize every cost term.
  const Metrics& baseline() const;
  //! The untuned PID's cost.
  const CostBreakdown& baseline_cost() const;
  //! The tuning scenarios (nominal first), each simulated by every cost() call.
  const std::vector<ScenarioPerturbation>& scenarios() const;

  //! Builds `count` >= 1 independent workspaces (allocates).
  void set_workers(int count);
  int workers() const;
  //! Cost of decision x on worker `worker`: sets the controller parameters and interior points,
  //! resets and runs the whole move in every scenario, evaluates and aggregates. Allocation-free;
  //! x must lie in the box.
  double cost(const Eigen::Ref<const Eigen::VectorXd>& x, int worker = 0);
  //! The breakdown of the last cost() on that worker (aggregated over the scenarios).
  const CostBreakdown& last_breakdown(int worker = 0) const;
  //! The same per scenario.
  const std::vector<CostBreakdown>& last_scenario_breakdowns(int worker = 0) const;
  //! The plan decision x gives (the initial guess when x is empty), simulated and evaluated.
  Plan make_plan(const Eigen::Ref<const Eigen::VectorXd>& x) const;

 private:
  std::unique_ptr<Impl> impl_;
};

//! Plans a move the way docs/design.md §5–7 describe; the choices a robotics engineer makes here:
//! - Scenario: the plant runs the robot's flexible model with an unmodelled tool payload, motor-side
//!   torque ripple while moving and noisy dual encoders; every controller's nominal model is the robot
//!   without the payload (the computed torque's model too).
//! - Cost: see CostWeights; normalized by the untuned PID on the quintic in the same scenario, so the
//!   costs of different methods planned for the same move compare directly.
//! - Decision vector: the controller's parameters() entries the method searches (all of them for PID
//!   and computed torque; for the FNN controller per FnnSearch: gains, learning rate and the network,
//!   which then keeps learning online from the PSO's values), then the B-spline interior points when
//!   shaping. The box is the controller's parameter_bounds(), with the FNN output weights narrowed to
//!   fnn_weight_range of it, and interior points within interior_range of the quintic's. Particle 0
//!   starts at the untuned controller and the quintic, so the result is never worse than them.
//! - References: the quintic (pid, computed_torque, fnn; the B-spline starts as it), the double-S
//!   profile at the model's limits stretched to the duration, and a ZVD-shaped quintic for the first
//!   mode at the goal whose base is shortened by the shaper's delay so that it too arrives at the
//!   duration. Every fixed reference must respect the joint limits (else InvalidInputError).
class Planner {
 public:
  //! Validates the options against the robot (which is copied).
  Planner(const RobotModel& robot, PlannerOptions options = PlannerOptions());

  const PlannerOptions& options() const { return options_; }
  //! The plant's model (the robot, or its rigid variant when scenario.flexible is false).
  const RobotModel& model() const { return *model_; }

  //! Plans the move q_start -> q_goal in `duration` [s] > 0, then `hold` [s] >= 0 at the goal.
  //! Both ends must lie within the joint limits. callback: called after each PSO iteration;
  //! returning false stops the search and keeps the best so far.
  Plan plan(const Eigen::Ref<const Eigen::VectorXd>& q_start, const Eigen::Ref<const Eigen::VectorXd>& q_goal,
            double duration, double hold, const PsoCallback& callback = {}) const;
  //! The same with the goal as a tool pose (4 x 4 in the base frame), reached by IK from q_start
  //! within the joint limits (position only for chains of fewer than 6 joints). Throws FailureError
  //! when the pose is unreachable.
  Plan plan_to_pose(const Eigen::Ref<const Eigen::VectorXd>& q_start, const Eigen::Matrix4d& goal_pose,
                    double duration, double hold, const PsoCallback& callback = {}) const;
  //! The PSO problem plan() solves (one worker built).
  PlanProblem problem(const Eigen::Ref<const Eigen::VectorXd>& q_start, const Eigen::Ref<const Eigen::VectorXd>& q_goal,
                      double duration, double hold) const;
  //! The IK used by plan_to_pose.
  Eigen::VectorXd solve_goal(const Eigen::Ref<const Eigen::VectorXd>& q_start, const Eigen::Matrix4d& goal_pose) const;

  //! The scenario's loop options for a move of `duration` followed by `hold`.
  LoopOptions loop_options(double duration, double hold) const;
  //! The method's untuned controller for a move from q_start (the PSO's initial guess).
  std::unique_ptr<Controller> initial_controller(const Eigen::Ref<const Eigen::VectorXd>& q_start) const;
  //! The motor-side PID gains at q_start (the options' gains where given, else derived).
  PidOptions default_gains(const Eigen::Ref<const Eigen::VectorXd>& q_start) const;
  //! The method's reference from q0 to qf arriving after `duration` (quintic interior when shaped).
  std::unique_ptr<Trajectory> reference(const Eigen::Ref<const Eigen::VectorXd>& q0,
                                        const Eigen::Ref<const Eigen::VectorXd>& qf, double duration) const;
  //! Lowest elastic mode at q with the motor sides held: K phi = w^2 M(q) phi over the flexible
  //! joints (nominal model, no payload), damping ratio phi' D phi / (2 w phi' M phi).
  //! Throws InvalidInputError for a rigid model.
  Mode first_mode(const Eigen::Ref<const Eigen::VectorXd>& q) const;

 private:
  void check_move(const Eigen::Ref<const Eigen::VectorXd>& q_start, const Eigen::Ref<const Eigen::VectorXd>& q_goal,
                  double duration, double hold) const;
  std::unique_ptr<Controller> pid(const Eigen::Ref<const Eigen::VectorXd>& q_start, bool link_feedback) const;

  std::shared_ptr<const RobotModel> model_;
  PlannerOptions options_;
};

}  // namespace psofnn
