#include "psofnn/control/flatness_feedforward.hpp"

namespace psofnn {

FlatnessFeedforward::FlatnessFeedforward(const RobotModel& nominal)
    : dynamics_(nominal), springs_(nominal.springs()) {
  const int n = nominal.dof();
  for (VectorJ* v : {&link_torque, &deflection, &deflection_rate, &motor_torque, &q_, &qd_, &qdd_, &before_, &after_}) {
    v->setZero(n);
  }
}

void FlatnessFeedforward::compute(const TrajectorySample& r, double mass) {
  // The link torque at time offset s along the reference's Taylor polynomial.
  const auto torque_at = [&](double s, VectorJ& out) {
    q_ = r.q + s * (r.qd + s / 2.0 * (r.qdd + s / 3.0 * (r.jerk + s / 4.0 * r.snap)));
    qd_ = r.qd + s * (r.qdd + s / 2.0 * (r.jerk + s / 3.0 * r.snap));
    qdd_ = r.qdd + s * (r.jerk + s / 2.0 * r.snap);
    out = dynamics_.inverse_dynamics(q_, qd_, qdd_, mass);
  };
  torque_at(-kStep, before_);
  torque_at(kStep, after_);
  link_torque = dynamics_.inverse_dynamics(r.q, r.qd, r.qdd, mass);
  for (int j = 0; j < dof(); ++j) {
    const double rate = (after_[j] - before_[j]) / (2.0 * kStep);
    const double curvature = (after_[j] - 2.0 * link_torque[j] + before_[j]) / (kStep * kStep);
    const double k = springs_.stiffness[j], b = springs_.rotor_inertia[j];
    if (!springs_.flexible[j]) {
      deflection[j] = deflection_rate[j] = 0.0;
      motor_torque[j] = link_torque[j] + b * r.qdd[j];
      continue;
    }
    const double d = springs_.damping[j];
    deflection[j] = (link_torque[j] - d * rate / k) / k;
    deflection_rate[j] = (rate - d * curvature / k) / k;
    motor_torque[j] = b * (r.qdd[j] + curvature / k) + k * deflection[j] + d * deflection_rate[j];
  }
}

}  // namespace psofnn
