#include "psofnn/control/collocated_pd.hpp"

namespace psofnn {

CollocatedPd::CollocatedPd(const RobotModel& nominal, bool gravity_feedforward)
    : nominal_(nominal), gravity_feedforward_(gravity_feedforward) {
  const int n = nominal.dof();
  stiffness_.resize(n);
  for (int j = 0; j < n; ++j) stiffness_[j] = nominal.links()[j].flexibility.stiffness;
  feedforward.setZero(n);
  feedback.setZero(n);
  motor_error.setZero(n);
}

void CollocatedPd::compute(const TrajectorySample& reference, const Measurement& measured, const VectorJ& kp,
                           const VectorJ& kd, const VectorJ& extra) {
  if (gravity_feedforward_) {
    feedforward = nominal_.gravity_torques(reference.q);
  } else {
    feedforward.setZero();
  }
  for (int j = 0; j < dof(); ++j) {
    double theta_ref = reference.q[j];
    if (stiffness_[j] > 0.0) theta_ref += (feedforward[j] + extra[j]) / stiffness_[j];
    motor_error[j] = theta_ref - measured.theta[j];
    feedback[j] = kp[j] * motor_error[j] + kd[j] * (reference.qd[j] - measured.thetad[j]);
  }
}

}  // namespace psofnn
