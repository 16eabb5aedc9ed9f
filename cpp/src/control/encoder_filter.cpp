#include "psofnn/control/encoder_filter.hpp"

#include <cmath>

#include "loop_detail.hpp"

namespace psofnn {

using control_detail::bit;

EncoderSample::EncoderSample(int n)
    : q(VectorJ::Zero(n)), theta(VectorJ::Zero(n)), link_arrived(JointFlags::Constant(n, true)),
      motor_arrived(JointFlags::Constant(n, true)) {}

EncoderFilter::EncoderFilter(const JointFlags& flexible, double velocity_cutoff_hz, double period)
    : flexible_(flexible),
      n_(static_cast<int>(flexible.size())),
      period_(period),
      velocity_filter_(1.0 - std::exp(-2.0 * M_PI * velocity_cutoff_hz * period)) {
  require_positive(velocity_cutoff_hz, "velocity_cutoff_hz");
  require_positive(period, "period");
  for (JointFlags* f : {&reading.link_ok, &reading.motor_ok, &has_previous_q_, &has_previous_theta_}) f->setConstant(n_, false);
  for (JointCounts* c : {&reading.frozen_q, &reading.frozen_theta}) c->setZero(n_);
  for (VectorJ* v : {&reading.measured.q, &reading.measured.qd, &reading.measured.theta, &reading.measured.thetad,
                     &previous_q_, &previous_theta_}) {
    v->setZero(n_);
  }
}

void EncoderFilter::reset(const VectorJ& q, const VectorJ& theta) {
  reading.measured.q = q;
  reading.measured.theta = theta;
  reading.measured.qd.setZero();
  reading.measured.thetad.setZero();
  for (JointFlags* f : {&has_previous_q_, &has_previous_theta_}) f->setConstant(false);
  for (JointCounts* c : {&reading.frozen_q, &reading.frozen_theta}) c->setZero();
  previous_q_.setZero();
  previous_theta_.setZero();
}

std::int32_t EncoderFilter::read(const EncoderSample& sample, const Measurement& last_valid) {
  std::int32_t faults = 0;
  for (int j = 0; j < n_; ++j) {
    const bool flexible = flexible_[j];
    double& q = reading.measured.q[j];
    double& theta = reading.measured.theta[j];
    q = sample.q[j];
    theta = flexible ? sample.theta[j] : q;
    reading.link_ok[j] = sample.link_arrived[j];
    reading.motor_ok[j] = flexible ? sample.motor_arrived[j] : reading.link_ok[j];
    if (!reading.link_ok[j] || !reading.motor_ok[j]) faults |= bit(FaultCode::SensorMissing);
    if (!std::isfinite(q) || !std::isfinite(theta)) {
      faults |= bit(FaultCode::SensorNan);
      if (!std::isfinite(q)) reading.link_ok[j] = false;
      if (!std::isfinite(theta)) reading.motor_ok[j] = false;
      if (!flexible) reading.link_ok[j] = reading.motor_ok[j] = false;
    }
  }
  estimate_speeds(last_valid);
  return faults;
}

// Low-passed differences of consecutive usable values; an encoder without a previous value (first
// cycle, or back after a gap) reads speed 0. A value that is not usable holds the last one.
void EncoderFilter::estimate_speeds(const Measurement& last_valid) {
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
    filter(reading.link_ok[j], reading.measured.q[j], reading.measured.qd[j], previous_q_[j], last_valid.q[j],
           last_valid.qd[j], has_previous_q_[j], reading.frozen_q[j]);
    filter(reading.motor_ok[j], reading.measured.theta[j], reading.measured.thetad[j], previous_theta_[j],
           last_valid.theta[j], last_valid.thetad[j], has_previous_theta_[j], reading.frozen_theta[j]);
  }
}

}  // namespace psofnn
