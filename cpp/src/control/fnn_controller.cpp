#include "psofnn/control/fnn_controller.hpp"

#include <cmath>
#include <limits>

#include "controller_detail.hpp"
#include "psofnn/control/controller_spec.hpp"

namespace psofnn {

using controller_detail::integral_term;
using controller_detail::require_gains;
using controller_detail::saturate;

void FnnControllerOptions::validate(int dof, const std::string& where) const {
  require_gains(kp, dof, where + ".kp");
  require_gains(kd, dof, where + ".kd");
  if (integral()) require_gains(ki, dof, where + ".ki");
  require(std::isfinite(learning_rate) && learning_rate >= 0.0, where + ".learning_rate",
          "must be finite and >= 0", learning_rate);
  learning.validate(where + ".learning");
  require(std::isfinite(projection_weight_range) && projection_weight_range > 0.0,
          where + ".learning.weight_range", "must be finite and > 0", projection_weight_range);
}

const std::vector<OptionField<FnnControllerOptions>>& FnnControllerOptions::fields() {
  using O = FnnControllerOptions;
  static const std::vector<OptionField<O>> table = [] {
    std::vector<OptionField<O>> t = {
      {"kp", [](O& o) -> VectorJ& { return o.kp; }, Absent::Required, "motor-side PD [N m/rad]"},
      {"kd", [](O& o) -> VectorJ& { return o.kd; }, Absent::Required, "motor-side PD [N m s/rad]"},
      {"ki", [](O& o) -> VectorJ& { return o.ki; }, Absent::Empty,
       "link-side integral gains [N m/(rad s)]; None: no integral action"},
      {"learning_rate", [](O& o) -> double& { return o.learning_rate; }, Absent::Default,
       "feedback-error learning rate (0: none) [-]"},
      {"gravity_feedforward", [](O& o) -> bool& { return o.gravity_feedforward; }, Absent::Default,
       "add g_nom(q_ref) and its spring deflection"},
      {"learning.leakage", [](O& o) -> double& { return o.learning.leakage; }, Absent::Default,
       "pull towards the configured parameters [-]"},
      {"learning.normalized", [](O& o) -> bool& { return o.learning.normalized; }, Absent::Default,
       "normalized rate"},
      {"learning.dead_zone", [](O& o) -> double& { return o.learning.dead_zone; }, Absent::Default,
       "output errors below this do not train [N m]"},
      {"learning.memberships", [](O& o) -> bool& { return o.learning.memberships; }, Absent::Default,
       "steps move centres and widths too"},
      {"learning.projection", [](O& o) -> bool& { return o.projection; }, Absent::Default,
       "project the learned network onto its box"},
      {"learning.weight_range", [](O& o) -> double& { return o.projection_weight_range; }, Absent::Default,
       "a learned weight stays within this x tau_max of its configured value [-]"}};
    CollocatedOptions::append_fields(t);
    return t;
  }();
  return table;
}

void FnnControllerSpec::validate(const RobotModel& nominal, const std::string& where) const {
  const int n = nominal.dof();
  options.validate(n, where);
  options.collocated.validate(nominal, where);
  require(options.gravity_feedforward || !options.collocated.flatness_feedforward, where + ".flatness_feedforward",
          "needs gravity_feedforward", 1.0);
  require(network.inputs() == 2 * n, where + ".network.inputs", "must be 2 x dof = " + std::to_string(2 * n),
          network.inputs());
  require(network.outputs() == n, where + ".network.outputs", "must be dof = " + std::to_string(n),
          network.outputs());
}

namespace {

// The model, once the spec is valid for it: the members built from the spec come after the check.
const RobotModel& validated(const FnnControllerSpec& spec, const RobotModel& nominal) {
  spec.validate(nominal);
  return nominal;
}

}  // namespace

FnnController::FnnController(const RobotModel& nominal, const FuzzyNeuralNetwork& network,
                             const FnnControllerOptions& options)
    : n_(nominal.dof()),
      options_(options),
      network_(network),
      pd_(validated(FnnControllerSpec{options, network}, nominal), options.gravity_feedforward, options.collocated) {
  parameters_.resize(head() + network.parameter_count());
  parameters_.head(2 * n_) << options_.kp, options_.kd;
  if (options_.integral()) parameters_.segment(2 * n_, n_) = options_.ki;
  pd_.get_parameters(parameters_.segment(gains(), pd_.parameter_count()));
  parameters_[head() - 1] = options_.learning_rate;
  parameters_.tail(network.parameter_count()) = network.parameters();
  integral_.setZero(n_);
  x_.setZero(2 * n_);
  output_error_.setZero(n_);
  tau_max_ = nominal.tau_max();
  fnn_torque_.setZero(n_);
  tau_.setZero(n_);
  network_.set_learning_rule(options_.learning);
  box_lower_.resize(network.parameter_count());
  box_upper_.resize(network.parameter_count());
  set_projection();
}

double FnnController::weight_scale(int k) const {
  return std::isfinite(tau_max_[k]) ? tau_max_[k] : kUnlimitedWeightScale;
}

// The learning box around the configured network, or none; allocation-free.
void FnnController::set_projection() {
  if (!options_.projection) {
    box_lower_.setConstant(-std::numeric_limits<double>::infinity());
    box_upper_.setConstant(std::numeric_limits<double>::infinity());
    network_.set_learning_bounds(box_lower_, box_upper_);
    return;
  }
  const auto p = parameters_.tail(network_.parameter_count());
  const int nm = network_.inputs() * network_.rules();
  const auto centres = p.head(nm), widths = p.segment(nm, nm);
  box_lower_.head(nm) = centres - kMembershipReach * widths;
  box_upper_.head(nm) = centres + kMembershipReach * widths;
  box_lower_.segment(nm, nm) = (widths / (kMembershipReach * kMembershipReach)).cwiseMax(network_.width_floor());
  box_upper_.segment(nm, nm) = (kMembershipReach * kMembershipReach) * widths;
  for (int r = 0; r < network_.rules(); ++r) {
    for (int k = 0; k < n_; ++k) {
      const int i = 2 * nm + r * n_ + k;
      const double half = options_.projection_weight_range * weight_scale(k);
      box_lower_[i] = p[i] - half;
      box_upper_[i] = p[i] + half;
    }
  }
  network_.set_learning_bounds(box_lower_, box_upper_);
}

void FnnController::reset() {
  pd_.reset();
  network_.set_parameters(parameters_.tail(network_.parameter_count()));
  fnn_torque_.setZero();
  tau_.setZero();
  integral_.setZero();
}

const VectorJ& FnnController::compute(const TrajectorySample& reference, const Measurement& measured, double dt) {
  x_.head(n_) = reference.q - measured.q;
  x_.tail(n_) = reference.qd - measured.qd;
  fnn_torque_ = network_.forward(x_);
  pd_.compute(reference, measured, options_.kp, options_.kd, fnn_torque_, dt);
  tau_ = pd_.feedforward + fnn_torque_ + pd_.feedback;
  if (pd_.options().torque_feedback()) {
    for (int j = 0; j < n_; ++j) tau_[j] += pd_.torque_feedback(j, pd_.feedback[j]);
  }
  if (options_.integral()) {
    for (int j = 0; j < n_; ++j) {
      tau_[j] += integral_term(tau_[j], options_.ki[j], tau_max_[j], x_[j], dt, integral_[j]);
    }
  }
  tau_ = saturate(tau_, tau_max_);
  // A non-finite command is the loop's fault to handle; learning from it would only spread it.
  if (options_.learning_rate > 0.0 && pd_.feedback.allFinite()) {
    output_error_ = -pd_.feedback;
    network_.train_with_output_error(x_, output_error_, options_.learning_rate);
  }
  return tau_;
}

void FnnController::set_parameters(const Eigen::Ref<const Eigen::VectorXd>& p) {
  check_parameters(p, head());
  // The network validates its own block (widths > 0) before anything changes.
  network_.set_parameters(p.tail(network_.parameter_count()));
  parameters_ = p;
  options_.kp = p.segment(0, n_);
  options_.kd = p.segment(n_, n_);
  if (options_.integral()) options_.ki = p.segment(2 * n_, n_);
  pd_.set_parameters(p.segment(gains(), pd_.parameter_count()));
  options_.collocated = pd_.options();
  options_.learning_rate = p[head() - 1];
  set_projection();
}

std::vector<ParameterBlock> FnnController::parameter_blocks() const {
  const int rules = network_.rules(), inputs = network_.inputs(), nm = rules * inputs;
  const auto network = parameters_.tail(network_.parameter_count());
  std::vector<ParameterBlock> blocks = {{"kp", ParameterKind::Gain, n_, 0, options_.kp},
                                        {"kd", ParameterKind::Gain, n_, 0, options_.kd}};
  if (options_.integral()) blocks.push_back({"ki", ParameterKind::IntegralGain, n_, 0, options_.ki});
  for (ParameterBlock& b : pd_.parameter_blocks()) blocks.push_back(std::move(b));
  Eigen::VectorXd weight_scales(rules * n_);
  for (int r = 0; r < rules; ++r) {
    for (int k = 0; k < n_; ++k) weight_scales[r * n_ + k] = weight_scale(k);
  }
  blocks.insert(blocks.end(),
                {{"learning_rate", ParameterKind::LearningRate, 0, 0, {}},
                 {"network.centre", ParameterKind::Centre, rules, inputs, network.segment(nm, nm)},
                 {"network.width", ParameterKind::Width, rules, inputs,
                  Eigen::VectorXd::Constant(nm, network_.width_floor())},
                 {"network.weight", ParameterKind::Weight, rules, network_.outputs(), weight_scales}});
  return blocks;
}

ControllerSpec FnnController::spec() const {
  // The configured network (before online learning).
  FuzzyNeuralNetwork configured = network_;
  configured.set_parameters(parameters_.tail(configured.parameter_count()));
  return FnnControllerSpec{options_, configured};
}

std::unique_ptr<Controller> make_controller(const FnnControllerSpec& spec, const RobotModel& nominal) {
  return std::make_unique<FnnController>(nominal, spec.network, spec.options);
}

void FnnNetworkOptions::validate(const std::string& where) const {
  require(rules >= 1 && rules <= 10000, where + ".rules", "must be in [1, 10000]", rules);
  require(std::isfinite(error_range) && error_range > 0.0, where + ".error_range", "must be finite and > 0",
          error_range);
  require(std::isfinite(rate_range) && rate_range > 0.0, where + ".rate_range", "must be finite and > 0", rate_range);
}

FuzzyNeuralNetwork make_controller_network(int dof, const FnnNetworkOptions& options) {
  options.validate();
  FuzzyNeuralNetwork network(2 * dof, options.rules, dof, options.seed);
  Eigen::VectorXd upper(2 * dof);
  upper << Eigen::VectorXd::Constant(dof, options.error_range), Eigen::VectorXd::Constant(dof, options.rate_range);
  network.initialize_from_ranges(-upper, upper);
  return network;
}

}  // namespace psofnn
