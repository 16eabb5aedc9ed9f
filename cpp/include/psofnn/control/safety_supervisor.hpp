#pragma once
//! The loop's safety layer: the plausibility checks of the encoders and of the command, which
//! encoders it trusts, and the safe state (the hold, its observers and motion monitor, the brakes).
#include <cstdint>
#include <string>
#include <vector>

#include "psofnn/algorithm/dynamics.hpp"
#include "psofnn/control/hardware.hpp"
#include "psofnn/control/joint_observer.hpp"
#include "psofnn/control/option_fields.hpp"

namespace psofnn {

//! Time constant of the link speed's RMS that the hold's motion check watches [s].
inline constexpr double kHoldMotionRmsTime = 0.2;
//! Window of the link speed's RMS that the hold's growth check compares with the one before [s].
inline constexpr double kHoldGrowthWindow = 0.5;
//! RMS below which the growth check ignores a window, x qd_max [-]: quantization and noise.
inline constexpr double kHoldGrowthFloor = 0.01;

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
  //! ... or, once the reference has come to rest (its hold), in most of the cycles: the share of
  //! cycles with a link speed above this many times qd_max, low-passed over hold_speed_time, reaches
  //! 1 - 1/e [-], > 0. A limit cycle in the hold stays below speed_limit; a bump's transient passes.
  double hold_speed_limit = 1.0;
  double hold_speed_time = 0.2;  //!< [s], > 0
  //! ... or, once the reference has come to rest, when a link speed's RMS (its square low-passed
  //! with kHoldMotionRmsTime) is above this many times qd_max in most of the cycles: their share,
  //! low-passed over hold_motion_time, reaches 1 - 1/e. A sustained oscillation, which the share of
  //! cycles above hold_speed_limit misses (a sine of amplitude 1.5 qd_max is above qd_max in a
  //! third of its cycles) [-], > 0
  double hold_motion_limit = 0.5;
  //! [s], > 0. A bump's ringing reaches the same RMS and decays; a limit cycle does not.
  double hold_motion_time = 2.0;
  //! ... or, once the reference has come to rest, when a link speed's RMS over kHoldGrowthWindow
  //! grows: above this many times the window before, and above kHoldGrowthFloor qd_max, in every
  //! window for hold_growth_time. An instability, stopped while it is still small (the motion check
  //! waits for its size) [-], > 1
  double hold_growth_limit = 1.2;
  //! [s], > 0. A bump, an instrument swap or a beating chatter grows for one or two windows.
  double hold_growth_time = 2.0;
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

//! Watches a loop's readings and commands and, after a fault, computes the safe state's torques.
//! Model vs data: built from the nominal model and the options, it keeps only workspaces.
//! Allocation-free and exception-free after construction.
class SafetySupervisor {
 public:
  SafetySupervisor(const RobotModel& nominal, const SafetyOptions& options, double quantization, double period);

  //! Trusts every encoder again, clears every detector and leaves the safe state; `first` is the
  //! reading the run starts from, theta the motor angles it starts at [rad].
  void reset(const Measurement& first, const VectorJ& theta);
  //! This cycle's checks of the reading (`faults`: its own NaN and missing bits; `applied`: the
  //! command of the last cycle; `reference_q`: the reference's angles [rad]; `holding`: the reference
  //! has come to rest). Distrusted values are replaced by the last trusted ones (speed 0). Returns
  //! faults with the checks' bits.
  std::int32_t check_measurement(EncoderReading& reading, const VectorJ& reference_q, bool holding,
                                 const VectorJ& applied, std::int32_t faults);
  //! The models that stand in for an encoder (after check_measurement, same arguments).
  void track_models(const EncoderReading& reading, const VectorJ& applied);
  //! The checks of a controller's command: its FaultCode bits (0: it may be applied).
  std::int32_t check_command(const VectorJ& tau);
  //! Latches the safe state at `cycle`: the hold targets from the last trusted values.
  void enter_safe_state(int cycle);
  //! The safe state's command at `cycle` (which holds the last cycle's): its torques, and the brake
  //! of each joint whose hold ends.
  void hold(const EncoderReading& reading, int cycle, HardwareCommand& command);

  bool in_safe_state() const { return safe_; }
  //! The last values of the encoders still trusted.
  const Measurement& last_valid() const { return last_valid_; }

 private:
  enum class HoldOutcome { Held, Unheld, Tripped, Done };
  void count_frozen(int j, const EncoderReading& reading, const VectorJ& applied);
  bool pushing_while_frozen(int j, int& count, const VectorJ& applied);
  void recognize_stuck(int j, const EncoderReading& reading, const VectorJ& applied, bool& link_stuck,
                       bool& motor_stuck);
  bool implausible(int j, const EncoderReading& reading) const;
  std::int32_t check_trusted_link(int j, const EncoderReading& reading, const VectorJ& reference_q,
                                  bool holding);
  void keep_or_substitute(int j, EncoderReading& reading);
  bool sustained_motion(int j, double speed);
  bool sustained_growth(int j, double speed);
  void restart_growth();
  void track_frozen_joint(int j, const EncoderReading& reading, const VectorJ& applied, bool& have_inertia);
  HoldOutcome hold_joint(int j, const EncoderReading& reading, int cycle, VectorJ& tau);
  JointObserver& hold_observer(int j, const EncoderReading& reading);

  int n_;
  SafetyOptions options_;
  double quantization_, period_;
  Dynamics nominal_;
  JointSprings springs_;
  std::vector<JointLimits> limits_;
  VectorJ qd_max_, tau_max_, safe_kp_, safe_kd_, deflection_max_;
  Measurement last_valid_;  // the last values of the encoders still trusted
  // Per joint and encoder side: distrusted until reset() (stuck or implausible).
  JointFlags link_distrusted_, motor_distrusted_;
  JointCounts stuck_q_, stuck_theta_;
  VectorJ saturated_share_;  // the share of cycles at +-tau_max, low-passed over saturation_time
  VectorJ fast_share_;       // in the hold, the share of cycles above hold_speed_limit, low-passed
  VectorJ hold_mean_square_;  // in the hold, each link speed's square low-passed over kHoldMotionRmsTime
  VectorJ moving_share_;      // the share of cycles with that RMS above hold_motion_limit qd_max, low-passed
  VectorJ window_square_, last_window_;  // in the hold, each link speed's summed square in this window, the last one's mean
  JointCounts growing_windows_;          // consecutive windows whose RMS grew by hold_growth_limit
  VectorJ frozen_partner_q_, frozen_partner_theta_;  // the other encoder's value when one froze
  VectorJ frozen_motion_, frozen_speed_;  // the whole joint's model while both encoders repeat
  VectorJ observer_theta_, observer_thetad_, rigid_inertia_;  // the motor (or rigid joint's) model
  std::vector<JointObserver> hold_observers_;  // the held motor of a joint whose motor encoder failed
  JointFlags observing_;                         // its observer runs (designed and started)
  VectorJ hold_q_, hold_theta_, hold_gravity_, hold_inertia_;
  int stuck_cycles_ = 0, brake_cycles_ = 0, fault_cycle_ = -1;
  int window_cycles_ = 0, windows_to_trip_ = 0, hold_cycle_ = 0;  // growth check: window length, windows, cycles held
  double saturation_gain_ = 0.0, hold_speed_gain_ = 0.0, rms_gain_ = 0.0, moving_gain_ = 0.0;
  bool gravity_current_ = false;  // nominal_.gravity holds g(last_valid_.q) of this cycle's check
  bool safe_ = false;
};

}  // namespace psofnn
