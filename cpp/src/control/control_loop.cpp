#include "psofnn/control/control_loop.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace psofnn {

namespace {

std::string indexed(const std::string& where, std::size_t i) { return where + "[" + std::to_string(i) + "]"; }

void require_window(double start, double stop, const std::string& where) {
  require_finite(start, where + ".start");
  require(!std::isnan(stop) && stop > start, where + ".stop", "must be > start", stop);
}

void require_joint(int joint, int dof, bool allow_all, const std::string& where) {
  require((allow_all && joint == -1) || (joint >= 0 && joint < dof), where + ".joint",
          std::string("must be in [0, ") + std::to_string(dof) + ")" + (allow_all ? " or all" : ""), joint);
}

VectorJ per_joint_or(const VectorJ& values, int dof, double fallback) {
  return values.size() == 0 ? VectorJ(VectorJ::Constant(dof, fallback)) : values;
}

bool active(double t, double start, double stop) { return t >= start && t < stop; }

// Cycles in `time` (at least one); inf (check off) gives the largest int.
int cycles(double time, double period) {
  const double n = std::ceil(time / period - 1e-9);
  return n >= static_cast<double>(std::numeric_limits<int>::max()) ? std::numeric_limits<int>::max()
                                                                    : std::max(1, static_cast<int>(n));
}

constexpr auto bit(FaultCode code) { return static_cast<std::int32_t>(code); }

}  // namespace

const char* status_name(LoopStatus status) { return name_of(kLoopStatusNames, status); }

// ---- option validation --------------------------------------------------------------------------

void SensorOptions::validate(const std::string& where) const {
  require_nonnegative(link_noise, where + ".link_noise");
  require_nonnegative(motor_noise, where + ".motor_noise");
  require_nonnegative(quantization, where + ".quantization");
  require_positive(velocity_cutoff_hz, where + ".velocity_cutoff_hz");
}

void TorqueDisturbance::validate(int dof, const std::string& where) const {
  require_finite(amplitude, where + ".amplitude");
  require_nonnegative(frequency_hz, where + ".frequency_hz");
  require_finite(phase, where + ".phase");
  require(kind != DisturbanceKind::Noise || amplitude >= 0.0, where + ".amplitude",
          "must be >= 0 for noise (it is the sigma)", amplitude);
  require_joint(joint, dof, true, where);
  require_window(start, stop, where);
}

void DisturbanceOptions::validate(int dof, const std::string& where) const {
  for (std::size_t i = 0; i < torques.size(); ++i) torques[i].validate(dof, indexed(where + ".torques", i));
  for (std::size_t i = 0; i < payload_changes.size(); ++i) {
    const std::string w = indexed(where + ".payload_changes", i);
    require_finite(payload_changes[i].time, w + ".time");
    require_nonnegative(payload_changes[i].mass, w + ".mass");
  }
}

void SensorFault::validate(int dof, const std::string& where) const {
  require_joint(joint, dof, false, where);
  require_window(start, stop, where);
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
}

