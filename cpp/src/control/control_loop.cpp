#include "psofnn/control/control_loop.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "loop_detail.hpp"

namespace psofnn {

using control_detail::bit;
using control_detail::indexed;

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

// The saturation check's threshold on the low-passed share of cycles at the limit: a command held
// there from rest reaches it after saturation_time (1 - exp(-1)); chattering at the limit in more than
// 63 % of the cycles reaches it too.
constexpr double kSaturatedShare = 0.63212055882855767;

// Cycles in `time` (at least one); inf (check off) gives the largest int.
int cycles(double time, double period) {
  const double n = std::ceil(time / period - 1e-9);
  return n >= static_cast<double>(std::numeric_limits<int>::max()) ? std::numeric_limits<int>::max()
                                                                    : std::max(1, static_cast<int>(n));
}

}  // namespace

const char* status_name(LoopStatus status) { return name_of(kLoopStatusNames, status); }

// ---- option validation --------------------------------------------------------------------------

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
  require(tracking_limit > 0.0, where + ".tracking_limit", "must be > 0 rad (inf: off)", tracking_limit);
  require(saturation_time > 0.0, where + ".saturation_time", "must be > 0 s (inf: off)", saturation_time);
  require(monitor_angle > 0.0, where + ".monitor_angle", "must be > 0 rad (inf: off)", monitor_angle);
  require(monitor_speed > 0.0, where + ".monitor_speed", "must be > 0 (inf: off)", monitor_speed);
  require(brake_delay > 0.0, where + ".brake_delay", "must be > 0 s (inf: never)", brake_delay);
}

void LoopOptions::validate(int dof, const std::string& prefix) const {
  require(std::isfinite(period) && period > 0.0 && period <= 1.0, prefix + "period", "must be in (0, 1] s", period);
  const std::string steps_key = prefix + "steps";
  require(steps >= 1, steps_key, "must be >= 1", steps);
  require(steps <= kMaxLoopSteps, steps_key,
          "must be <= " + std::to_string(kMaxLoopSteps) + " (the log is preallocated)", steps);
  char gigabytes[32];
  std::snprintf(gigabytes, sizeof gigabytes, "%.2f", LoopLog::bytes(dof, steps) / 1e9);
  require(LoopLog::bytes(dof, steps) <= kMaxLogBytes, steps_key,
          "a " + std::to_string(dof) + "-joint log of that many cycles needs " + gigabytes +
              " GB, more than the 4 GiB limit (kMaxLogBytes: at most " +
              std::to_string(static_cast<long long>(kMaxLogBytes / LoopLog::bytes(dof, 1))) + " cycles)",
          steps);
  if (hold_start) require(std::isfinite(*hold_start), prefix + "hold_start", "must be finite", *hold_start);
  plant.validate(dof, prefix + "plant");
  sensors.validate(prefix + "sensors");
  disturbances.validate(dof, prefix + "disturbances");
  for (std::size_t i = 0; i < faults.size(); ++i) faults[i].validate(dof, indexed(prefix + "faults", i));
  safety.validate(dof, prefix + "safety");
}

// ---- ControlLoop --------------------------------------------------------------------------------

namespace {
// Validates before any member (the log above all) is sized from the options.
const LoopOptions& validated(const LoopOptions& options, int dof) {
  options.validate(dof);
  return options;
}

LoopLog allocate_log(int dof, int steps, double period) {
  return allocating("loop log (steps = " + std::to_string(steps) + ", " + std::to_string(dof) + " joints)",
                    LoopLog::bytes(dof, steps), [&] { return LoopLog(dof, steps, period); });
}
}  // namespace

