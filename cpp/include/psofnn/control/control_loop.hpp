#pragma once
//! The deterministic fixed-period control cycle: reference -> sensors -> controller -> safety ->
//! actuator -> plant, with disturbances, injected sensor faults and a preallocated log.
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include "psofnn/control/controller.hpp"
#include "psofnn/control/disturbances.hpp"
#include "psofnn/control/joint_observer.hpp"
#include "psofnn/control/metrics.hpp"
#include "psofnn/control/option_fields.hpp"
#include "psofnn/control/plant.hpp"
#include "psofnn/control/sensors.hpp"

namespace psofnn {

enum class SafeMode {
  //! A controlled stop, then the brakes (stop category 1): each joint holds the motor angle of the
  //! fault cycle with a motor-side PD and gravity feed-forward, on an encoder still trusted (the
  //! motor encoder; for a flexible joint whose motor encoder failed, a JointObserver corrected by
  //! the link encoder), until brake_delay has passed and it is still, or its motion monitor trips;
  //! then its brake holds it. A joint with no trusted encoder is braked at once.
  Hold,
  ZeroTorque,  //!< motor torque off and every brake engaged at the fault (stop category 0)
};
inline constexpr Named<SafeMode> kSafeModeNames[] = {{"hold", SafeMode::Hold}, {"zero_torque", SafeMode::ZeroTorque}};

//! What the loop watches and does after a fault. The safe state latches until reset(). Every
//! detection threshold below may be inf (check off); the defaults never fire in nominal runs of
//! any planner method (see docs/safety.md, "Detection thresholds").
struct SafetyOptions {
  SafeMode mode = SafeMode::Hold;
  VectorJ kp;  //!< hold stiffness per joint [N m/rad]; empty = 20
  VectorJ kd;  //!< hold damping per joint [N m s/rad]; empty = 1
  double torque_tolerance = 1e-9;  //!< relative slack before a command counts as beyond tau_max [-]
  double joint_limit_margin = 0.0; //!< slack beyond q_min/q_max (and kLimitTolerance) before JointLimit [rad]
  //! SensorImplausible when |theta - q| of a flexible joint exceeds this many times tau_max / K
  //! (the deflection the actuator can hold statically) [-], > 1
  double deflection_limit = 1.5;
  //! SensorStuck when an encoder repeats its value exactly for stuck_time while |tau| of the
  //! joint stays >= stuck_torque tau_max beyond gravity, or (flexible joint) for any time while the
  //! other encoder moves by more than 0.5 tau_max / K plus one quantum [s], > 0
  double stuck_time = 0.05;
  double stuck_torque = 0.5;    //!< [-], in (0, 1]
  double speed_limit = 8.0;     //!< OverSpeed when a measured link speed exceeds this many times qd_max [-], > 0
  double tracking_limit = 1.5;  //!< TrackingError when |q_ref - q| measured exceeds this [rad], > 0
  //! Saturation when a joint's command stays at +-tau_max this long, or chatters there: its share of
  //! cycles at the limit, low-passed with this time constant, reaches 1 - 1/e [s], > 0
  double saturation_time = 0.2;
  //! The hold's motion monitor brakes a joint whose held angle (encoder or motor model) leaves its
  //! hold target by more than this [rad], > 0
  double monitor_angle = 0.25;
  //! ... or whose held speed exceeds this many times qd_max 0.25 s after the fault [-], > 0
  double monitor_speed = 1.0;
  //! The hold hands a joint to its brake this long after the fault, once its held motor is still
  //! (below 0.05 rad/s) [s], > 0 (inf: never)
  double brake_delay = 2.0;

  void validate(int dof, const std::string& where = "safety") const;
  //! The options' keys but `mode`, in the order a loop config writes them.
  static const std::vector<OptionField<SafetyOptions>>& fields();
};

//! Largest log a loop preallocates (about 2.8 h at 1 ms).
constexpr int kMaxLoopSteps = 10'000'000;
//! Largest log a loop preallocates in bytes (4 GiB: 10^7 cycles of a 3-joint log, 4.8 x 10^6 of a
//! 12-joint one); LoopOptions::validate refuses more steps before anything is allocated.
constexpr double kMaxLogBytes = 4294967296.0;

struct LoopOptions {
  double period = 1e-3;  //!< control period [s]
  int steps = 3000;      //!< log capacity (cycles)
  std::optional<double> hold_start;  //!< metrics' hold window start [s]; unset: the reference's duration
  PlantOptions plant;
  SensorOptions sensors;
  DisturbanceOptions disturbances;
  std::vector<SensorFault> faults;
  SafetyOptions safety;