void LoopOptions::validate(int dof) const {
  require(std::isfinite(period) && period > 0.0 && period <= 1.0, "period", "must be in (0, 1] s", period);
  require(steps >= 1, "steps", "must be >= 1", steps);
  require(steps <= kMaxLoopSteps, "steps", "must be <= " + std::to_string(kMaxLoopSteps) + " (the log is preallocated)",
          steps);
  char gigabytes[32];
  std::snprintf(gigabytes, sizeof gigabytes, "%.2f", LoopLog::bytes(dof, steps) / 1e9);
  require(LoopLog::bytes(dof, steps) <= kMaxLogBytes, "steps",
          "a " + std::to_string(dof) + "-joint log of that many cycles needs " + gigabytes +
              " GB, more than the 4 GiB limit (kMaxLogBytes: at most " +
              std::to_string(static_cast<long long>(kMaxLogBytes / LoopLog::bytes(dof, 1))) + " cycles)",
          steps);
  require(std::isnan(hold_start) || std::isfinite(hold_start), "hold_start", "must be finite", hold_start);
  plant.validate(dof);
  sensors.validate();
  disturbances.validate(dof);
  for (std::size_t i = 0; i < faults.size(); ++i) faults[i].validate(dof, indexed("faults", i));
  safety.validate(dof);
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
      log_(allocate_log(model.dof(), options.steps, options.period)) {
  require(reference.dof() == n_, "reference.dof", "must match the robot's dof " + std::to_string(n_), reference.dof());
  require(controller.dof() == n_, "controller.dof", "must match the robot's dof " + std::to_string(n_),
          controller.dof());
  hold_start_ = std::isnan(options_.hold_start) ? reference.duration() : options_.hold_start;
  velocity_filter_ = 1.0 - std::exp(-2.0 * M_PI * options_.sensors.velocity_cutoff_hz * options_.period);
  std::stable_sort(options_.disturbances.payload_changes.begin(), options_.disturbances.payload_changes.end(),
                   [](const PayloadChange& a, const PayloadChange& b) { return a.time < b.time; });
  for (const PayloadChange& change : options_.disturbances.payload_changes) {
    payload_variants_.push_back(plant_.prepare_payload(change.mass));
  }
  q_min_ = model.q_min();
  q_max_ = model.q_max();
  tau_max_ = model.tau_max();
  qd_max_.resize(n_);
  stiffness_.resize(n_);
  damping_.resize(n_);
  rotor_.resize(n_);
  deflection_max_.resize(n_);
  flexible_.resize(n_);
  for (int j = 0; j < n_; ++j) {
    const JointFlexibility& f = model.links()[j].flexibility;
    qd_max_[j] = model.links()[j].limits.qd_max;
    flexible_[j] = f.is_flexible();
    stiffness_[j] = f.stiffness;
    damping_[j] = f.damping;
    rotor_[j] = f.rotor_inertia;
    deflection_max_[j] = flexible_[j] ? options_.safety.deflection_limit * tau_max_[j] / f.stiffness
                                      : std::numeric_limits<double>::infinity();
  }
  safe_kp_ = per_joint_or(options_.safety.kp, n_, 20.0);
  safe_kd_ = per_joint_or(options_.safety.kd, n_, 1.0);
  stuck_cycles_ = cycles(options_.safety.stuck_time, options_.period);
  saturation_cycles_ = cycles(options_.safety.saturation_time, options_.period);
  stuck_values_.assign(options_.faults.size(), 0.0);
  for (Flags* f : {&link_ok_, &motor_ok_, &link_distrusted_, &motor_distrusted_, &has_previous_q_,
                   &has_previous_theta_}) {
    f->setConstant(n_, false);
  }
  for (Counts* c : {&frozen_q_, &frozen_theta_, &stuck_q_, &stuck_theta_, &saturated_}) c->setZero(n_);
  for (Measurement* m : {&measured_, &last_valid_}) {
    m->q.setZero(n_);
    m->qd.setZero(n_);
    m->theta.setZero(n_);
    m->thetad.setZero(n_);
  }
  for (VectorJ* v : {&ref_.q, &ref_.qd, &ref_.qdd, &ref_.jerk, &previous_q_, &previous_theta_, &tau_, &tau_motor_,
                     &tau_link_, &hold_q_, &hold_theta_, &hold_gravity_, &observer_theta_, &observer_thetad_,
                     &frozen_partner_q_, &frozen_partner_theta_}) {
    v->setZero(n_);
  }
  reset();
}

void ControlLoop::reset() {
  reference_->sample(0.0, ref_);
  plant_.reset(ref_.q);
  controller_->reset();
  for (Measurement* m : {&measured_, &last_valid_}) {
    m->q = plant_.q();
    m->theta = plant_.theta();
    m->qd.setZero();
    m->thetad.setZero();
  }
  log_.clear();
  sensor_rng_.seed(options_.sensors.seed);
  disturbance_rng_.seed(options_.disturbances.seed);
  sensor_normal_.reset();
  disturbance_normal_.reset();
  next_payload_ = 0;
  // The speed filter and every detector start afresh: a run after reset() equals the first.
  for (Flags* f : {&link_distrusted_, &motor_distrusted_, &has_previous_q_, &has_previous_theta_}) f->setConstant(false);
  for (Counts* c : {&frozen_q_, &frozen_theta_, &stuck_q_, &stuck_theta_, &saturated_}) c->setZero();
  std::fill(stuck_values_.begin(), stuck_values_.end(), std::numeric_limits<double>::quiet_NaN());
  previous_q_.setZero();
  previous_theta_.setZero();
  frozen_partner_q_.setZero();
  frozen_partner_theta_.setZero();
  observer_theta_ = plant_.theta();
  observer_thetad_.setZero();
  cycle_ = 0;
  safe_ = false;
  halted_ = false;
  tau_.setZero();
}

double ControlLoop::quantize(double value) const {
  const double quantum = options_.sensors.quantization;
  return quantum > 0.0 ? quantum * std::round(value / quantum) : value;
}

std::int32_t ControlLoop::read_sensors(double t) {
  const std::int32_t faults = read_encoders(t);
  estimate_speeds();
  return faults;
}

// Encoder values with noise, quantization and the injected faults; flags which values arrived.
std::int32_t ControlLoop::read_encoders(double t) {
  const SensorOptions& s = options_.sensors;
  for (int j = 0; j < n_; ++j) {
    const double link = quantize(plant_.q()[j] + s.link_noise * sensor_normal_(sensor_rng_));
    const double motor_noise = s.motor_noise * sensor_normal_(sensor_rng_);
    measured_.q[j] = link;
    measured_.theta[j] = flexible_[j] ? quantize(plant_.theta()[j] + motor_noise) : link;
    link_ok_[j] = motor_ok_[j] = true;
  }
  std::int32_t faults = 0;
  for (std::size_t i = 0; i < options_.faults.size(); ++i) {
    const SensorFault& f = options_.faults[i];
    if (!active(t, f.start, f.stop)) continue;
    const bool motor = f.motor_side && flexible_[f.joint];  // a rigid joint's one encoder is the link's
    double& value = motor ? measured_.theta[f.joint] : measured_.q[f.joint];
    switch (f.kind) {
      case SensorFaultKind::Nan: value = std::numeric_limits<double>::quiet_NaN(); break;
      case SensorFaultKind::Missing:
        (motor ? motor_ok_ : link_ok_)[f.joint] = false;
        faults |= bit(FaultCode::SensorMissing);
        break;
      case SensorFaultKind::Stuck:
        if (std::isnan(stuck_values_[i])) stuck_values_[i] = value;
        value = stuck_values_[i];
        break;
    }
  }
  for (int j = 0; j < n_; ++j) {
    if (!flexible_[j]) {
      measured_.theta[j] = measured_.q[j];
      motor_ok_[j] = link_ok_[j];
    }
    if (!std::isfinite(measured_.q[j]) || !std::isfinite(measured_.theta[j])) {
      faults |= bit(FaultCode::SensorNan);
      if (!std::isfinite(measured_.q[j])) link_ok_[j] = false;
      if (!std::isfinite(measured_.theta[j])) motor_ok_[j] = false;
      if (!flexible_[j]) link_ok_[j] = motor_ok_[j] = false;
    }
  }
  return faults;
}

// Low-passed differences of consecutive values that arrived; an encoder without a previous value
// (first cycle, or back after a gap) reads speed 0. A value that did not arrive holds the last one.
void ControlLoop::estimate_speeds() {
  const double a = velocity_filter_;
  const double dt = options_.period;
  const auto filter = [&](bool ok, double& value, double& speed, double& previous, double last_value,
                          double last_speed, bool& has_previous, int& frozen) {
    if (!ok) {
      value = last_value;
      speed = 0.0;
      has_previous = false;
      frozen = 0;
      return;
    }
    frozen = has_previous && value == previous ? frozen + 1 : 0;
    speed = has_previous ? last_speed + a * ((value - previous) / dt - last_speed) : 0.0;
    previous = value;
    has_previous = true;
  };
  for (int j = 0; j < n_; ++j) {
    bool has_q = has_previous_q_[j], has_theta = has_previous_theta_[j];
    filter(link_ok_[j], measured_.q[j], measured_.qd[j], previous_q_[j], last_valid_.q[j], last_valid_.qd[j], has_q,
           frozen_q_[j]);
    filter(motor_ok_[j], measured_.theta[j], measured_.thetad[j], previous_theta_[j], last_valid_.theta[j],
           last_valid_.thetad[j], has_theta, frozen_theta_[j]);
    has_previous_q_[j] = has_q;
    has_previous_theta_[j] = has_theta;
  }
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
    stuck_q_[j] = pushing && frozen_q_[j] > 0 ? stuck_q_[j] + 1 : 0;
    stuck_theta_[j] = pushing && frozen_theta_[j] > 0 ? stuck_theta_[j] + 1 : 0;
    bool link_stuck = link_ok_[j] && stuck(j, stuck_q_[j]);
    bool motor_stuck = flexible_[j] && motor_ok_[j] && stuck(j, stuck_theta_[j]);
    // On a flexible joint, also stuck: repeating its value while the other encoder moved by more
    // than half the deflection the actuator can hold (tau_max / K) plus a quantum: the spring
    // cannot absorb that. Off with the other stuck check (stuck_time = inf).
    if (flexible_[j] && link_ok_[j] && motor_ok_[j] && stuck_cycles_ < std::numeric_limits<int>::max()) {
      if (frozen_q_[j] == 1) frozen_partner_q_[j] = measured_.theta[j];
      if (frozen_theta_[j] == 1) frozen_partner_theta_[j] = measured_.q[j];
      const double motion = 0.5 * tau_max_[j] / stiffness_[j] + options_.sensors.quantization;
      link_stuck |= frozen_q_[j] > 0 && std::abs(measured_.theta[j] - frozen_partner_q_[j]) > motion;
      motor_stuck |= frozen_theta_[j] > 0 && std::abs(measured_.q[j] - frozen_partner_theta_[j]) > motion;
    }
    if (link_stuck || motor_stuck) faults |= bit(FaultCode::SensorStuck);
    if (link_stuck) link_distrusted_[j] = true;
    if (motor_stuck) motor_distrusted_[j] = true;
    if (!flexible_[j]) motor_distrusted_[j] = link_distrusted_[j];
    // Implausible: a deflection the spring cannot take. The encoder frozen longer is the culprit;
    // without one, both are.
    if (link_ok_[j] && motor_ok_[j] && !link_distrusted_[j] && !motor_distrusted_[j] &&
        std::abs(measured_.theta[j] - measured_.q[j]) > deflection_max_[j]) {
      faults |= bit(FaultCode::SensorImplausible);
      link_distrusted_[j] = frozen_q_[j] >= frozen_theta_[j];
      motor_distrusted_[j] = frozen_theta_[j] >= frozen_q_[j];
    }
    if (link_distrusted_[j]) link_ok_[j] = false;
    if (motor_distrusted_[j]) motor_ok_[j] = false;
    if (link_ok_[j]) {
      const double margin = o.joint_limit_margin;
      if (measured_.q[j] < q_min_[j] - margin || measured_.q[j] > q_max_[j] + margin) faults |= bit(FaultCode::JointLimit);
      if (std::abs(measured_.qd[j]) > o.speed_limit * qd_max_[j]) faults |= bit(FaultCode::OverSpeed);
      if (!safe_ && std::abs(ref_.q[j] - measured_.q[j]) > o.tracking_limit) faults |= bit(FaultCode::TrackingError);
      last_valid_.q[j] = measured_.q[j];
      last_valid_.qd[j] = measured_.qd[j];
    } else {
      measured_.q[j] = last_valid_.q[j];
      measured_.qd[j] = 0.0;
    }
    if (motor_ok_[j]) {
      last_valid_.theta[j] = measured_.theta[j];
      last_valid_.thetad[j] = measured_.thetad[j];
    } else {
      measured_.theta[j] = last_valid_.theta[j];
      measured_.thetad[j] = 0.0;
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
    saturated_[j] = std::abs(tau[j]) >= tau_max_[j] * (1.0 - 1e-9) ? saturated_[j] + 1 : 0;
    if (saturated_[j] >= saturation_cycles_) faults |= bit(FaultCode::Saturation);
  }
  return faults;
}

// The hold targets: motor angles of the last trusted values; a joint whose motor encoder is not
// trusted holds its link angle with the spring carrying gravity.
void ControlLoop::enter_safe_state(std::int32_t faults) {
  safe_ = true;
  // A distrusted encoder's last values are not trusted either (a stuck one repeated them).
  for (int j = 0; j < n_; ++j) {
    hold_q_[j] = link_distrusted_[j] && flexible_[j] ? last_valid_.theta[j] : last_valid_.q[j];
  }
  hold_gravity_ = nominal_.gravity_torques(hold_q_);
  for (int j = 0; j < n_; ++j) {
    hold_theta_[j] = motor_distrusted_[j] && flexible_[j] ? hold_q_[j] + hold_gravity_[j] / stiffness_[j]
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
  for (int j = 0; j < n_; ++j) {
    if (!flexible_[j]) continue;
    if (motor_ok_[j] && frozen_theta_[j] == 0) {
      observer_theta_[j] = measured_.theta[j];
      observer_thetad_[j] = measured_.thetad[j];
    } else if (link_ok_[j]) {
      const double spring =
          stiffness_[j] * (observer_theta_[j] - measured_.q[j]) + damping_[j] * (observer_thetad_[j] - measured_.qd[j]);
      observer_thetad_[j] += dt * (tau_[j] - spring) / rotor_[j];
      observer_theta_[j] += dt * observer_thetad_[j];
    }
  }
}

void ControlLoop::safe_torque() {
  if (options_.safety.mode == SafeMode::ZeroTorque) {
    tau_.setZero();
    return;
  }
  for (int j = 0; j < n_; ++j) {
    double theta = measured_.theta[j], thetad = measured_.thetad[j];
    if (!motor_ok_[j]) {
      if (!flexible_[j] || !link_ok_[j]) {
        tau_[j] = std::clamp(hold_gravity_[j], -tau_max_[j], tau_max_[j]);  // no trusted encoder: brake-like
        continue;
      }
      theta = observer_theta_[j];
      thetad = observer_thetad_[j];
    }
    tau_[j] = hold_gravity_[j] + safe_kp_[j] * (hold_theta_[j] - theta) - safe_kd_[j] * thetad;
    tau_[j] = std::clamp(tau_[j], -tau_max_[j], tau_max_[j]);
  }
}

void ControlLoop::disturbances(double t) {
  tau_motor_.setZero();
  tau_link_.setZero();
  for (const TorqueDisturbance& d : options_.disturbances.torques) {
    if (!active(t, d.start, d.stop)) continue;
    VectorJ& target = d.side == DisturbanceSide::Motor ? tau_motor_ : tau_link_;
    const int first = d.joint < 0 ? 0 : d.joint;
    const int last = d.joint < 0 ? n_ : d.joint + 1;
    // One sin() per disturbance, not per joint.
    const double sine =
        d.kind == DisturbanceKind::Sine ? d.amplitude * std::sin(2.0 * M_PI * d.frequency_hz * t + d.phase) : 0.0;
    for (int j = first; j < last; ++j) {
      switch (d.kind) {
        case DisturbanceKind::Sine: target[j] += sine; break;
        case DisturbanceKind::Step: target[j] += d.amplitude; break;
        case DisturbanceKind::Noise: target[j] += d.amplitude * disturbance_normal_(disturbance_rng_); break;
      }
    }
  }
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
  std::int32_t faults = check_measurement(read_sensors(t));
  track_motor_model();
  const bool was_safe = safe_;
  if (!safe_) {
    if (faults == 0) {
      try {
        const VectorJ& command = controller_->compute(ref_, measured_, options_.period);
        faults |= check_command(command);
        if (faults == 0) tau_ = command;
      } catch (...) {
        faults |= bit(FaultCode::ControllerNan);
      }
    }
    if (faults != 0) enter_safe_state(faults);
  }
  if (safe_) safe_torque();
  disturbances(t);
  record(t, faults);
  ++cycle_;
  if (plant_.advance(tau_, tau_motor_, tau_link_, options_.period) != PlantStatus::Ok) {
    log_.faults[log_.size - 1] |= static_cast<std::int32_t>(FaultCode::PlantDiverged);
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

int ControlLoop::run(int steps) {
  require(steps >= 0, "steps", "must be >= 0", steps);
  int done = 0;
  while (done < steps) {
    const LoopStatus status = step();
    if (status == LoopStatus::LogFull) break;
    ++done;
    if (status == LoopStatus::Halted) break;
  }
  return done;
}

const Metrics& ControlLoop::evaluate(double settle_band_mm, double vibration_cutoff_hz) {
  return evaluator_.evaluate(log_, hold_start_, settle_band_mm, vibration_cutoff_hz);
}

}  // namespace psofnn