ControlLoop::ControlLoop(const RobotModel& model, const Trajectory& reference, const Controller& controller,
                         const LoopOptions& options)
    : n_(model.dof()),
      options_(validated(options, model.dof())),
      model_(model),
      reference_(reference.clone()),
      controller_(controller.clone()),
      plant_(model, options.plant),
      nominal_(model),
      evaluator_(model_),
      log_(allocate_log(model.dof(), options.steps, options.period)),
      springs_(model.springs()),
      sensors_(options_.sensors, options_.faults, springs_.flexible, options_.period),
      disturbance_(options_.disturbances.torques, options_.disturbances.seed, n_) {
  require(reference.dof() == n_, "reference.dof", "must match the robot's dof " + std::to_string(n_), reference.dof());
  require(controller.dof() == n_, "controller.dof", "must match the robot's dof " + std::to_string(n_),
          controller.dof());
  hold_start_ = options_.hold_start.value_or(reference.duration());
  std::stable_sort(options_.disturbances.payload_changes.begin(), options_.disturbances.payload_changes.end(),
                   [](const PayloadChange& a, const PayloadChange& b) { return a.time < b.time; });
  for (const PayloadChange& change : options_.disturbances.payload_changes) {
    payload_variants_.push_back(plant_.prepare_payload(change.mass));
  }
  limits_ = model.limits();
  qd_max_ = model.limit(&JointLimits::qd_max);
  tau_max_ = model.tau_max();
  deflection_max_.resize(n_);
  for (int j = 0; j < n_; ++j) {
    deflection_max_[j] = springs_.flexible[j] ? options_.safety.deflection_limit * tau_max_[j] / springs_.stiffness[j]
                                              : std::numeric_limits<double>::infinity();
  }
  safe_kp_ = per_joint_or(options_.safety.kp, n_, 20.0);
  safe_kd_ = per_joint_or(options_.safety.kd, n_, 1.0);
  stuck_cycles_ = cycles(options_.safety.stuck_time, options_.period);
  saturation_gain_ = -std::expm1(-options_.period / options_.safety.saturation_time);
  brake_cycles_ = cycles(options_.safety.brake_delay, options_.period);
  for (JointFlags* f : {&link_distrusted_, &motor_distrusted_, &observing_}) f->setConstant(n_, false);
  hold_observers_.resize(n_);
  for (JointCounts* c : {&stuck_q_, &stuck_theta_}) c->setZero(n_);
  for (VectorJ* v : {&ref_.q, &ref_.qd, &ref_.qdd, &ref_.jerk, &ref_.snap, &tau_, &hold_q_, &hold_theta_, &hold_gravity_, &hold_inertia_,
                     &observer_theta_, &observer_thetad_, &frozen_partner_q_, &frozen_partner_theta_, &frozen_motion_,
                     &frozen_speed_, &rigid_inertia_, &saturated_share_}) {
    v->setZero(n_);
  }
  reset();
}

void ControlLoop::reset() {
  reference_->sample(0.0, ref_);
  plant_.reset(ref_.q);
  controller_->reset();
  // The sensors' speed filter and every detector start afresh: a run after reset() equals the first.
  sensors_.reset(plant_.q(), plant_.theta());
  last_valid_ = sensors_.measured;
  log_.clear();
  disturbance_.reset();
  next_payload_ = 0;
  for (JointFlags* f : {&link_distrusted_, &motor_distrusted_, &observing_}) f->setConstant(false);
  for (JointCounts* c : {&stuck_q_, &stuck_theta_}) c->setZero();
  saturated_share_.setZero();
  for (VectorJ* v : {&frozen_partner_q_, &frozen_partner_theta_, &frozen_motion_, &frozen_speed_}) v->setZero();
  observer_theta_ = plant_.theta();
  observer_thetad_.setZero();
  cycle_ = 0;
  safe_ = false;
  halted_ = false;
  tau_.setZero();
}

