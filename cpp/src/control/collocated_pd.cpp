#include "psofnn/control/collocated_pd.hpp"

#include <cmath>

#include "controller_detail.hpp"

namespace psofnn {

namespace {

// A torque gain's search box is [0, gain_range x scale]: torque_kp around 1 (the rotor's inertia
// seen through the spring shrinks by 1 + torque_kp), torque_kd around the rotor-spring period
// sqrt(B / K) [-, s].
constexpr double kTorqueGainScale = 0.25;

}  // namespace

void CollocatedOptions::validate(const RobotModel& nominal, const std::string& where) const {
  const int dof = nominal.dof();
  require(torque_kp.size() == torque_kd.size(), where + ".torque_kd", "must be given together with torque_kp",
          static_cast<double>(torque_kd.size()));
  if (torque_feedback()) {
    controller_detail::require_gains(torque_kp, dof, where + ".torque_kp");
    controller_detail::require_gains(torque_kd, dof, where + ".torque_kd");
    for (int j = 0; j < dof; ++j) {
      if (nominal.links()[j].flexibility.is_flexible()) continue;
      const std::string at = "[" + std::to_string(j) + "]";
      require(torque_kp[j] == 0.0, where + ".torque_kp" + at, "must be 0 on a rigid joint (no spring to measure)",
              torque_kp[j]);
      require(torque_kd[j] == 0.0, where + ".torque_kd" + at, "must be 0 on a rigid joint (no spring to measure)",
              torque_kd[j]);
    }
  }
  require_nonnegative(payload_rate, where + ".payload_rate");
  require(std::isfinite(payload_max) && payload_max > 0.0, where + ".payload_max", "must be finite and > 0 [kg]",
          payload_max);
  if (payload_estimate) {
    require(nominal.is_flexible(), where + ".payload_estimate",
            "needs a flexible joint (the joint torque is measured through its spring)", 1.0);
  }
}

CollocatedPd::CollocatedPd(const RobotModel& nominal, bool gravity_feedforward, const CollocatedOptions& options)
    : gravity_feedforward_(gravity_feedforward), options_(options), dynamics_(nominal), springs_(nominal.springs()) {
  const int n = nominal.dof();
  if (options.flatness_feedforward) flatness_.emplace(nominal);
  if (options.payload_estimate) estimator_.emplace(nominal, options.payload_rate, options.payload_max);
  feedforward.setZero(n);
  feedback.setZero(n);
  motor_error.setZero(n);
  torque_error_.setZero(n);
  torque_rate_error_.setZero(n);
}

void CollocatedPd::reset() {
  if (estimator_) estimator_->reset();
}

void CollocatedPd::compute(const TrajectorySample& reference, const Measurement& measured, const VectorJ& kp,
                           const VectorJ& kd, const VectorJ& extra, double dt) {
  const double mass = estimator_ ? estimator_->update(measured, dt) : 0.0;
  if (flatness_) {
    flatness_->compute(reference, mass);
    feedforward = flatness_->motor_torque;
  } else if (gravity_feedforward_) {
    feedforward = dynamics_.gravity_torques(reference.q, mass);
  } else {
    feedforward.setZero();
  }
  for (int j = 0; j < dof(); ++j) {
    const double k = springs_.stiffness[j];
    double theta_ref = reference.q[j], thetad_ref = reference.qd[j], deflection = 0.0, deflection_rate = 0.0;
    if (springs_.flexible[j]) {
      deflection = flatness_ ? flatness_->deflection[j] + extra[j] / k : (feedforward[j] + extra[j]) / k;
      theta_ref += deflection;
      if (flatness_) {
        deflection_rate = flatness_->deflection_rate[j];
        thetad_ref += deflection_rate;
      }
    }
    motor_error[j] = theta_ref - measured.theta[j];
    feedback[j] = kp[j] * motor_error[j] + kd[j] * (thetad_ref - measured.thetad[j]);
    if (options_.torque_feedback()) {
      const double rate_error = deflection_rate - (measured.thetad[j] - measured.qd[j]);
      torque_error_[j] = k * (deflection - (measured.theta[j] - measured.q[j])) + springs_.damping[j] * rate_error;
      torque_rate_error_[j] = k * rate_error;
    }
  }
}

double CollocatedPd::torque_feedback(int j, double feedback_torque) const {
  if (!options_.torque_feedback() || !springs_.flexible[j]) return 0.0;
  return options_.torque_kp[j] * (feedback_torque + torque_error_[j]) + options_.torque_kd[j] * torque_rate_error_[j];
}

std::vector<ParameterBlock> CollocatedPd::parameter_blocks() const {
  std::vector<ParameterBlock> blocks;
  const int n = dof();
  if (options_.torque_feedback()) {
    // A rigid joint has no spring: its box is [0, 0].
    VectorJ flexible(n), period(n);
    for (int j = 0; j < n; ++j) {
      flexible[j] = springs_.flexible[j] ? 1.0 : 0.0;
      period[j] = springs_.flexible[j] ? std::sqrt(springs_.rotor_inertia[j] / springs_.stiffness[j]) : 0.0;
    }
    blocks.push_back({"torque_kp", ParameterKind::Gain, n, 0, kTorqueGainScale * flexible});
    blocks.push_back({"torque_kd", ParameterKind::Gain, n, 0, kTorqueGainScale * period});
  }
  if (estimator_) blocks.push_back({"payload_rate", ParameterKind::Gain, 0, 0, Eigen::VectorXd::Constant(1, options_.payload_rate)});
  return blocks;
}

int CollocatedPd::parameter_count() const {
  return (options_.torque_feedback() ? 2 * dof() : 0) + (estimator_ ? 1 : 0);
}

void CollocatedPd::get_parameters(Eigen::Ref<Eigen::VectorXd> out) const {
  const int n = dof();
  if (options_.torque_feedback()) {
    out.head(n) = options_.torque_kp;
    out.segment(n, n) = options_.torque_kd;
  }
  if (estimator_) out[out.size() - 1] = options_.payload_rate;
}

void CollocatedPd::set_parameters(const Eigen::Ref<const Eigen::VectorXd>& p) {
  const int n = dof();
  if (options_.torque_feedback()) {
    options_.torque_kp = p.head(n);
    options_.torque_kd = p.segment(n, n);
  }
  if (estimator_) {
    options_.payload_rate = p[p.size() - 1];
    estimator_->set_rate(options_.payload_rate);
  }
}

}  // namespace psofnn
