#include "psofnn/control/sensors.hpp"

#include <algorithm>
#include <cmath>

#include "loop_detail.hpp"

namespace psofnn {

using control_detail::active;
using control_detail::bit;

const std::vector<OptionField<SensorOptions>>& SensorOptions::fields() {
  using O = SensorOptions;
  static const std::vector<OptionField<O>> table = {
      {"link_noise", [](O& o) -> double& { return o.link_noise; }, Absent::Default,
       "noise sigma of the link encoders [rad]"},
      {"motor_noise", [](O& o) -> double& { return o.motor_noise; }, Absent::Default,
       "noise sigma of the motor encoders [rad]"},
      {"quantization", [](O& o) -> double& { return o.quantization; }, Absent::Default,
       "encoder resolution [rad per count]; 0: continuous"},
      {"velocity_cutoff_hz", [](O& o) -> double& { return o.velocity_cutoff_hz; }, Absent::Default,
       "low-pass of the speed estimates [Hz]"},
      {"seed", [](O& o) -> std::uint64_t& { return o.seed; }, Absent::Default, "noise stream"},
      {"delay_cycles", [](O& o) -> int& { return o.delay_cycles; }, Absent::Quiet,
       "the loop reads the samples of this many cycles before (0 to 100)"}};
  return table;
}

void SensorOptions::validate(const std::string& where) const {
  require_nonnegative(link_noise, where + ".link_noise");
  require_nonnegative(motor_noise, where + ".motor_noise");
  require_nonnegative(quantization, where + ".quantization");
  require_positive(velocity_cutoff_hz, where + ".velocity_cutoff_hz");
  require(delay_cycles >= 0 && delay_cycles <= kMaxSensorDelayCycles, where + ".delay_cycles",
          "must be in [0, " + std::to_string(kMaxSensorDelayCycles) + "] cycles", delay_cycles);
}

void SensorFault::validate(int dof, const std::string& where) const {
  control_detail::require_joint(joint, dof, false, where);
  control_detail::require_window(start, stop, where);
  const auto magnitude = [&](double value, const char* key, const char* unit) {
    require(std::isfinite(value) && value != 0.0 && std::abs(value) <= kMaxSensorFaultMagnitude, where + "." + key,
            std::string("must be nonzero and at most 1e3 ") + unit + " in magnitude", value);
  };
  if (kind == SensorFaultKind::Jump) magnitude(offset, "offset", "rad");
  if (kind == SensorFaultKind::Drift) magnitude(rate, "rate", "rad/s");
}

Sensors::Sensors(const SensorOptions& options, const std::vector<SensorFault>& faults, const JointFlags& flexible,
                 double period)
    : options_(options),
      faults_(faults),
      flexible_(flexible),
      n_(static_cast<int>(flexible.size())),
      period_(period),
      velocity_filter_(1.0 - std::exp(-2.0 * M_PI * options.velocity_cutoff_hz * period)),
      stuck_values_(faults.size(), 0.0) {
  options_.validate();
  delayed_q_.setZero(n_, options_.delay_cycles);
  delayed_theta_.setZero(n_, options_.delay_cycles);
  for (JointFlags* f : {&reading.link_ok, &reading.motor_ok, &has_previous_q_, &has_previous_theta_}) f->setConstant(n_, false);
  for (JointCounts* c : {&reading.frozen_q, &reading.frozen_theta}) c->setZero(n_);
  for (VectorJ* v : {&reading.measured.q, &reading.measured.qd, &reading.measured.theta, &reading.measured.thetad, &previous_q_, &previous_theta_}) {
    v->setZero(n_);
  }
}

void Sensors::reset(const VectorJ& q, const VectorJ& theta) {
  reading.measured.q = q;
  reading.measured.theta = theta;
  reading.measured.qd.setZero();
  reading.measured.thetad.setZero();
  rng_.seed(options_.seed);
  normal_.reset();
  for (JointFlags* f : {&has_previous_q_, &has_previous_theta_}) f->setConstant(false);
  for (JointCounts* c : {&reading.frozen_q, &reading.frozen_theta}) c->setZero();
  std::fill(stuck_values_.begin(), stuck_values_.end(), std::numeric_limits<double>::quiet_NaN());
  previous_q_.setZero();
  previous_theta_.setZero();
  delayed_q_.colwise() = q;
  delayed_theta_.colwise() = theta;
  delay_head_ = 0;
}

double Sensors::quantize(double value) const {
  const double quantum = options_.quantization;
  return quantum > 0.0 ? quantum * std::round(value / quantum) : value;
}

std::int32_t Sensors::read(double t, const VectorJ& q, const VectorJ& theta, const Measurement& last_valid) {
  const std::int32_t faults = read_encoders(t, q, theta);
  estimate_speeds(last_valid);
  return faults;
}

// Encoder values with noise, quantization, the delay and the injected faults (which act on what
// arrives); flags which values arrived.
std::int32_t Sensors::read_encoders(double t, const VectorJ& q, const VectorJ& theta) {
  const SensorOptions& s = options_;
  for (int j = 0; j < n_; ++j) {
    double link = quantize(q[j] + s.link_noise * normal_(rng_));
    const double motor_noise = s.motor_noise * normal_(rng_);
    double motor = flexible_[j] ? quantize(theta[j] + motor_noise) : link;
    if (s.delay_cycles > 0) {  // this sample goes in, the one of delay_cycles ago comes out
      std::swap(link, delayed_q_(j, delay_head_));
      std::swap(motor, delayed_theta_(j, delay_head_));
    }
    reading.measured.q[j] = link;
    reading.measured.theta[j] = motor;
    reading.link_ok[j] = reading.motor_ok[j] = true;
  }
  if (s.delay_cycles > 0) delay_head_ = (delay_head_ + 1) % s.delay_cycles;
  std::int32_t faults = 0;
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    const SensorFault& f = faults_[i];
    if (!active(t, f.start, f.stop)) continue;
    const bool motor = f.motor_side && flexible_[f.joint];  // a rigid joint's one encoder is the link's
    double& value = motor ? reading.measured.theta[f.joint] : reading.measured.q[f.joint];
    switch (f.kind) {
      case SensorFaultKind::Nan: value = std::numeric_limits<double>::quiet_NaN(); break;
      case SensorFaultKind::Missing:
        (motor ? reading.motor_ok : reading.link_ok)[f.joint] = false;
        faults |= bit(FaultCode::SensorMissing);
        break;
      case SensorFaultKind::Stuck:
        if (std::isnan(stuck_values_[i])) stuck_values_[i] = value;
        value = stuck_values_[i];
        break;
      case SensorFaultKind::Jump: value += f.offset; break;
      case SensorFaultKind::Drift: value += f.rate * (t - f.start); break;
    }
  }
  for (int j = 0; j < n_; ++j) {
    if (!flexible_[j]) {
      reading.measured.theta[j] = reading.measured.q[j];
      reading.motor_ok[j] = reading.link_ok[j];
    }
    if (!std::isfinite(reading.measured.q[j]) || !std::isfinite(reading.measured.theta[j])) {
      faults |= bit(FaultCode::SensorNan);
      if (!std::isfinite(reading.measured.q[j])) reading.link_ok[j] = false;
      if (!std::isfinite(reading.measured.theta[j])) reading.motor_ok[j] = false;
      if (!flexible_[j]) reading.link_ok[j] = reading.motor_ok[j] = false;
    }
  }
  return faults;
}

// Low-passed differences of consecutive values that arrived; an encoder without a previous value
// (first cycle, or back after a gap) reads speed 0. A value that did not arrive holds the last one.
void Sensors::estimate_speeds(const Measurement& last_valid) {
  const double a = velocity_filter_;
  const double dt = period_;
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
    filter(reading.link_ok[j], reading.measured.q[j], reading.measured.qd[j], previous_q_[j], last_valid.q[j], last_valid.qd[j],
           has_previous_q_[j], reading.frozen_q[j]);
    filter(reading.motor_ok[j], reading.measured.theta[j], reading.measured.thetad[j], previous_theta_[j], last_valid.theta[j],
           last_valid.thetad[j], has_previous_theta_[j], reading.frozen_theta[j]);
  }
}

}  // namespace psofnn