// Plausibility of the encoders that arrived, the joint limits and the speed; updates the last
// trusted values. A distrusted encoder stays distrusted until reset().
std::int32_t ControlLoop::check_measurement(std::int32_t faults) {
  const SafetyOptions& o = options_.safety;
  bool have_gravity = false;
  // Stuck: the value repeats while the joint pushes hard (the last cycle's command), beyond what
  // holding the arm against gravity needs (checked with the model only when it matters).
  const auto stuck = [&](int j, int& count) {
    const double limit = o.stuck_torque * tau_max_[j];
    if (count < stuck_cycles_) return false;
    if (!have_gravity) {
      nominal_.gravity_torques(last_valid_.q);
      have_gravity = true;
    }
    if (std::abs(tau_[j] - nominal_.gravity[j]) >= limit) return true;
    count = 0;  // at rest holding a load
    return false;
  };
  for (int j = 0; j < n_; ++j) {
    const bool pushing = std::abs(tau_[j]) >= o.stuck_torque * tau_max_[j];
    stuck_q_[j] = pushing && sensors_.frozen_q[j] > 0 ? stuck_q_[j] + 1 : 0;
    stuck_theta_[j] = pushing && sensors_.frozen_theta[j] > 0 ? stuck_theta_[j] + 1 : 0;
    bool link_stuck = sensors_.link_ok[j] && stuck(j, stuck_q_[j]);
    bool motor_stuck = springs_.flexible[j] && sensors_.motor_ok[j] && stuck(j, stuck_theta_[j]);
    // On a flexible joint, also stuck: repeating its value while the other encoder moved by more
    // than half the deflection the actuator can hold (tau_max / K) plus a quantum: the spring
    // cannot absorb that. Off with the other stuck check (stuck_time = inf).
    // A rigid joint's one encoder repeating its value while the joint's model moved by kRigidStuckMotion.
    if (!springs_.flexible[j] && sensors_.link_ok[j] && sensors_.frozen_q[j] > 0 &&
        stuck_cycles_ < std::numeric_limits<int>::max() &&
        std::abs(observer_theta_[j] - sensors_.measured.q[j]) > kRigidStuckMotion + options_.sensors.quantization) {
      link_stuck = true;
    }
    if (springs_.flexible[j] && sensors_.link_ok[j] && sensors_.motor_ok[j] && stuck_cycles_ < std::numeric_limits<int>::max()) {
      if (sensors_.frozen_q[j] == 1) frozen_partner_q_[j] = sensors_.measured.theta[j];
      if (sensors_.frozen_theta[j] == 1) frozen_partner_theta_[j] = sensors_.measured.q[j];
      const double motion = 0.5 * tau_max_[j] / springs_.stiffness[j] + options_.sensors.quantization;
      link_stuck |= sensors_.frozen_q[j] > 0 && std::abs(sensors_.measured.theta[j] - frozen_partner_q_[j]) > motion;
      motor_stuck |= sensors_.frozen_theta[j] > 0 && std::abs(sensors_.measured.q[j] - frozen_partner_theta_[j]) > motion;
      // ... or while the motor model, on its own since the value froze, moved that far: then a link
      // encoder frozen as well is not trusted either (nothing measures the joint).
      if (sensors_.frozen_theta[j] > 0 && std::abs(observer_theta_[j] - sensors_.measured.theta[j]) > motion) {
        motor_stuck = true;
        link_stuck |= sensors_.frozen_q[j] > 0;
      }
      // ... or both repeat their values while the whole joint's model moved by kRigidStuckMotion.
      if (std::abs(frozen_motion_[j]) > kRigidStuckMotion + options_.sensors.quantization) link_stuck = motor_stuck = true;
    }
    if (link_stuck || motor_stuck) faults |= bit(FaultCode::SensorStuck);
    if (link_stuck) link_distrusted_[j] = true;
    if (motor_stuck) motor_distrusted_[j] = true;
    if (!springs_.flexible[j]) motor_distrusted_[j] = link_distrusted_[j];
    // Implausible: a deflection the spring cannot take. The encoder frozen longer is the culprit;
    // without one, the link encoder is blamed: the hold then runs on the collocated motor encoder,
    // which is stable through the spring whichever encoder was wrong, and the brakes bound the rest.
    if (sensors_.link_ok[j] && sensors_.motor_ok[j] && !link_distrusted_[j] && !motor_distrusted_[j] &&
        std::abs(sensors_.measured.theta[j] - sensors_.measured.q[j]) > deflection_max_[j]) {
      faults |= bit(FaultCode::SensorImplausible);
      motor_distrusted_[j] = sensors_.frozen_theta[j] > sensors_.frozen_q[j];
      link_distrusted_[j] = !motor_distrusted_[j];
    }
    if (link_distrusted_[j]) sensors_.link_ok[j] = false;
    if (motor_distrusted_[j]) sensors_.motor_ok[j] = false;
    if (sensors_.link_ok[j]) {
      if (limits_[j].position_beyond(sensors_.measured.q[j], o.joint_limit_margin)) faults |= bit(FaultCode::JointLimit);
      if (std::abs(sensors_.measured.qd[j]) > o.speed_limit * qd_max_[j]) faults |= bit(FaultCode::OverSpeed);
      if (!safe_ && std::abs(ref_.q[j] - sensors_.measured.q[j]) > o.tracking_limit) faults |= bit(FaultCode::TrackingError);
      last_valid_.q[j] = sensors_.measured.q[j];
      last_valid_.qd[j] = sensors_.measured.qd[j];
    } else {
      sensors_.measured.q[j] = last_valid_.q[j];
      sensors_.measured.qd[j] = 0.0;
    }
    if (sensors_.motor_ok[j]) {
      last_valid_.theta[j] = sensors_.measured.theta[j];
      last_valid_.thetad[j] = sensors_.measured.thetad[j];
    } else {
      sensors_.measured.theta[j] = last_valid_.theta[j];
      sensors_.measured.thetad[j] = 0.0;
    }
  }
  return faults;
}

