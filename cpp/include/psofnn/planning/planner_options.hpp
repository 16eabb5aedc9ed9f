#pragma once
//! What the planner is asked to do (docs/design.md §5–7): the method, the loop every move runs in,
//! the PSO budget, the cost weights and the default controllers' set-up.
#include <cstdint>
#include <string>
#include <vector>

#include "psofnn/control/control_loop.hpp"
#include "psofnn/control/controller_spec.hpp"
#include "psofnn/learning/pso.hpp"
#include "psofnn/planning/cost.hpp"
#include "psofnn/planning/scenarios.hpp"

namespace psofnn {

//! The controller a plan tunes and tracks with.
enum class ControllerKind {
  Fnn,             //!< FNN controller learning online (docs/design.md §4)
  Pid,             //!< motor-side PID
  PidLink,         //!< PID plus a link-side PD (the FNN controller's measurements)
  ComputedTorque,  //!< computed torque on the nominal model (no payload)
};

//! The reference a plan tracks.
enum class ReferenceKind {
  Quintic,  //!< minimum-jerk quintic
  BSpline,  //!< B-spline starting as the quintic, its interior control points searched by the PSO
  SCurve,   //!< jerk-limited double-S profile at the model's limits, stretched to the duration
  Zvd,      //!< ZVD-shaped quintic for the first mode at the goal
  Ei,       //!< EI-shaped quintic for the middle of the first mode's range over the family's payloads
};

inline constexpr Named<ControllerKind> kControllerKindNames[] = {{"fnn", ControllerKind::Fnn},
                                                                  {"pid", ControllerKind::Pid},
                                                                  {"pid_link", ControllerKind::PidLink},
                                                                  {"computed_torque", ControllerKind::ComputedTorque}};
inline constexpr Named<ReferenceKind> kReferenceKindNames[] = {{"quintic", ReferenceKind::Quintic},
                                                               {"bspline", ReferenceKind::BSpline},
                                                               {"scurve", ReferenceKind::SCurve},
                                                               {"zvd", ReferenceKind::Zvd},
                                                               {"ei", ReferenceKind::Ei}};

std::string to_string(ControllerKind controller);
//! "fnn", "pid", "pid_link", "computed_torque"; InvalidInputError otherwise.
ControllerKind controller_kind_from_string(const std::string& name);
std::string to_string(ReferenceKind reference);
//! "quintic", "bspline", "scurve", "zvd", "ei"; InvalidInputError otherwise.
ReferenceKind reference_kind_from_string(const std::string& name);

//! What a plan tunes and tracks: orthogonal choices of controller and reference. Every tuned method
//! runs the same scenario and the same PSO budget. The study's combinations have preset names:
//! pso_nn (fnn, bspline), pid, pid_link, computed_torque (each on the quintic), scurve and zvd
//! (pid on those references), all tuned, and fnn (fnn, quintic, untuned).
struct PlanMethod {
  ControllerKind controller = ControllerKind::Fnn;  //!< the controller tracked with
  ReferenceKind reference = ReferenceKind::BSpline;  //!< the reference tracked
  //! The PSO searches the controller's parameters (and the B-spline's interior points); false: the
  //! controller's default initialization, no PSO.
  bool tuned = true;

