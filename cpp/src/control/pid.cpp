#include "psofnn/control/pid.hpp"

#include <cmath>

#include "controller_detail.hpp"
#include "psofnn/control/controller_spec.hpp"

namespace psofnn {

using controller_detail::integral_term;
using controller_detail::require_gains;
using controller_detail::saturate;

namespace {

// kp, ki, kd, then link_kp and link_kd (searched around the motor-side gains) when configured.
struct Gains {
  const char* name;
  VectorJ PidOptions::*gains;
  ParameterKind kind;
  VectorJ PidOptions::*scale;  // sizes the search box
};
const Gains kGains[] = {{"kp", &PidOptions::kp, ParameterKind::Gain, &PidOptions::kp},
                        {"ki", &PidOptions::ki, ParameterKind::IntegralGain, &PidOptions::ki},
                        {"kd", &PidOptions::kd, ParameterKind::Gain, &PidOptions::kd},
                        {"link_kp", &PidOptions::link_kp, ParameterKind::Gain, &PidOptions::kp},
                        {"link_kd", &PidOptions::link_kd, ParameterKind::Gain, &PidOptions::kd}};

PidOptions validated(const PidOptions& options, const RobotModel& nominal) {
  options.validate(nominal);
  return options;
}

}  // namespace

void PidOptions::validate(const RobotModel& nominal, const std::string& where) const {
  const int dof = nominal.dof();
  require_gains(kp, dof, where + ".kp");
  require_gains(ki, dof, where + ".ki");
  require_gains(kd, dof, where + ".kd");
  require(link_kp.size() == link_kd.size(), where + ".link_kd", "must be given together with link_kp",
          static_cast<double>(link_kd.size()));
  if (link_feedback()) {
    require_gains(link_kp, dof, where + ".link_kp");
    require_gains(link_kd, dof, where + ".link_kd");
  }
  require(std::isfinite(derivative_cutoff_hz) && derivative_cutoff_hz > 0.0, where + ".derivative_cutoff_hz",
          "must be finite and > 0", derivative_cutoff_hz);
  collocated.validate(nominal, where);
  require(gravity_feedforward || !collocated.flatness_feedforward, where + ".flatness_feedforward",
          "needs gravity_feedforward", 1.0);
}

const std::vector<OptionField<PidOptions>>& PidOptions::fields() {
  using O = PidOptions;
  static const std::vector<OptionField<O>> table = [] {
    std::vector<OptionField<O>> t = {
      {"kp", [](O& o) -> VectorJ& { return o.kp; }, Absent::Required, "motor-side proportional gain [N m/rad]"},
      {"ki", [](O& o) -> VectorJ& { return o.ki; }, Absent::Zeros,
       "integral gain on the link-side error [N m/(rad s)]"},
      {"kd", [](O& o) -> VectorJ& { return o.kd; }, Absent::Required, "motor-side derivative gain [N m s/rad]"},
      {"link_kp", [](O& o) -> VectorJ& { return o.link_kp; }, Absent::Empty,
       "link-side proportional gain [N m/rad]; None: no link-side PD"},
      {"link_kd", [](O& o) -> VectorJ& { return o.link_kd; }, Absent::Empty,
       "link-side derivative gain [N m s/rad]; given with link_kp"},
      {"derivative_cutoff_hz", [](O& o) -> double& { return o.derivative_cutoff_hz; }, Absent::Default,
       "filter on the error derivative [Hz]"},
      {"gravity_feedforward", [](O& o) -> bool& { return o.gravity_feedforward; }, Absent::Default,
       "add g_nom(q_ref) and its spring deflection"}};
    CollocatedOptions::append_fields(t);
    return t;
  }();
  return table;
}

Pid::Pid(const RobotModel& nominal, const PidOptions& options)
    : n_(nominal.dof()),
      options_(validated(options, nominal)),
      pd_(nominal, options.gravity_feedforward, options.collocated) {
  parameters_.resize(gains() + pd_.parameter_count());
  for (int i = 0; i * n_ < gains(); ++i) parameters_.segment(i * n_, n_) = options_.*kGains[i].gains;
  pd_.get_parameters(parameters_.tail(pd_.parameter_count()));
  tau_max_ = nominal.tau_max();
  zero_.setZero(n_);
  integral_.setZero(n_);
  derivative_.setZero(n_);
  previous_error_.setZero(n_);
  tau_.setZero(n_);
}

void Pid::set_parameters(const Eigen::Ref<const Eigen::VectorXd>& p) {
  check_parameters(p, parameters_.size());
  parameters_ = p;
  for (int i = 0; i * n_ < gains(); ++i) options_.*kGains[i].gains = p.segment(i * n_, n_);
  pd_.set_parameters(p.tail(pd_.parameter_count()));
  options_.collocated = pd_.options();
}

std::vector<ParameterBlock> Pid::parameter_blocks() const {
  std::vector<ParameterBlock> blocks;
  for (int i = 0; i * n_ < gains(); ++i) {
    blocks.push_back({kGains[i].name, kGains[i].kind, n_, 0, options_.*kGains[i].scale});
  }
  for (ParameterBlock& b : pd_.parameter_blocks()) blocks.push_back(std::move(b));
  return blocks;
}

void Pid::reset() {
  pd_.reset();
  integral_.setZero();
  derivative_.setZero();
  previous_error_.setZero();
  tau_.setZero();
  first_ = true;
}

const VectorJ& Pid::compute(const TrajectorySample& reference, const Measurement& measured, double dt) {
  pd_.compute(reference, measured, options_.kp, zero_, zero_, dt);
  // The derivative of the motor-side error, filtered: y += a (raw - y), a = 1 - exp(-2 pi fc dt).
  if (dt != filter_dt_) {  // the period is fixed in a loop: no exp() per cycle
    filter_dt_ = dt;
    filter_a_ = 1.0 - std::exp(-2.0 * M_PI * options_.derivative_cutoff_hz * dt);
  }
  const double a = filter_a_;
  if (first_) previous_error_ = pd_.motor_error;
  first_ = false;
  derivative_ += a * ((pd_.motor_error - previous_error_) / dt - derivative_);
  previous_error_ = pd_.motor_error;
  for (int j = 0; j < n_; ++j) {
    const double link_error = reference.q[j] - measured.q[j];
    double fixed = pd_.feedforward[j] + pd_.feedback[j] + options_.kd[j] * derivative_[j];
    if (options_.link_feedback()) {
      fixed += options_.link_kp[j] * link_error + options_.link_kd[j] * (reference.qd[j] - measured.qd[j]);
    }
    fixed += pd_.torque_feedback(j, fixed - pd_.feedforward[j]);
    tau_[j] = fixed + integral_term(fixed, options_.ki[j], tau_max_[j], link_error, dt, integral_[j]);
  }
  tau_ = saturate(tau_, tau_max_);
  return tau_;
}

ControllerSpec Pid::spec() const { return options_; }

std::unique_ptr<Controller> make_controller(const PidOptions& options, const RobotModel& nominal) {
  return std::make_unique<Pid>(nominal, options);
}

}  // namespace psofnn