  //! Throws InvalidInputError naming prefix + the key (e.g. "loop." + "plant.payload").
  void validate(int dof, const std::string& prefix = "") const;
};

//! Outcome of one ControlLoop::step().
enum class LoopStatus {
  Ok,       //!< nominal cycle
  Fault,    //!< a fault was detected in this cycle; the loop switched to its safe state
  Safe,     //!< running in the safe state after an earlier fault
  Halted,   //!< the plant diverged; nothing is integrated any more
  LogFull,  //!< the log holds options().steps cycles; nothing was done
};
inline constexpr Named<LoopStatus> kLoopStatusNames[] = {
    {"ok", LoopStatus::Ok},         {"fault", LoopStatus::Fault},      {"safe", LoopStatus::Safe},
    {"halted", LoopStatus::Halted}, {"log_full", LoopStatus::LogFull}};

const char* status_name(LoopStatus status);

class ControlLoop {
 public:
  //! Copies the model, clones the reference and the controller; allocates everything.
  ControlLoop(const RobotModel& model, const Trajectory& reference, const Controller& controller,
              const LoopOptions& options = LoopOptions());
  ControlLoop(const ControlLoop&) = delete;
  ControlLoop& operator=(const ControlLoop&) = delete;

  int dof() const { return n_; }
  const LoopOptions& options() const { return options_; }
  //! Back to cycle 0: plant at rest at the reference start, log cleared, controller reset,
  //! noise streams reseeded. Allocation-free.
  void reset();
  //! One control cycle. Allocation-free, never throws.
  LoopStatus step();
  //! Up to `steps` cycles; stops early when the log is full or the plant halted. Returns the
  //! number of cycles run.
  int run(int steps);
  //! As run(), asking keep_going after every cycle and stopping when it returns false, so a caller
  //! can stop a long run within one cycle (keep_going must be cheap: e.g. a clock against a deadline).
  int run(int steps, const std::function<bool()>& keep_going);
  //! As run(), but stops after the cycle that faults: the cycles after it do not concern the
  //! controller (the safe state runs them), so a search need not simulate them.
  int run_until_fault(int steps);
  //! Metrics of the log so far with the hold window at options().hold_start. Allocation-free.
  const Metrics& evaluate(double settle_band_mm = kSettleBandMm, double vibration_cutoff_hz = kVibrationCutoffHz);
  //! Metrics of the cycles before the first fault (all of them without one); throws when the loop
  //! faulted in its first cycle. Allocation-free.
  const Metrics& evaluate_before_fault(double settle_band_mm = kSettleBandMm, double vibration_cutoff_hz = kVibrationCutoffHz);
  //! Hold window start used by evaluate() [s].
  double hold_start() const { return hold_start_; }

  int cycle() const { return cycle_; }
  bool in_safe_state() const { return safe_; }
  //! The plant diverged: nothing is integrated any more until reset().
  bool halted() const { return halted_; }
  const LoopLog& log() const { return log_; }
  Controller& controller() { return *controller_; }
  const Trajectory& reference() const { return *reference_; }
  //! The reference itself, e.g. to change a BSplineTrajectory's interior between runs.
  Trajectory& mutable_reference() { return *reference_; }
  Plant& plant() { return plant_; }
  const RobotModel& model() const { return model_; }
  const Measurement& measurement() const { return sensors_.measured; }

 private:
  std::int32_t check_measurement(std::int32_t faults);
  std::int32_t check_command(const VectorJ& tau);
  void enter_safe_state(std::int32_t faults);
  void track_motor_model();
  void track_frozen_joint(int j, bool& have_inertia);
  enum class HoldOutcome { Held, Unheld, Tripped, Done };
  void safe_torque();
  HoldOutcome hold_joint(int j);
  JointObserver& hold_observer(int j);
  void record(double t, std::int32_t faults);
  int run_cycles(int steps, bool stop_at_fault, const std::function<bool()>* keep_going = nullptr);

  int n_;
  LoopOptions options_;
  RobotModel model_;
  std::unique_ptr<Trajectory> reference_;
  std::unique_ptr<Controller> controller_;
  Plant plant_;
  Dynamics nominal_;
  MetricsEvaluator evaluator_;
  LoopLog log_;
  JointSprings springs_;
  Sensors sensors_;
  DisturbanceGenerator disturbance_;
  double hold_start_;
  std::vector<int> payload_variants_;  // Plant variant of each payload change
  std::size_t next_payload_ = 0;

  TrajectorySample ref_;
  Measurement last_valid_;  // the last values of the encoders still trusted
  // Per joint and encoder side: distrusted until reset() (stuck or implausible).
  JointFlags link_distrusted_, motor_distrusted_;
  std::vector<JointObserver> hold_observers_;  // the held motor of a joint whose motor encoder failed
  JointFlags observing_;                         // its observer runs (designed and started)
  JointCounts stuck_q_, stuck_theta_;
  VectorJ saturated_share_;  // the share of cycles at +-tau_max, low-passed over saturation_time
  VectorJ frozen_partner_q_, frozen_partner_theta_;  // the other encoder's value when one froze
  VectorJ frozen_motion_, frozen_speed_;  // the whole joint's model while both encoders repeat
  std::vector<JointLimits> limits_;
  VectorJ qd_max_, tau_max_, safe_kp_, safe_kd_, deflection_max_;
  VectorJ tau_, hold_q_, hold_theta_, hold_gravity_, hold_inertia_, observer_theta_, observer_thetad_, rigid_inertia_;
  int stuck_cycles_ = 0, brake_cycles_ = 0;
  double saturation_gain_ = 0.0;
  int cycle_ = 0;
  bool safe_ = false;
  bool halted_ = false;
};

}  // namespace psofnn
