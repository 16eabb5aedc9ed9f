#include "psofnn/control/sensors.hpp"

#include <algorithm>
#include <cmath>

#include "loop_detail.hpp"

namespace psofnn {

using control_detail::active;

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

Sensors::Sensors(const SensorOptions& options, const std::vector<SensorFault>& faults, const JointFlags& flexible)
    : options_(options), faults_(faults), flexible_(flexible), n_(static_cast<int>(flexible.size())),
      stuck_values_(faults.size(), 0.0) {
  options_.validate();
  delayed_q_.setZero(n_, options_.delay_cycles);
  delayed_theta_.setZero(n_, options_.delay_cycles);
}

void Sensors::reset(const VectorJ& q, const VectorJ& theta) {
  rng_.seed(options_.seed);
  normal_.reset();
  std::fill(stuck_values_.begin(), stuck_values_.end(), std::numeric_limits<double>::quiet_NaN());
  delayed_q_.colwise() = q;
  delayed_theta_.colwise() = theta;
  delay_head_ = 0;
}

double Sensors::quantize(double value) const {
  const double quantum = options_.quantization;
  return quantum > 0.0 ? quantum * std::round(value / quantum) : value;
}

// Encoder values with noise, quantization, the delay and the injected faults (which act on what
// arrives); flags which values arrived.
void Sensors::read(double t, const VectorJ& q, const VectorJ& theta, EncoderSample& sample) {
  const SensorOptions& s = options_;
  for (int j = 0; j < n_; ++j) {
    double link = quantize(q[j] + s.link_noise * normal_(rng_));
    const double motor_noise = s.motor_noise * normal_(rng_);
    double motor = flexible_[j] ? quantize(theta[j] + motor_noise) : link;
    if (s.delay_cycles > 0) {  // this sample goes in, the one of delay_cycles ago comes out
      std::swap(link, delayed_q_(j, delay_head_));
      std::swap(motor, delayed_theta_(j, delay_head_));
    }
    sample.q[j] = link;
    sample.theta[j] = motor;
    sample.link_arrived[j] = sample.motor_arrived[j] = true;
  }
  if (s.delay_cycles > 0) delay_head_ = (delay_head_ + 1) % s.delay_cycles;
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    const SensorFault& f = faults_[i];
    if (!active(t, f.start, f.stop)) continue;
    const bool motor = f.motor_side && flexible_[f.joint];  // a rigid joint's one encoder is the link's
    double& value = motor ? sample.theta[f.joint] : sample.q[f.joint];
    switch (f.kind) {
      case SensorFaultKind::Nan: value = std::numeric_limits<double>::quiet_NaN(); break;
      case SensorFaultKind::Missing: (motor ? sample.motor_arrived : sample.link_arrived)[f.joint] = false; break;
      case SensorFaultKind::Stuck:
        if (std::isnan(stuck_values_[i])) stuck_values_[i] = value;
        value = stuck_values_[i];
        break;
      case SensorFaultKind::Jump: value += f.offset; break;
      case SensorFaultKind::Drift: value += f.rate * (t - f.start); break;
    }
  }
}

}  // namespace psofnn
