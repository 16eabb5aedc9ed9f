#include "psofnn/control/computed_torque.hpp"

#include "controller_detail.hpp"
#include "psofnn/control/controller_spec.hpp"

namespace psofnn {

using controller_detail::require_gains;
using controller_detail::saturate;

namespace {

// kp, kd, then motor_kp and motor_kd when the nominal model is flexible.
using Field = GainController<ComputedTorqueOptions>::Field;
const Field kGains[] = {
    {"kp", &ComputedTorqueOptions::kp, ParameterKind::Gain, &ComputedTorqueOptions::kp},
    {"kd", &ComputedTorqueOptions::kd, ParameterKind::Gain, &ComputedTorqueOptions::kd},
    {"motor_kp", &ComputedTorqueOptions::motor_kp, ParameterKind::Gain, &ComputedTorqueOptions::motor_kp},
    {"motor_kd", &ComputedTorqueOptions::motor_kd, ParameterKind::Gain, &ComputedTorqueOptions::motor_kd}};

// A rigid model has no motor side: its gains are dropped.
ComputedTorqueOptions validated(const ComputedTorqueOptions& options, const RobotModel& nominal) {
  ComputedTorqueOptions o = options;
  o.validate(nominal);
  if (!nominal.is_flexible()) {
    o.motor_kp.resize(0);
    o.motor_kd.resize(0);
  }
  return o;
}

}  // namespace

void ComputedTorqueOptions::validate(const RobotModel& nominal, const std::string& where) const {
  const int dof = nominal.dof();
  require_gains(kp, dof, where + ".kp");
  require_gains(kd, dof, where + ".kd");
  if (nominal.is_flexible()) {
    require_gains(motor_kp, dof, where + ".motor_kp");
    require_gains(motor_kd, dof, where + ".motor_kd");
  }
}

const std::vector<OptionField<ComputedTorqueOptions>>& ComputedTorqueOptions::fields() {
  using O = ComputedTorqueOptions;
  static const std::vector<OptionField<O>> table = {
      {"kp", [](O& o) -> VectorJ& { return o.kp; }, Absent::Required, "outer-loop stiffness [1/s^2]"},
      {"kd", [](O& o) -> VectorJ& { return o.kd; }, Absent::Required, "outer-loop damping [1/s]"},
      {"motor_kp", [](O& o) -> VectorJ& { return o.motor_kp; }, Absent::Empty,
       "motor-side PD of flexible joints [N m/rad]"},
      {"motor_kd", [](O& o) -> VectorJ& { return o.motor_kd; }, Absent::Empty,
       "motor-side PD of flexible joints [N m s/rad]"}};
  return table;
}

ComputedTorque::ComputedTorque(const RobotModel& nominal, const ComputedTorqueOptions& options)
    : GainController(nominal.dof(), validated(options, nominal), {kGains, kGains + (nominal.is_flexible() ? 4 : 2)}),
      nominal_(nominal) {
  stiffness_.resize(n_);
  rotor_.resize(n_);
  for (int j = 0; j < n_; ++j) {
    stiffness_[j] = nominal.links()[j].flexibility.stiffness;
    rotor_[j] = nominal.links()[j].flexibility.rotor_inertia;
  }
  tau_max_ = nominal.tau_max();
  qdd_.setZero(n_);
  tau_.setZero(n_);
}

const VectorJ& ComputedTorque::compute(const TrajectorySample& reference, const Measurement& measured, double) {
  qdd_ = reference.qdd + options_.kd.cwiseProduct(reference.qd - measured.qd) +
         options_.kp.cwiseProduct(reference.q - measured.q);
  tau_ = nominal_.inverse_dynamics(measured.q, measured.qd, qdd_);
  for (int j = 0; j < n_; ++j) {
    if (stiffness_[j] <= 0.0) continue;
    const double theta_ref = reference.q[j] + tau_[j] / stiffness_[j];
    tau_[j] += rotor_[j] * reference.qdd[j] + options_.motor_kp[j] * (theta_ref - measured.theta[j]) +
               options_.motor_kd[j] * (reference.qd[j] - measured.thetad[j]);
  }
  tau_ = saturate(tau_, tau_max_);
  return tau_;
}

ControllerSpec ComputedTorque::spec() const { return options_; }

std::unique_ptr<Controller> make_controller(const ComputedTorqueOptions& options, const RobotModel& nominal) {
  return std::make_unique<ComputedTorque>(nominal, options);
}

}  // namespace psofnn