std::int32_t ControlLoop::check_command(const VectorJ& tau) {
  if (tau.size() != n_ || !tau.allFinite()) return bit(FaultCode::ControllerNan);
  const double slack = 1.0 + options_.safety.torque_tolerance;
  std::int32_t faults = 0;
  for (int j = 0; j < n_; ++j) {
    if (std::abs(tau[j]) > tau_max_[j] * slack) faults |= bit(FaultCode::ControllerLimit);
    // The share of cycles at the limit, low-passed over saturation_time: held there that long, or
    // chattering between the limits (a limit cycle a run of saturated cycles would not show).
    const double at_limit = std::abs(tau[j]) >= tau_max_[j] * (1.0 - 1e-9) ? 1.0 : 0.0;
    saturated_share_[j] += saturation_gain_ * (at_limit - saturated_share_[j]);
    if (saturated_share_[j] >= kSaturatedShare) faults |= bit(FaultCode::Saturation);
  }
  return faults;
}

// The hold targets: motor angles of the last trusted values; a joint whose motor encoder is not
// trusted holds its link angle with the spring carrying gravity.
void ControlLoop::enter_safe_state(std::int32_t faults) {
  safe_ = true;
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
  // The lowest set bit names the fault.
  log_.first_fault = static_cast<FaultCode>(faults & -faults);
  log_.fault_cycle = cycle_;
}

// A flexible joint's motor model, B thetadd = tau - K (theta - q) - D (thetad - qd) driven by the
// applied torque and the link encoder (friction unknown), stands in for its motor encoder. It
// follows the encoder while that moves and runs on its own from the cycle the value froze or
// failed, so that it is current when a stuck encoder is recognized later.
void ControlLoop::track_motor_model() {
  const double dt = options_.period;
  bool have_model = false, have_gravity = false;
  for (int j = 0; j < n_; ++j) {
    if (!springs_.flexible[j]) {
      // A rigid joint's model, J qdd = tau - g(q) (J the diagonal of M + B at the last trusted
      // angles), runs while its one encoder repeats its value, for the stuck check.
      if (sensors_.link_ok[j] && sensors_.frozen_q[j] == 0) {
        observer_theta_[j] = sensors_.measured.q[j];
        observer_thetad_[j] = sensors_.measured.qd[j];
        continue;
      }
      if (!have_gravity) {
        rigid_inertia_ = nominal_.mass_matrix(last_valid_.q).diagonal() + springs_.rotor_inertia;
        nominal_.gravity_torques(last_valid_.q);
        have_model = have_gravity = true;
      }
      observer_thetad_[j] += dt * (tau_[j] - nominal_.gravity[j]) / rigid_inertia_[j];
      observer_theta_[j] += dt * observer_thetad_[j];
      continue;
    }
    track_frozen_joint(j, have_model);
    if (sensors_.motor_ok[j] && sensors_.frozen_theta[j] == 0) {
      observer_theta_[j] = sensors_.measured.theta[j];
      observer_thetad_[j] = sensors_.measured.thetad[j];
    } else if (sensors_.link_ok[j]) {
      const double spring =
          springs_.stiffness[j] * (observer_theta_[j] - sensors_.measured.q[j]) + springs_.damping[j] * (observer_thetad_[j] - sensors_.measured.qd[j]);
      observer_thetad_[j] += dt * (tau_[j] - spring) / springs_.rotor_inertia[j];
      observer_theta_[j] += dt * observer_thetad_[j];
    }
  }
}

