#include "psofnn/control/payload_estimator.hpp"

#include <algorithm>
#include <cmath>

namespace psofnn {

PayloadEstimator::PayloadEstimator(const RobotModel& nominal, double rate, double mass_max)
    : dynamics_(nominal), rate_(0.0), mass_max_(mass_max) {
  require(nominal.is_flexible(), "payload_estimate", "needs a flexible joint to measure the joint torque", 0.0);
  require_positive(mass_max, "payload_max");
  set_rate(rate);
  const int n = nominal.dof();
  stiffness_.resize(n);
  damping_.resize(n);
  for (int j = 0; j < n; ++j) {
    stiffness_[j] = nominal.links()[j].flexibility.stiffness;
    damping_[j] = nominal.links()[j].flexibility.damping;
  }
}

void PayloadEstimator::set_rate(double rate) {
  require_nonnegative(rate, "payload_rate");
  rate_ = rate;
  gain_dt_ = 0.0;
}

double PayloadEstimator::update(const Measurement& measured, const VectorJ& qdd_reference, double dt) {
  if (dt != gain_dt_) {  // the period is fixed in a loop: no exp() per cycle
    gain_dt_ = dt;
    gain_ = 1.0 - std::exp(-rate_ * dt);
  }
  dynamics_.split(measured.q, measured.qd, qdd_reference);
  double correlation = 0.0, energy = kRegressorFloor;
  for (int j = 0; j < dynamics_.dof(); ++j) {
    if (stiffness_[j] <= 0.0) continue;
    const double joint_torque = stiffness_[j] * (measured.theta[j] - measured.q[j]) +
                                damping_[j] * (measured.thetad[j] - measured.qd[j]);
    const double y = dynamics_.regressor[j];
    correlation += y * (joint_torque - dynamics_.tau[j] - mass_ * y);
    energy += y * y;
  }
  const double step = gain_ * correlation / energy;
  if (std::isfinite(step)) mass_ = std::clamp(mass_ + step, 0.0, mass_max_);
  return mass_;
}

}  // namespace psofnn
