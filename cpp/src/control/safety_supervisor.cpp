#include "psofnn/control/safety_supervisor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "loop_detail.hpp"

namespace psofnn {

using control_detail::bit;

namespace {

VectorJ per_joint_or(const VectorJ& values, int dof, double fallback) {
  return values.size() == 0 ? VectorJ(VectorJ::Constant(dof, fallback)) : values;
}

// How long the hold may take to bring a held motor below the monitor's speed limit [s].
constexpr double kStopTime = 0.25;

// Held motor speed below which the controlled stop counts as achieved [rad/s] (above the speed
// estimate's noise at the default encoder noise).
constexpr double kStandstillSpeed = 0.05;

// How far a rigid joint's model may move while its encoder repeats its value before the encoder
// counts as stuck [rad].
constexpr double kRigidStuckMotion = 0.01;

// The threshold of a low-passed share of cycles (at the torque limit, above the hold's speed or RMS):
// a condition held from the start reaches it after the filter's time constant (1 - exp(-1)); one met
// in more than 63 % of the cycles reaches it too, a short transient does not.
constexpr double kShareThreshold = 0.63212055882855767;

// The filter's gain per period for a time constant (inf: 0, never).
double share_gain(double time_constant, double period) { return -std::expm1(-period / time_constant); }

// Updates a low-passed share with this cycle's indicator; true once it reaches kShareThreshold.
bool low_passed_share(double& share, bool met, double gain) {
  share += gain * ((met ? 1.0 : 0.0) - share);
  return share >= kShareThreshold;
}

// Cycles in `time` (at least one); inf (check off) gives the largest int.
int cycles(double time, double period) {
  const double n = std::ceil(time / period - 1e-9);
  return n >= static_cast<double>(std::numeric_limits<int>::max()) ? std::numeric_limits<int>::max()
                                                                    : std::max(1, static_cast<int>(n));
}

}  // namespace

// ---- options ------------------------------------------------------------------------------------

const std::vector<OptionField<SafetyOptions>>& SafetyOptions::fields() {
  using O = SafetyOptions;
  static const std::vector<OptionField<O>> table = {
      {"torque_tolerance", [](O& o) -> double& { return o.torque_tolerance; }, Absent::Default,
       "slack before a command counts as beyond tau_max [-]"},
      {"joint_limit_margin", [](O& o) -> double& { return o.joint_limit_margin; }, Absent::Default,
       "slack beyond the joint limits [rad]"},
      {"deflection_limit", [](O& o) -> double& { return o.deflection_limit; }, Absent::Default,
       "implausible deflection, x tau_max / K [-]"},
      {"stuck_time", [](O& o) -> double& { return o.stuck_time; }, Absent::Default,
       "an encoder repeating its value this long is stuck [s]"},
      {"stuck_torque", [](O& o) -> double& { return o.stuck_torque; }, Absent::Default,
       "... while |tau| beyond gravity >= this x tau_max [-]"},
      {"speed_limit", [](O& o) -> double& { return o.speed_limit; }, Absent::Default, "over-speed, x qd_max [-]"},
      {"hold_speed_limit", [](O& o) -> double& { return o.hold_speed_limit; }, Absent::Default,
       "over-speed in most cycles once the reference is at rest, x qd_max [-]"},
      {"hold_speed_time", [](O& o) -> double& { return o.hold_speed_time; }, Absent::Default,
       "... low-passed over this [s]"},
      {"hold_motion_limit", [](O& o) -> double& { return o.hold_motion_limit; }, Absent::Default,
       "a sustained oscillation once the reference is at rest: the link speed's RMS, x qd_max [-]"},
      {"hold_motion_time", [](O& o) -> double& { return o.hold_motion_time; }, Absent::Default,
       "... in most cycles, their share low-passed over this [s]"},
      {"hold_growth_limit", [](O& o) -> double& { return o.hold_growth_limit; }, Absent::Default,
       "a growing oscillation once the reference is at rest: the link speed's RMS over 0.5 s, x the one before [-]"},
      {"hold_growth_time", [](O& o) -> double& { return o.hold_growth_time; }, Absent::Default,
       "... growing in every window this long [s]"},
      {"tracking_limit", [](O& o) -> double& { return o.tracking_limit; }, Absent::Default,
       "tracking error fault [rad]"},
      {"saturation_time", [](O& o) -> double& { return o.saturation_time; }, Absent::Default,
       "saturation fault after this long at +-tau_max [s]"},
      {"monitor_angle", [](O& o) -> double& { return o.monitor_angle; }, Absent::Default,
       "the hold brakes a joint leaving its target by this [rad]"},
      {"monitor_speed", [](O& o) -> double& { return o.monitor_speed; }, Absent::Default,
       "... or moving faster than this x qd_max [-]"},
      {"brake_delay", [](O& o) -> double& { return o.brake_delay; }, Absent::Default,
       "the hold hands every joint to its brake after this [s]"},
      {"kp", [](O& o) -> VectorJ& { return o.kp; }, Absent::Empty, "hold stiffness per joint [N m/rad]; None: 20"},
      {"kd", [](O& o) -> VectorJ& { return o.kd; }, Absent::Empty, "hold damping per joint [N m s/rad]; None: 1"}};
  return table;
}

void SafetyOptions::validate(int dof, const std::string& where) const {
  require_nonnegative_joints(kp, dof, where + ".kp", true);
  require_nonnegative_joints(kd, dof, where + ".kd", true);
  require_nonnegative(torque_tolerance, where + ".torque_tolerance");
  require_nonnegative(joint_limit_margin, where + ".joint_limit_margin");
  require(deflection_limit > 1.0, where + ".deflection_limit", "must be > 1 (inf: off)", deflection_limit);
  require(stuck_time > 0.0, where + ".stuck_time", "must be > 0 s (inf: off)", stuck_time);
  require(stuck_torque > 0.0 && stuck_torque <= 1.0, where + ".stuck_torque", "must be in (0, 1]", stuck_torque);
  require(speed_limit > 0.0, where + ".speed_limit", "must be > 0 (inf: off)", speed_limit);
  require(hold_speed_limit > 0.0, where + ".hold_speed_limit", "must be > 0 (inf: off)", hold_speed_limit);
  require(hold_speed_time > 0.0, where + ".hold_speed_time", "must be > 0 s", hold_speed_time);
  require(hold_motion_limit > 0.0, where + ".hold_motion_limit", "must be > 0 (inf: off)", hold_motion_limit);
  require(hold_motion_time > 0.0, where + ".hold_motion_time", "must be > 0 s (inf: off)", hold_motion_time);
  require(hold_growth_limit > 1.0, where + ".hold_growth_limit", "must be > 1 (inf: off)", hold_growth_limit);
  require(hold_growth_time > 0.0, where + ".hold_growth_time", "must be > 0 s (inf: off)", hold_growth_time);
  require(tracking_limit > 0.0, where + ".tracking_limit", "must be > 0 rad (inf: off)", tracking_limit);
  require(saturation_time > 0.0, where + ".saturation_time", "must be > 0 s (inf: off)", saturation_time);
  require(monitor_angle > 0.0, where + ".monitor_angle", "must be > 0 rad (inf: off)", monitor_angle);
  require(monitor_speed > 0.0, where + ".monitor_speed", "must be > 0 (inf: off)", monitor_speed);
  require(brake_delay > 0.0, where + ".brake_delay", "must be > 0 s (inf: never)", brake_delay);
}

// ---- SafetySupervisor ---------------------------------------------------------------------------

SafetySupervisor::SafetySupervisor(const RobotModel& nominal, const SafetyOptions& options, double quantization,
                                   double period)
    : n_(nominal.dof()),
      options_(options),
      quantization_(quantization),
      period_(period),
      nominal_(nominal),
      springs_(nominal.springs()),
      limits_(nominal.limits()),
      qd_max_(nominal.limit(&JointLimits::qd_max)),
      tau_max_(nominal.tau_max()),
      hold_observers_(n_) {
  deflection_max_.resize(n_);
  for (int j = 0; j < n_; ++j) {
    deflection_max_[j] = springs_.flexible[j] ? options_.deflection_limit * tau_max_[j] / springs_.stiffness[j]
                                              : std::numeric_limits<double>::infinity();
  }
  safe_kp_ = per_joint_or(options_.kp, n_, 20.0);
  safe_kd_ = per_joint_or(options_.kd, n_, 1.0);
  stuck_cycles_ = cycles(options_.stuck_time, period_);
  saturation_gain_ = share_gain(options_.saturation_time, period_);
  hold_speed_gain_ = share_gain(options_.hold_speed_time, period_);
  rms_gain_ = share_gain(kHoldMotionRmsTime, period_);
  moving_gain_ = share_gain(options_.hold_motion_time, period_);
  window_cycles_ = cycles(kHoldGrowthWindow, period_);
  windows_to_trip_ = cycles(options_.hold_growth_time, kHoldGrowthWindow);
  brake_cycles_ = cycles(options_.brake_delay, period_);
  for (JointFlags* f : {&link_distrusted_, &motor_distrusted_, &observing_}) f->setConstant(n_, false);
  for (JointCounts* c : {&stuck_q_, &stuck_theta_, &growing_windows_}) c->setZero(n_);
  for (VectorJ* v : {&saturated_share_, &fast_share_, &hold_mean_square_, &moving_share_, &window_square_, &last_window_, &frozen_partner_q_, &frozen_partner_theta_, &frozen_motion_, &frozen_speed_,
                     &observer_theta_, &observer_thetad_, &rigid_inertia_, &hold_q_, &hold_theta_, &hold_gravity_,
                     &hold_inertia_, &last_valid_.q, &last_valid_.qd, &last_valid_.theta, &last_valid_.thetad}) {
    v->setZero(n_);
  }
}

void SafetySupervisor::reset(const Measurement& first, const VectorJ& theta) {
  last_valid_ = first;
  for (JointFlags* f : {&link_distrusted_, &motor_distrusted_, &observing_}) f->setConstant(false);
  for (JointCounts* c : {&stuck_q_, &stuck_theta_}) c->setZero();
  for (VectorJ* v : {&saturated_share_, &fast_share_, &hold_mean_square_, &moving_share_, &frozen_partner_q_, &frozen_partner_theta_, &frozen_motion_, &frozen_speed_}) {
    v->setZero();
  }
  restart_growth();
  observer_theta_ = theta;
  observer_thetad_.setZero();
  fault_cycle_ = -1;
  safe_ = false;
}

// Per joint, in this order: the stuck checks, the deflection's plausibility, the checks on a trusted
// link encoder, and the substitution of what is not trusted. A distrusted encoder stays distrusted
// until reset().
std::int32_t SafetySupervisor::check_measurement(EncoderReading& reading, const VectorJ& reference_q, bool holding,
                                                 const VectorJ& applied, std::int32_t faults) {
  gravity_current_ = false;
  if (holding) {
    ++hold_cycle_;
  } else if (hold_cycle_ > 0) {
    restart_growth();
  }
  for (int j = 0; j < n_; ++j) {
    count_frozen(j, reading, applied);
    bool link_stuck = false, motor_stuck = false;
    recognize_stuck(j, reading, applied, link_stuck, motor_stuck);
    if (link_stuck || motor_stuck) faults |= bit(FaultCode::SensorStuck);
    if (link_stuck) link_distrusted_[j] = true;
    if (motor_stuck) motor_distrusted_[j] = true;
    if (!springs_.flexible[j]) motor_distrusted_[j] = link_distrusted_[j];
    // Implausible: a deflection the spring cannot take. The encoder frozen longer is the culprit;
    // without one, the link encoder is blamed: the hold then runs on the collocated motor encoder,
    // which is stable through the spring whichever encoder was wrong, and the brakes bound the rest.
    if (implausible(j, reading)) {
      faults |= bit(FaultCode::SensorImplausible);
      motor_distrusted_[j] = reading.frozen_theta[j] > reading.frozen_q[j];
      link_distrusted_[j] = !motor_distrusted_[j];
    }
    if (link_distrusted_[j]) reading.link_ok[j] = false;
    if (motor_distrusted_[j]) reading.motor_ok[j] = false;
    if (reading.link_ok[j]) faults |= check_trusted_link(j, reading, reference_q, holding);
    keep_or_substitute(j, reading);
  }
  return faults;
}

// How long each encoder has repeated its value while the joint pushed hard (the last cycle's command).
void SafetySupervisor::count_frozen(int j, const EncoderReading& reading, const VectorJ& applied) {
  const bool pushing = std::abs(applied[j]) >= options_.stuck_torque * tau_max_[j];
  stuck_q_[j] = pushing && reading.frozen_q[j] > 0 ? stuck_q_[j] + 1 : 0;
  stuck_theta_[j] = pushing && reading.frozen_theta[j] > 0 ? stuck_theta_[j] + 1 : 0;
}

// Stuck: the value repeated for stuck_time while the joint pushed beyond what holding the arm
// against gravity needs (checked with the model only when it matters); at rest holding a load, the
// count starts again.
bool SafetySupervisor::pushing_while_frozen(int j, int& count, const VectorJ& applied) {
  if (count < stuck_cycles_) return false;
  if (!gravity_current_) {
    nominal_.gravity_torques(last_valid_.q);
    gravity_current_ = true;
  }
  if (std::abs(applied[j] - nominal_.gravity[j]) >= options_.stuck_torque * tau_max_[j]) return true;
  count = 0;
  return false;
}

void SafetySupervisor::recognize_stuck(int j, const EncoderReading& reading, const VectorJ& applied,
                                       bool& link_stuck, bool& motor_stuck) {
  const bool checks_on = stuck_cycles_ < std::numeric_limits<int>::max();
  link_stuck = reading.link_ok[j] && pushing_while_frozen(j, stuck_q_[j], applied);
  motor_stuck = springs_.flexible[j] && reading.motor_ok[j] && pushing_while_frozen(j, stuck_theta_[j], applied);
  // A rigid joint's one encoder repeating its value while the joint's model moved by kRigidStuckMotion.
  if (!springs_.flexible[j] && reading.link_ok[j] && reading.frozen_q[j] > 0 && checks_on &&
      std::abs(observer_theta_[j] - reading.measured.q[j]) > kRigidStuckMotion + quantization_) {
    link_stuck = true;
  }
  if (!(springs_.flexible[j] && reading.link_ok[j] && reading.motor_ok[j] && checks_on)) return;
  // On a flexible joint, also stuck: repeating its value while the other encoder moved by more than
  // half the deflection the actuator can hold (tau_max / K) plus a quantum: the spring cannot absorb
  // that. Off with the other stuck check (stuck_time = inf).
  if (reading.frozen_q[j] == 1) frozen_partner_q_[j] = reading.measured.theta[j];
  if (reading.frozen_theta[j] == 1) frozen_partner_theta_[j] = reading.measured.q[j];
  const double motion = 0.5 * tau_max_[j] / springs_.stiffness[j] + quantization_;
  link_stuck |= reading.frozen_q[j] > 0 && std::abs(reading.measured.theta[j] - frozen_partner_q_[j]) > motion;
  motor_stuck |= reading.frozen_theta[j] > 0 && std::abs(reading.measured.q[j] - frozen_partner_theta_[j]) > motion;
  // ... or while the motor model, on its own since the value froze, moved that far: then a link
  // encoder frozen as well is not trusted either (nothing measures the joint).
  if (reading.frozen_theta[j] > 0 && std::abs(observer_theta_[j] - reading.measured.theta[j]) > motion) {
    motor_stuck = true;
    link_stuck |= reading.frozen_q[j] > 0;
  }
  // ... or both repeat their values while the whole joint's model moved by kRigidStuckMotion.
  if (std::abs(frozen_motion_[j]) > kRigidStuckMotion + quantization_) link_stuck = motor_stuck = true;
}

bool SafetySupervisor::implausible(int j, const EncoderReading& reading) const {
  return reading.link_ok[j] && reading.motor_ok[j] && !link_distrusted_[j] && !motor_distrusted_[j] &&
         std::abs(reading.measured.theta[j] - reading.measured.q[j]) > deflection_max_[j];
}

// The joint limit, the runaway speed (tighter once the reference rests) and, outside the safe
// state, the tracking error, on a trusted link encoder.
std::int32_t SafetySupervisor::check_trusted_link(int j, const EncoderReading& reading, const VectorJ& reference_q,
                                                  bool holding) {
  std::int32_t faults = 0;
  if (limits_[j].position_beyond(reading.measured.q[j], options_.joint_limit_margin)) faults |= bit(FaultCode::JointLimit);
  const double speed = std::abs(reading.measured.qd[j]);
  if (speed > options_.speed_limit * qd_max_[j]) faults |= bit(FaultCode::OverSpeed);
  if (holding && low_passed_share(fast_share_[j], speed > options_.hold_speed_limit * qd_max_[j], hold_speed_gain_)) {
    faults |= bit(FaultCode::OverSpeed);
  }
  if (holding && sustained_motion(j, speed)) faults |= bit(FaultCode::OverSpeed);
  if (holding && sustained_growth(j, speed)) faults |= bit(FaultCode::OverSpeed);
  if (!safe_ && std::abs(reference_q[j] - reading.measured.q[j]) > options_.tracking_limit) {
    faults |= bit(FaultCode::TrackingError);
  }
  return faults;
}

// Whether joint j's link speed RMS has been above hold_motion_limit qd_max in most of the cycles
// of the last hold_motion_time (a share, so that a beating oscillation's dips do not restart it).
bool SafetySupervisor::sustained_motion(int j, double speed) {
  const double limit = options_.hold_motion_limit * qd_max_[j];
  hold_mean_square_[j] += rms_gain_ * (speed * speed - hold_mean_square_[j]);
  return low_passed_share(moving_share_[j], hold_mean_square_[j] > limit * limit, moving_gain_);
}

// Whether joint j's link speed RMS has grown by hold_growth_limit in each of the last
// hold_growth_time's windows, above the floor that noise and quantization reach. The first window of
// a hold has none before it to grow from.
bool SafetySupervisor::sustained_growth(int j, double speed) {
  window_square_[j] += speed * speed;
  if (hold_cycle_ % window_cycles_ != 0) return false;
  const double mean_square = window_square_[j] / window_cycles_;
  const double ratio = options_.hold_growth_limit, floor = kHoldGrowthFloor * qd_max_[j];
  const bool grew = mean_square > ratio * ratio * last_window_[j] && mean_square > floor * floor;
  window_square_[j] = 0.0;
  last_window_[j] = mean_square;
  growing_windows_[j] = grew ? growing_windows_[j] + 1 : 0;
  return growing_windows_[j] >= windows_to_trip_;
}

// The growth check starts over when the reference rests again.
void SafetySupervisor::restart_growth() {
  hold_cycle_ = 0;
  window_square_.setZero();
  last_window_.setConstant(std::numeric_limits<double>::infinity());
  growing_windows_.setZero();
}

// A trusted value becomes the last valid one; an untrusted one is replaced by it, with speed 0.
void SafetySupervisor::keep_or_substitute(int j, EncoderReading& reading) {
  Measurement& m = reading.measured;
  if (reading.link_ok[j]) {
    last_valid_.q[j] = m.q[j];
    last_valid_.qd[j] = m.qd[j];
  } else {
    m.q[j] = last_valid_.q[j];
    m.qd[j] = 0.0;
  }
  if (reading.motor_ok[j]) {
    last_valid_.theta[j] = m.theta[j];
    last_valid_.thetad[j] = m.thetad[j];
  } else {
    m.theta[j] = last_valid_.theta[j];
    m.thetad[j] = 0.0;
  }
}

std::int32_t SafetySupervisor::check_command(const VectorJ& tau) {
  if (tau.size() != n_ || !tau.allFinite()) return bit(FaultCode::ControllerNan);
  const double slack = 1.0 + options_.torque_tolerance;
  std::int32_t faults = 0;
  for (int j = 0; j < n_; ++j) {
    if (std::abs(tau[j]) > tau_max_[j] * slack) faults |= bit(FaultCode::ControllerLimit);
    // The share of cycles at the limit, low-passed over saturation_time: held there that long, or
    // chattering between the limits (a limit cycle a run of saturated cycles would not show).
    if (low_passed_share(saturated_share_[j], std::abs(tau[j]) >= tau_max_[j] * (1.0 - 1e-9), saturation_gain_)) {
      faults |= bit(FaultCode::Saturation);
    }
  }
  return faults;
}

// The hold targets: motor angles of the last trusted values; a joint whose motor encoder is not
// trusted holds its link angle with the spring carrying gravity.
void SafetySupervisor::enter_safe_state(int cycle) {
  safe_ = true;
  fault_cycle_ = cycle;
  // A distrusted encoder's last values are not trusted either (a stuck one repeated them).
  for (int j = 0; j < n_; ++j) {
    hold_q_[j] = link_distrusted_[j] && springs_.flexible[j] ? last_valid_.theta[j] : last_valid_.q[j];
  }
  hold_gravity_ = nominal_.gravity_torques(hold_q_);
  hold_inertia_ = nominal_.mass_matrix(hold_q_).diagonal();
  for (int j = 0; j < n_; ++j) {
    hold_theta_[j] = motor_distrusted_[j] && springs_.flexible[j] ? hold_q_[j] + hold_gravity_[j] / springs_.stiffness[j]
                                                          : last_valid_.theta[j];
  }
}

// A flexible joint's motor model, B thetadd = tau - K (theta - q) - D (thetad - qd) driven by the
// applied torque and the link encoder (friction unknown), stands in for its motor encoder. It
// follows the encoder while that moves and runs on its own from the cycle the value froze or
// failed, so that it is current when a stuck encoder is recognized later.
void SafetySupervisor::track_models(const EncoderReading& reading, const VectorJ& applied) {
  const double dt = period_;
  bool have_model = false, have_gravity = false;
  for (int j = 0; j < n_; ++j) {
    if (!springs_.flexible[j]) {
      // A rigid joint's model, J qdd = tau - g(q) (J the diagonal of M + B at the last trusted
      // angles), runs while its one encoder repeats its value, for the stuck check.
      if (reading.link_ok[j] && reading.frozen_q[j] == 0) {
        observer_theta_[j] = reading.measured.q[j];
        observer_thetad_[j] = reading.measured.qd[j];
        continue;
      }
      if (!have_gravity) {
        rigid_inertia_ = nominal_.mass_matrix(last_valid_.q).diagonal() + springs_.rotor_inertia;
        nominal_.gravity_torques(last_valid_.q);
        have_model = have_gravity = true;
      }
      observer_thetad_[j] += dt * (applied[j] - nominal_.gravity[j]) / rigid_inertia_[j];
      observer_theta_[j] += dt * observer_thetad_[j];
      continue;
    }
    track_frozen_joint(j, reading, applied, have_model);
    if (reading.motor_ok[j] && reading.frozen_theta[j] == 0) {
      observer_theta_[j] = reading.measured.theta[j];
      observer_thetad_[j] = reading.measured.thetad[j];
    } else if (reading.link_ok[j]) {
      const double spring =
          springs_.stiffness[j] * (observer_theta_[j] - reading.measured.q[j]) + springs_.damping[j] * (observer_thetad_[j] - reading.measured.qd[j]);
      observer_thetad_[j] += dt * (applied[j] - spring) / springs_.rotor_inertia[j];
      observer_theta_[j] += dt * observer_thetad_[j];
    }
  }
}

// While both encoders of a flexible joint repeat their values, the whole joint's model,
// (B + M) qdd = tau - K (theta - q), from rest at the cycle they froze, with the load the spring
// carried then (at rest, what it holds). Off on quantized encoders: there a joint at rest repeats
// both values while its controller's torque moves with the quantized error (with a dead band of K
// times a quantum, the held-out quantized case faulted 22 of the study's plans falsely).
void SafetySupervisor::track_frozen_joint(int j, const EncoderReading& reading, const VectorJ& applied,
                                          bool& have_inertia) {
  if (!(reading.link_ok[j] && reading.motor_ok[j] && reading.frozen_q[j] > 0 && reading.frozen_theta[j] > 0) ||
      stuck_cycles_ == std::numeric_limits<int>::max() || quantization_ > 0.0) {
    frozen_motion_[j] = frozen_speed_[j] = 0.0;
    return;
  }
  if (!have_inertia) {
    rigid_inertia_ = nominal_.mass_matrix(last_valid_.q).diagonal() + springs_.rotor_inertia;
    have_inertia = true;
  }
  const double push = applied[j] - springs_.stiffness[j] * (reading.measured.theta[j] - reading.measured.q[j]);
  frozen_speed_[j] += period_ * push / rigid_inertia_[j];
  frozen_motion_[j] += period_ * frozen_speed_[j];
}

void SafetySupervisor::hold(const EncoderReading& reading, int cycle, HardwareCommand& command) {
  VectorJ& tau = command.tau;
  for (int j = 0; j < n_; ++j) {
    if (command.brake[j]) continue;  // the brake holds, with the torque it was engaged with
    const HoldOutcome outcome = hold_joint(j, reading, cycle, tau);
    if (outcome == HoldOutcome::Held) continue;
    command.brake[j] = true;
    // At the end of a hold the motor keeps its last torque, so that the brake takes no step of load
    // that would set the spring ringing; otherwise the hold's gravity feed-forward (zero-torque
    // mode: none).
    if (options_.mode == SafeMode::ZeroTorque) {
      tau[j] = 0.0;
    } else if (outcome == HoldOutcome::Done) {
      continue;
    } else {
      tau[j] = std::clamp(hold_gravity_[j], -tau_max_[j], tau_max_[j]);
    }
  }
}

// One joint's controlled stop: the motor-side PD on its trusted encoder or motor model. Braked
// instead: in zero-torque mode or with no trusted encoder (Unheld), when the motion monitor trips
// (Tripped), or once the hold has lasted brake_delay (Done).
SafetySupervisor::HoldOutcome SafetySupervisor::hold_joint(int j, const EncoderReading& reading, int cycle,
                                                           VectorJ& tau) {
  const SafetyOptions& o = options_;
  if (o.mode == SafeMode::ZeroTorque) return HoldOutcome::Unheld;
  double theta = reading.measured.theta[j], thetad = reading.measured.thetad[j];
  JointObserver* observer = nullptr;
  observing_[j] = observing_[j] && !reading.motor_ok[j];
  if (!reading.motor_ok[j]) {
    if (!springs_.flexible[j] || !reading.link_ok[j]) return HoldOutcome::Unheld;
    observer = &hold_observer(j, reading);
    theta = hold_theta_[j] + observer->state[0];
    thetad = observer->state[1];
  }
  // The stop is achieved: the brake takes over once the held motor is still (a brake on a moving
  // motor would leave its link ringing on the lightly damped spring).
  if (cycle - fault_cycle_ >= brake_cycles_ && std::abs(thetad) < kStandstillSpeed) return HoldOutcome::Done;
  // The speed limit applies once the hold has had kStopTime to decelerate the motor.
  const bool stopping = (cycle - fault_cycle_) * period_ < kStopTime;
  if (std::abs(theta - hold_theta_[j]) > o.monitor_angle ||
      (!stopping && std::abs(thetad) > o.monitor_speed * qd_max_[j])) {
    return HoldOutcome::Tripped;
  }
  tau[j] = std::clamp(hold_gravity_[j] + safe_kp_[j] * (hold_theta_[j] - theta) - safe_kd_[j] * thetad,
                       -tau_max_[j], tau_max_[j]);
  if (observer != nullptr) observer->update(tau[j] - hold_gravity_[j], reading.measured.q[j] - hold_q_[j]);
  return HoldOutcome::Held;
}

// The observer of a held joint whose motor encoder failed, designed at the hold's inertia and started
// from the motor model (current until the encoder failed or froze) and the link encoder.
JointObserver& SafetySupervisor::hold_observer(int j, const EncoderReading& reading) {
  JointObserver& observer = hold_observers_[j];
  if (observing_[j]) return observer;
  observer.design(springs_.rotor_inertia[j], hold_inertia_[j], springs_.stiffness[j], springs_.damping[j],
                  period_);
  JointObserver::Vector5d x;
  x << observer_theta_[j] - hold_theta_[j], observer_thetad_[j], reading.measured.q[j] - hold_q_[j],
      reading.measured.qd[j], 0.0;
  observer.start(x);
  observing_[j] = true;
  return observer;
}

}  // namespace psofnn