// While both encoders of a flexible joint repeat their values, the whole joint's model,
// (B + M) qdd = tau - K (theta - q), from rest at the cycle they froze, with the load the spring
// carried then (at rest, what it holds). What the deflection's quanta cannot resolve does not move
// it, so that a joint at rest on quantized encoders is not taken for a stuck one.
void ControlLoop::track_frozen_joint(int j, bool& have_inertia) {
  if (!(sensors_.link_ok[j] && sensors_.motor_ok[j] && sensors_.frozen_q[j] > 0 && sensors_.frozen_theta[j] > 0) ||
      stuck_cycles_ == std::numeric_limits<int>::max()) {
    frozen_motion_[j] = frozen_speed_[j] = 0.0;
    return;
  }
  if (!have_inertia) {
    rigid_inertia_ = nominal_.mass_matrix(last_valid_.q).diagonal() + springs_.rotor_inertia;
    have_inertia = true;
  }
  const double load = springs_.stiffness[j] * (sensors_.measured.theta[j] - sensors_.measured.q[j]);
  const double unresolved = springs_.stiffness[j] * options_.sensors.quantization;
  const double push = tau_[j] - load;
  frozen_speed_[j] += options_.period * std::copysign(std::max(0.0, std::abs(push) - unresolved), push) / rigid_inertia_[j];
  frozen_motion_[j] += options_.period * frozen_speed_[j];
}

void ControlLoop::safe_torque() {
  for (int j = 0; j < n_; ++j) {
    if (plant_.braked()[j]) continue;  // the brake holds, with the torque it was engaged with
    const HoldOutcome outcome = hold_joint(j);
    if (outcome == HoldOutcome::Held) continue;
    plant_.engage_brake(j);
    // At the end of a hold the motor keeps its last torque, so that the brake takes no step of load
    // that would set the spring ringing; otherwise the hold's gravity feed-forward (zero-torque
    // mode: none).
    if (options_.safety.mode == SafeMode::ZeroTorque) {
      tau_[j] = 0.0;
    } else if (outcome == HoldOutcome::Done) {
      continue;
    } else {
      tau_[j] = std::clamp(hold_gravity_[j], -tau_max_[j], tau_max_[j]);
    }
  }
}

// One joint's controlled stop: the motor-side PD on its trusted encoder or motor model. Braked
// instead: in zero-torque mode or with no trusted encoder (Unheld), when the motion monitor trips
// (Tripped), or once the hold has lasted brake_delay (Done).
ControlLoop::HoldOutcome ControlLoop::hold_joint(int j) {
  const SafetyOptions& o = options_.safety;
  if (o.mode == SafeMode::ZeroTorque) return HoldOutcome::Unheld;
  double theta = sensors_.measured.theta[j], thetad = sensors_.measured.thetad[j];
  JointObserver* observer = nullptr;
  observing_[j] = observing_[j] && !sensors_.motor_ok[j];
  if (!sensors_.motor_ok[j]) {
    if (!springs_.flexible[j] || !sensors_.link_ok[j]) return HoldOutcome::Unheld;
    observer = &hold_observer(j);
    theta = hold_theta_[j] + observer->state[0];
    thetad = observer->state[1];
  }
  // The stop is achieved: the brake takes over once the held motor is still (a brake on a moving
  // motor would leave its link ringing on the lightly damped spring).
  if (cycle_ - log_.fault_cycle >= brake_cycles_ && std::abs(thetad) < kStandstillSpeed) return HoldOutcome::Done;
  // The speed limit applies once the hold has had kStopTime to decelerate the motor.
  const bool stopping = (cycle_ - log_.fault_cycle) * options_.period < kStopTime;
  if (std::abs(theta - hold_theta_[j]) > o.monitor_angle ||
      (!stopping && std::abs(thetad) > o.monitor_speed * qd_max_[j])) {
    return HoldOutcome::Tripped;
  }
  tau_[j] = std::clamp(hold_gravity_[j] + safe_kp_[j] * (hold_theta_[j] - theta) - safe_kd_[j] * thetad,
                       -tau_max_[j], tau_max_[j]);
  if (observer != nullptr) observer->update(tau_[j] - hold_gravity_[j], sensors_.measured.q[j] - hold_q_[j]);
  return HoldOutcome::Held;
}

// The observer of a held joint whose motor encoder failed, designed at the hold's inertia and started
// from the motor model (current until the encoder failed or froze) and the link encoder.
JointObserver& ControlLoop::hold_observer(int j) {
  JointObserver& observer = hold_observers_[j];
  if (observing_[j]) return observer;
  observer.design(springs_.rotor_inertia[j], hold_inertia_[j], springs_.stiffness[j], springs_.damping[j],
                  options_.period);
  JointObserver::Vector5d x;
  x << observer_theta_[j] - hold_theta_[j], observer_thetad_[j], sensors_.measured.q[j] - hold_q_[j],
      sensors_.measured.qd[j], 0.0;
  observer.start(x);
  observing_[j] = true;
  return observer;
}

