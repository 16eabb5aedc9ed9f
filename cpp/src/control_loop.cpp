#include "psofnn/control_loop.hpp"

#include <algorithm>
#include <cmath>

namespace psofnn {

namespace {

std::string indexed(const std::string& where, std::size_t i) { return where + "[" + std::to_string(i) + "]"; }

void require_window(double start, double stop, const std::string& where) {
  require(std::isfinite(start), where + ".start", "must be finite", start);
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

}  // namespace

const char* status_name(LoopStatus status) {
  switch (status) {
    case LoopStatus::Ok: return "ok";
    case LoopStatus::Fault: return "fault";
    case LoopStatus::Safe: return "safe";
    case LoopStatus::Halted: return "halted";
    case LoopStatus::LogFull: return "log_full";
  }
  return "unknown";
}

// ---- option validation --------------------------------------------------------------------------

void SensorOptions::validate(const std::string& where) const {
  require(std::isfinite(link_noise) && link_noise >= 0.0, where + ".link_noise", "must be finite and >= 0",
          link_noise);
  require(std::isfinite(motor_noise) && motor_noise >= 0.0, where + ".motor_noise", "must be finite and >= 0",
          motor_noise);
  require(std::isfinite(quantization) && quantization >= 0.0, where + ".quantization", "must be finite and >= 0",
          quantization);
  require(std::isfinite(velocity_cutoff_hz) && velocity_cutoff_hz > 0.0, where + ".velocity_cutoff_hz",
          "must be finite and > 0", velocity_cutoff_hz);
}

void TorqueDisturbance::validate(int dof, const std::string& where) const {
  require(std::isfinite(amplitude), where + ".amplitude", "must be finite", amplitude);
  require(std::isfinite(frequency_hz) && frequency_hz >= 0.0, where + ".frequency_hz", "must be finite and >= 0",
          frequency_hz);
  require(std::isfinite(phase), where + ".phase", "must be finite", phase);
  require(kind != DisturbanceKind::Noise || amplitude >= 0.0, where + ".amplitude",
          "must be >= 0 for noise (it is the sigma)", amplitude);
  require_joint(joint, dof, true, where);
  require_window(start, stop, where);
}

void DisturbanceOptions::validate(int dof, const std::string& where) const {
  for (std::size_t i = 0; i < torques.size(); ++i) torques[i].validate(dof, indexed(where + ".torques", i));
  for (std::size_t i = 0; i < payload_changes.size(); ++i) {
    const std::string w = indexed(where + ".payload_changes", i);
    require(std::isfinite(payload_changes[i].time), w + ".time", "must be finite", payload_changes[i].time);
    require(std::isfinite(payload_changes[i].mass) && payload_changes[i].mass >= 0.0, w + ".mass",
            "must be finite and >= 0", payload_changes[i].mass);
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
}

void LoopOptions::validate(int dof) const {
  require(std::isfinite(period) && period > 0.0 && period <= 1.0, "period", "must be in (0, 1] s", period);
  require(steps >= 1, "steps", "must be >= 1", steps);
  require(steps <= kMaxLoopSteps, "steps", "must be <= " + std::to_string(kMaxLoopSteps) + " (the log is preallocated)",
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
      log_(model.dof(), options.steps, options.period) {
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
  safe_kp_ = per_joint_or(options_.safety.kp, n_, 20.0);
  safe_kd_ = per_joint_or(options_.safety.kd, n_, 1.0);
  for (Measurement* m : {&measured_, &last_valid_}) {
    m->q.setZero(n_);
    m->qd.setZero(n_);
    m->theta.setZero(n_);
    m->thetad.setZero(n_);
  }
  for (VectorJ* v : {&ref_.q, &ref_.qd, &ref_.qdd, &ref_.jerk, &previous_q_, &previous_theta_, &tau_, &tau_motor_,
                     &tau_link_, &hold_theta_}) {
    v->setZero(n_);
  }
  valid_.setConstant(n_, true);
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
  first_reading_ = true;
  cycle_ = 0;
  safe_ = false;
  halted_ = false;
  tau_.setZero();
}

double ControlLoop::quantize(double value) const {
  const double quantum = options_.sensors.quantization;
  return quantum > 0.0 ? quantum * std::round(value / quantum) : value;
}

void ControlLoop::read_sensors(double t) {
  const SensorOptions& s = options_.sensors;
  const double a = velocity_filter_;
  valid_.setConstant(true);
  for (int j = 0; j < n_; ++j) {
    const double link = quantize(plant_.q()[j] + s.link_noise * sensor_normal_(sensor_rng_));
    const double motor_noise = s.motor_noise * sensor_normal_(sensor_rng_);
    measured_.q[j] = link;
    measured_.theta[j] = plant_.is_flexible() && model_.links()[j].flexibility.is_flexible()
                             ? quantize(plant_.theta()[j] + motor_noise)
                             : link;
  }
  for (const SensorFault& f : options_.faults) {
    if (!active(t, f.start, f.stop)) continue;
    double& value = f.motor_side ? measured_.theta[f.joint] : measured_.q[f.joint];
    if (f.missing) {
      valid_[f.joint] = false;
      value = f.motor_side ? last_valid_.theta[f.joint] : last_valid_.q[f.joint];
    } else {
      value = std::numeric_limits<double>::quiet_NaN();
    }
  }
  for (int j = 0; j < n_; ++j) {
    if (!std::isfinite(measured_.q[j]) || !std::isfinite(measured_.theta[j])) continue;
    if (!valid_[j]) continue;
    if (first_reading_) {
      previous_q_[j] = measured_.q[j];
      previous_theta_[j] = measured_.theta[j];
    }
    const double dt = options_.period;
    measured_.qd[j] = last_valid_.qd[j] + a * ((measured_.q[j] - previous_q_[j]) / dt - last_valid_.qd[j]);
    measured_.thetad[j] =
        last_valid_.thetad[j] + a * ((measured_.theta[j] - previous_theta_[j]) / dt - last_valid_.thetad[j]);
    if (first_reading_) measured_.qd[j] = measured_.thetad[j] = 0.0;
    previous_q_[j] = measured_.q[j];
    previous_theta_[j] = measured_.theta[j];
  }
  first_reading_ = false;
}

std::int32_t ControlLoop::check_measurement() {
  std::int32_t faults = 0;
  for (int j = 0; j < n_; ++j) {
    if (!std::isfinite(measured_.q[j]) || !std::isfinite(measured_.theta[j])) {
      faults |= static_cast<std::int32_t>(FaultCode::SensorNan);
      valid_[j] = false;
    } else if (!valid_[j]) {
      faults |= static_cast<std::int32_t>(FaultCode::SensorMissing);
    }
    if (!valid_[j]) {
      // Hold the last valid reading; its speed is unknown.
      measured_.q[j] = last_valid_.q[j];
      measured_.theta[j] = last_valid_.theta[j];
      measured_.qd[j] = measured_.thetad[j] = 0.0;
      continue;
    }
    const double margin = options_.safety.joint_limit_margin;
    if (measured_.q[j] < q_min_[j] - margin || measured_.q[j] > q_max_[j] + margin) {
      faults |= static_cast<std::int32_t>(FaultCode::JointLimit);
    }
    last_valid_.q[j] = measured_.q[j];
    last_valid_.qd[j] = measured_.qd[j];
    last_valid_.theta[j] = measured_.theta[j];
    last_valid_.thetad[j] = measured_.thetad[j];
  }
  return faults;
}

std::int32_t ControlLoop::check_command(const VectorJ& tau) const {
  if (tau.size() != n_ || !tau.allFinite()) return static_cast<std::int32_t>(FaultCode::ControllerNan);
  const double slack = 1.0 + options_.safety.torque_tolerance;
  for (int j = 0; j < n_; ++j) {
    if (std::abs(tau[j]) > tau_max_[j] * slack) return static_cast<std::int32_t>(FaultCode::ControllerLimit);
  }
  return 0;
}

void ControlLoop::enter_safe_state(std::int32_t faults) {
  safe_ = true;
  hold_theta_ = last_valid_.theta;
  // The lowest set bit names the fault.
  log_.first_fault = static_cast<FaultCode>(faults & -faults);
  log_.fault_cycle = cycle_;
}

void ControlLoop::safe_torque() {
  if (options_.safety.mode == SafeMode::ZeroTorque) {
    tau_.setZero();
    return;
  }
  const VectorJ& g = nominal_.gravity_torques(last_valid_.q);
  for (int j = 0; j < n_; ++j) {
    tau_[j] = g[j] + safe_kp_[j] * (hold_theta_[j] - measured_.theta[j]) - safe_kd_[j] * measured_.thetad[j];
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
  read_sensors(t);
  std::int32_t faults = check_measurement();
  const bool was_safe = safe_;
  if (!safe_) {
    if (faults == 0) {
      try {
        const VectorJ& command = controller_->compute(ref_, measured_, options_.period);
        faults |= check_command(command);
        if (faults == 0) tau_ = command;
      } catch (...) {
        faults |= static_cast<std::int32_t>(FaultCode::ControllerNan);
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