  //! The preset's name when it is one, else "<controller>+<reference>" (the only untuned method is
  //! the fnn preset); plan_method_from_string reads every valid method's name back.
  std::string name() const;
  //! Throws InvalidInputError naming `prefix` + controller / reference / tuned for a combination
  //! that is not available: untuned is only the fnn preset, scurve and zvd are only tracked by pid.
  void validate(const std::string& prefix = "") const;
  bool operator==(const PlanMethod& other) const;
  bool operator!=(const PlanMethod& other) const { return !(*this == other); }
};

//! A preset name (pso_nn, pid, pid_link, computed_torque, fnn, scurve, zvd) or
//! "<controller>+<reference>", tuned; InvalidInputError otherwise.
PlanMethod plan_method_from_string(const std::string& name);
//! The preset names, the proposed method first.
std::vector<std::string> plan_method_presets();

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

//! Everything a planner does, with safe defaults. Empty gain vectors of the controllers' options are
//! derived per joint from the
//! inertia the joint's motor drives at the start pose, J_j = M_jj(q_start) + B_j (link-side mass
//! matrix of the nominal model plus the rotor inertia), and one closed-loop bandwidth w = 2 pi
//! bandwidth_hz: kp = J w^2, kd = 2 damping_ratio J w, ki = kp / integral_time. So the untuned
//! baseline has the same dynamics on every joint of every robot, whatever its torque limits.
struct PlannerOptions {
  PlanMethod method;                       //!< what to tune and track (default: pso_nn)
  //! Period, plant, sensors, further disturbances, faults and safety of every simulated move; the
  //! defaults are the paper3 scenario of docs/design.md §5 (period 1 ms, one RK4 step, speed cut-off
  //! 200 Hz: LoopOptions'). steps and hold_start belong to the move ((duration + hold) / period + 1
  //! cycles, hold window from the duration): they must stay 0 and unset (InvalidInputError otherwise).
  LoopOptions loop = [] {
    LoopOptions o;
    o.steps = 0;
    o.plant.payload = 0.1;  // unmodelled: no controller's model carries it
    o.sensors.link_noise = o.sensors.motor_noise = 2e-5;
    o.sensors.seed = 1;
    o.disturbances.seed = 2;
    return o;
  }();
  bool flexible = true;  //!< plant with the robot's joint flexibility; false: its rigid variant
  //! Ripple on every joint for 0 <= t < duration: it stops with the move, which the loop options cannot
  //! know; before loop.disturbances.torques in the loop [N m, Hz].
  std::vector<RippleTerm> ripple{{0.05, 3.0}, {0.02, 7.0}};
  //! The randomized set the PSO tunes on (this loop first); count 1: this loop only.
  ScenarioFamily family;
  //! Budget and swarm: particles 30, iterations 1500, and the adaptive inertia rule with the library's
  //! other PSO defaults: on the planner's costs it beat the library's linear rule, eq 29 as printed
  //! and the previous c1 = c2 = 2, clamp 0.2 (docs/decisions.md, "The PSO's defaults").
  PsoOptions pso = [] {
    PsoOptions o;
    o.inertia = InertiaRule::Adaptive;
    o.threads = 0;  // evaluations of milliseconds: every core pays
    return o;
  }();
  CostWeights weights;                     //!< cost terms
  int interior_points = 4;       //!< free B-spline control points of reference bspline (>= 1)
  //! Search half-width of each interior point around the quintic's, as a fraction of the joint's
  //! travel |qf - q0| (at least 0.01 rad) [-].
  double interior_range = 0.1;
  FnnSearch fnn_search = FnnSearch::All;  //!< the FNN parameters the PSO searches
  //! Search box of the FNN output weights, as a fraction of the controller's own box (+-tau_max):
  //! a rule's weight is a torque, and a random particle should not apply the full actuator range [-].
  double fnn_weight_range = 0.1;
  //! The PID's options (pid, pid_link, and the PID of scurve and zvd); empty gains are derived:
  //! kp = J w^2, kd = 2 damping_ratio J w, ki = kp / integral_time. pid_link starts its link-side
  //! PD at link_kp, link_kd (zero when empty); the other methods leave it out.
  PidOptions pid;
  //! The computed torque's options; empty kp, kd: w^2, 2 damping_ratio w (unit inertia: the PID's
  //! bandwidth); empty motor gains: the PID's kp and kd.
  ComputedTorqueOptions computed_torque;
  //! The FNN controller's options; empty kp, kd: the PID's (and ki, when fnn_integral). It learns
  //! online at 1e-3 unless told otherwise.
  FnnControllerOptions fnn = [] {
    FnnControllerOptions o;
    o.learning_rate = 1e-3;
    return o;
  }();
  FnnNetworkOptions network;  //!< the FNN's default initialization
  //! Give the FNN controller the PID's link-side integral action (ki, started at the PID's default
  //! and searched in its box). false (the paper's controller): the network and the motor PD alone,
  //! which leave a static error under a load the plan was not tuned for.
  bool fnn_integral = false;
  double bandwidth_hz = 6.0;    //!< closed-loop bandwidth of the default gains [Hz]
  double damping_ratio = 0.6;   //!< damping ratio of the default gains [-]
  double integral_time = 2.0;   //!< integral time of the default PID [s]
  //! Search box of every controller gain: [0, gain_range x its default] (for the link-side gains of
  //! pid_link, which start at 0: x the motor-side default) [-].
  double gain_range = 16.0;
  //! Search box of the PID's integral gains: [0, integral_range x their default]. Wider than
  //! gain_range because the default integral time is long: at 16 x the tuned ki rested on the bound [-].
  double integral_range = 64.0;
  double settle_band_mm = kSettleBandMm;  //!< settling band of the metrics [mm]
  //! Cut-off between slow drift and vibration of the hold-window metrics (0: linear detrend) [Hz].
  double vibration_cutoff_hz = kVibrationCutoffHz;

  //! Throws InvalidInputError naming the first invalid field (loop.<key> for the loop's, through
  //! LoopOptions::validate).
  void validate(int dof) const;
  std::string describe() const;
};

}  // namespace psofnn