void ControlLoop::record(double t, std::int32_t faults) {
  const int k = log_.size;
  log_.t[k] = t;
  log_.q_ref.row(k) = ref_.q.transpose();
  log_.qd_ref.row(k) = ref_.qd.transpose();
  log_.q.row(k) = plant_.q().transpose();
  log_.qd.row(k) = plant_.qd().transpose();
  log_.theta.row(k) = plant_.theta().transpose();
  log_.tau.row(k) = tau_.transpose();
  // The plant's own placements at q: its next dynamics call reuses them.
  Dynamics& dynamics = plant_.dynamics();
  const FrameOrigins& links = dynamics.frame_origins(plant_.q());
  log_.tool.row(k) = dynamics.tool_position.transpose();
  for (int i = 0; i < n_; ++i) log_.links.block<1, 3>(k, 3 * i) = links.row(i);
  log_.faults[k] = faults;
  log_.size = k + 1;
}

LoopStatus ControlLoop::step() {
  if (log_.size >= log_.capacity()) return LoopStatus::LogFull;
  const double t = cycle_ * options_.period;
  if (halted_) {
    tau_.setZero();
    record(t, 0);
    ++cycle_;
    return LoopStatus::Halted;
  }
  reference_->sample(t, ref_);
  while (next_payload_ < payload_variants_.size() &&
         t >= options_.disturbances.payload_changes[next_payload_].time) {
    plant_.select_payload(payload_variants_[next_payload_++]);
  }
  std::int32_t faults = check_measurement(sensors_.read(t, plant_.q(), plant_.theta(), last_valid_));
  track_motor_model();
  const bool was_safe = safe_;
  if (!safe_) {
    if (faults == 0) {
      try {
        const VectorJ& command = controller_->compute(ref_, sensors_.measured, options_.period);
        faults |= check_command(command);
        if (faults == 0) tau_ = command;
      } catch (...) {
        faults |= bit(FaultCode::ControllerNan);
      }
    }
    if (faults != 0) enter_safe_state(faults);
  }
  if (safe_) safe_torque();
  disturbance_.sample(t);
  record(t, faults);
  ++cycle_;
  if (plant_.advance(tau_, disturbance_.motor(), disturbance_.link(), options_.period) != PlantStatus::Ok) {
    log_.faults[log_.size - 1] |= bit(FaultCode::PlantDiverged);
    if (log_.fault_cycle < 0) {
      log_.first_fault = FaultCode::PlantDiverged;
      log_.fault_cycle = cycle_ - 1;
    }
    safe_ = halted_ = true;
    return LoopStatus::Halted;
  }
  if (safe_ && !was_safe) return LoopStatus::Fault;
  return safe_ ? LoopStatus::Safe : LoopStatus::Ok;
}

int ControlLoop::run_cycles(int steps, bool stop_at_fault, const std::function<bool()>* keep_going) {
  require(steps >= 0, "steps", "must be >= 0", steps);
  int done = 0;
  while (done < steps && (keep_going == nullptr || (*keep_going)())) {
    const LoopStatus status = step();
    if (status == LoopStatus::LogFull) break;
    ++done;
    if (status == LoopStatus::Halted || (stop_at_fault && status == LoopStatus::Fault)) break;
  }
  return done;
}

int ControlLoop::run(int steps) { return run_cycles(steps, false); }

int ControlLoop::run(int steps, const std::function<bool()>& keep_going) {
  return run_cycles(steps, false, &keep_going);
}

int ControlLoop::run_until_fault(int steps) { return run_cycles(steps, true); }

const Metrics& ControlLoop::evaluate(double settle_band_mm, double vibration_cutoff_hz) {
  return evaluator_.evaluate(log_, hold_start_, settle_band_mm, vibration_cutoff_hz);
}

const Metrics& ControlLoop::evaluate_before_fault(double settle_band_mm, double vibration_cutoff_hz) {
  require(log_.fault_cycle != 0, "log.fault_cycle", "must be > 0: no cycle ran before the fault", log_.fault_cycle);
  const int size = log_.size;
  if (log_.fault_cycle > 0) log_.size = std::min(size, log_.fault_cycle);
  try {
    evaluator_.evaluate(log_, hold_start_, settle_band_mm, vibration_cutoff_hz);
  } catch (...) {
    log_.size = size;
    throw;
  }
  log_.size = size;
  return evaluator_.metrics;
}

}  // namespace psofnn
