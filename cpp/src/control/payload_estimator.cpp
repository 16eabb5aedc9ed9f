#include "psofnn/control/payload_estimator.hpp"

#include <algorithm>
#include <cmath>

namespace psofnn {

PayloadEstimator::PayloadEstimator(const RobotModel& nominal, double rate, double mass_max)
    : dynamics_(nominal), springs_(nominal.springs()), rate_(0.0), mass_max_(mass_max) {
  require(nominal.is_flexible(), "payload_estimate", "needs a flexible joint to measure the joint torque", 0.0);
  require_positive(mass_max, "payload_max");
  set_rate(rate);
  const int n = nominal.dof();
  for (VectorJ* v : {&previous_qd_, &qdd_, &joint_torque_, &next_qdd_, &next_torque_}) v->setZero(n);
}

void PayloadEstimator::set_rate(double rate) {
  require_nonnegative(rate, "payload_rate");
  rate_ = rate;
  gain_dt_ = 0.0;
}

double PayloadEstimator::update(const Measurement& measured, double dt) {
  if (dt != gain_dt_) {  // the period is fixed in a loop: no exp() per cycle
    gain_dt_ = dt;
    gain_ = 1.0 - std::exp(-rate_ * dt);
    filter_ = 1.0 - std::exp(-2.0 * M_PI * kFilterHz * dt);
  }
  const int n = dynamics_.dof();
  for (int j = 0; j < n; ++j) {
    const double torque = springs_.stiffness[j] * (measured.theta[j] - measured.q[j]) +
                          springs_.damping[j] * (measured.thetad[j] - measured.qd[j]);
    if (!started_) {
      next_qdd_[j] = 0.0;
      next_torque_[j] = torque;
    } else {
      next_qdd_[j] = qdd_[j] + filter_ * ((measured.qd[j] - previous_qd_[j]) / dt - qdd_[j]);
      next_torque_[j] = joint_torque_[j] + filter_ * (torque - joint_torque_[j]);
    }
  }
  if (!next_torque_.allFinite() || !next_qdd_.allFinite() || !measured.q.allFinite()) return mass_;
  started_ = true;
  qdd_ = next_qdd_;
  joint_torque_ = next_torque_;
  previous_qd_ = measured.qd;
  dynamics_.split(measured.q, measured.qd, qdd_);
  double correlation = 0.0, energy = kRegressorFloor;
  for (int j = 0; j < n; ++j) {
    if (!springs_.flexible[j]) continue;
    const double y = dynamics_.regressor[j];
    correlation += y * (joint_torque_[j] - dynamics_.tau[j] - mass_ * y);
    energy += y * y;
  }
  mass_ = std::clamp(mass_ + gain_ * correlation / energy, 0.0, mass_max_);
  return mass_;
}

}  // namespace psofnn
