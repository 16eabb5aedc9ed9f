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
  require(std::isfinite(rate_cutoff_hz) && rate_cutoff_hz >= 0.0 && rate_cutoff_hz <= kMaxRateCutoff,
          where + ".rate_cutoff_hz", "must be in [0, 1e6] Hz", rate_cutoff_hz);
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
       "a learned weight stays within this x tau_max of its configured value [-]"},
      {"rate_cutoff_hz", [](O& o) -> double& { return o.rate_cutoff_hz; }, Absent::Default,
       "first-order low-pass on the network's rate inputs (0: none) [Hz]"}};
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
  const int count = static_cast<int>(networks.size());
  require(count == 1 || count == n, where + ".network",
          "must be one network or one per joint (" + std::to_string(n) + "), got this many", count);
  const int inputs = count == 1 ? 2 * n : 2, outputs = count == 1 ? n : 1;
  for (int k = 0; k < count; ++k) {
    const std::string name = where + (count == 1 ? std::string(".network") : ".network[" + std::to_string(k) + "]");
    require(networks[k].inputs() == inputs, name + ".inputs", "must be " + std::to_string(inputs),
            networks[k].inputs());
    require(networks[k].outputs() == outputs, name + ".outputs", "must be " + std::to_string(outputs),
            networks[k].outputs());
  }
}

namespace {

// The model, once the spec is valid for it: the members built from the spec come after the check.
const RobotModel& validated(const FnnControllerSpec& spec, const RobotModel& nominal) {
  spec.validate(nominal);
  return nominal;
}

}  // namespace

FnnController::FnnController(const RobotModel& nominal, std::vector<FuzzyNeuralNetwork> networks,
                             const FnnControllerOptions& options)
    : n_(nominal.dof()),
      options_(options),
      networks_(std::move(networks)),
      pd_(validated(FnnControllerSpec{options, networks_}, nominal), options.gravity_feedforward, options.collocated) {
  int centres = 0, weights = 0;
  for (const FuzzyNeuralNetwork& net : networks_) {
    offsets_.push_back({centres, 0, weights});
    centres += net.inputs() * net.rules();
    weights += net.rules() * net.outputs();
  }
  for (Offsets& o : offsets_) {
    o.width = centres + o.centre;
    o.weight += 2 * centres;
  }
  network_size_ = 2 * centres + weights;
  parameters_.resize(head() + network_size_);
  parameters_.head(2 * n_) << options_.kp, options_.kd;
  if (options_.integral()) parameters_.segment(2 * n_, n_) = options_.ki;
  pd_.get_parameters(parameters_.segment(gains(), pd_.parameter_count()));
  parameters_[head() - 1] = options_.learning_rate;
  for (const FuzzyNeuralNetwork& net : networks_) {
    inputs_.push_back(Eigen::VectorXd::Zero(net.inputs()));
    errors_.push_back(Eigen::VectorXd::Zero(net.outputs()));
    own_.push_back(net.parameters());
    box_lower_.push_back(Eigen::VectorXd(net.parameter_count()));
    box_upper_.push_back(Eigen::VectorXd(net.parameter_count()));
  }
  for (int k = 0; k < static_cast<int>(networks_.size()); ++k) {
    scatter(k, networks_[k].parameters(), parameters_.tail(network_size_));
    networks_[k].set_learning_rule(options_.learning);
  }
  integral_.setZero(n_);
  rate_.setZero(n_);
  x_.setZero(2 * n_);
  tau_max_ = nominal.tau_max();
  fnn_torque_.setZero(n_);
  tau_.setZero(n_);
  set_projection();
}

void FnnController::gather(int k, const Eigen::Ref<const Eigen::VectorXd>& p, Eigen::Ref<Eigen::VectorXd> own) const {
  const int nm = networks_[k].inputs() * networks_[k].rules(), mk = networks_[k].rules() * networks_[k].outputs();
  own.head(nm) = p.segment(offsets_[k].centre, nm);
  own.segment(nm, nm) = p.segment(offsets_[k].width, nm);
  own.tail(mk) = p.segment(offsets_[k].weight, mk);
}

void FnnController::scatter(int k, const Eigen::Ref<const Eigen::VectorXd>& own, Eigen::Ref<Eigen::VectorXd> p) const {
  const int nm = networks_[k].inputs() * networks_[k].rules(), mk = networks_[k].rules() * networks_[k].outputs();
  p.segment(offsets_[k].centre, nm) = own.head(nm);
  p.segment(offsets_[k].width, nm) = own.segment(nm, nm);
  p.segment(offsets_[k].weight, mk) = own.tail(mk);
}

double FnnController::weight_scale(int j) const {
  return std::isfinite(tau_max_[j]) ? tau_max_[j] : kUnlimitedWeightScale;
}

std::string FnnController::block_name(int k, const char* kind) const {
  return (per_joint() ? "network[" + std::to_string(k) + "]." : std::string("network.")) + kind;
}

Eigen::VectorXd FnnController::network_parameters() const {
  Eigen::VectorXd p(network_size_);
  for (int k = 0; k < static_cast<int>(networks_.size()); ++k) scatter(k, networks_[k].parameters(), p);
  return p;
}

// Every network's learning box around its configured parameters, or none; allocation-free.
void FnnController::set_projection() {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (int k = 0; k < static_cast<int>(networks_.size()); ++k) {
    FuzzyNeuralNetwork& net = networks_[k];
    Eigen::VectorXd &lower = box_lower_[k], &upper = box_upper_[k];
    if (!options_.projection) {
      lower.setConstant(-kInf);
      upper.setConstant(kInf);
      net.set_learning_bounds(lower, upper);
      continue;
    }
    gather(k, parameters_.tail(network_size_), own_[k]);
    const Eigen::VectorXd& p = own_[k];
    const int nm = net.inputs() * net.rules(), outputs = net.outputs();
    const auto centres = p.head(nm), widths = p.segment(nm, nm);
    lower.head(nm) = centres - kMembershipReach * widths;
    upper.head(nm) = centres + kMembershipReach * widths;
    lower.segment(nm, nm) = (widths / (kMembershipReach * kMembershipReach)).cwiseMax(net.width_floor());
    upper.segment(nm, nm) = (kMembershipReach * kMembershipReach) * widths;
    for (int r = 0; r < net.rules(); ++r) {
      for (int o = 0; o < outputs; ++o) {
        const int i = 2 * nm + r * outputs + o;
        const double half = options_.projection_weight_range * weight_scale(per_joint() ? k : o);
        lower[i] = p[i] - half;
        upper[i] = p[i] + half;
      }
    }
    net.set_learning_bounds(lower, upper);
  }
}

// The networks back at their configured parameters (their anchors too); allocation-free.
void FnnController::configure_networks() {
  for (int k = 0; k < static_cast<int>(networks_.size()); ++k) {
    gather(k, parameters_.tail(network_size_), own_[k]);
    networks_[k].set_parameters(own_[k]);
  }
}

void FnnController::reset() {
  pd_.reset();
  configure_networks();
  fnn_torque_.setZero();
  tau_.setZero();
  integral_.setZero();
  rate_.setZero();
}

const VectorJ& FnnController::compute(const TrajectorySample& reference, const Measurement& measured, double dt) {
  x_.head(n_) = reference.q - measured.q;
  if (options_.rate_cutoff_hz > 0.0) {
    rate_ += (1.0 - std::exp(-2.0 * M_PI * options_.rate_cutoff_hz * dt)) * (reference.qd - measured.qd - rate_);
  } else {
    rate_ = reference.qd - measured.qd;
  }
  x_.tail(n_) = rate_;
  if (per_joint()) {
    for (int j = 0; j < n_; ++j) {
      inputs_[j] << x_[j], x_[n_ + j];
      fnn_torque_[j] = networks_[j].forward(inputs_[j])[0];
    }
  } else {
    fnn_torque_ = networks_[0].forward(x_);
  }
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
  if (options_.learning_rate > 0.0 && pd_.feedback.allFinite()) learn();
  return tau_;
}

// Feedback-error learning: every network steps towards taking over its joints' feedback torque.
void FnnController::learn() {
  if (!per_joint()) {
    errors_[0] = -pd_.feedback;
    networks_[0].train_with_output_error(x_, errors_[0], options_.learning_rate);
    return;
  }
  for (int j = 0; j < n_; ++j) {
    errors_[j][0] = -pd_.feedback[j];
    networks_[j].train_with_output_error(inputs_[j], errors_[j], options_.learning_rate);
  }
}

void FnnController::set_parameters(const Eigen::Ref<const Eigen::VectorXd>& p) {
  check_parameters(p, head());
  // Every width (one run over the networks) before anything changes, so a bad one leaves all as they were.
  const auto widths = p.tail(network_size_).segment(offsets_[0].width, offsets_[0].weight - offsets_[0].width);
  Eigen::Index index = 0;
  if (widths.minCoeff(&index) <= 0.0) {
    const Eigen::Index entry = head() + offsets_[0].width + index;
    require(false, "FnnController.set_parameters[" + std::to_string(entry) + "] (" + parameter_names()[entry] + ")",
            "must be > 0", p[entry]);
  }
  parameters_ = p;
  options_.kp = p.segment(0, n_);
  options_.kd = p.segment(n_, n_);
  if (options_.integral()) options_.ki = p.segment(2 * n_, n_);
  pd_.set_parameters(p.segment(gains(), pd_.parameter_count()));
  options_.collocated = pd_.options();
  options_.learning_rate = p[head() - 1];
  configure_networks();
  set_projection();
}

std::vector<ParameterBlock> FnnController::parameter_blocks() const {
  const auto network = parameters_.tail(network_size_);
  const int count = static_cast<int>(networks_.size());
  std::vector<ParameterBlock> blocks = {{"kp", ParameterKind::Gain, n_, 0, options_.kp},
                                        {"kd", ParameterKind::Gain, n_, 0, options_.kd}};
  if (options_.integral()) blocks.push_back({"ki", ParameterKind::IntegralGain, n_, 0, options_.ki});
  for (ParameterBlock& b : pd_.parameter_blocks()) blocks.push_back(std::move(b));
  blocks.push_back({"learning_rate", ParameterKind::LearningRate, 0, 0, {}});
  for (int k = 0; k < count; ++k) {
    const FuzzyNeuralNetwork& net = networks_[k];
    blocks.push_back({block_name(k, "centre"), ParameterKind::Centre, net.rules(), net.inputs(),
                      network.segment(offsets_[k].width, net.rules() * net.inputs())});
  }
  for (int k = 0; k < count; ++k) {
    const FuzzyNeuralNetwork& net = networks_[k];
    blocks.push_back({block_name(k, "width"), ParameterKind::Width, net.rules(), net.inputs(),
                      Eigen::VectorXd::Constant(net.rules() * net.inputs(), net.width_floor())});
  }
  for (int k = 0; k < count; ++k) {
    const FuzzyNeuralNetwork& net = networks_[k];
    Eigen::VectorXd scales(net.rules() * net.outputs());
    for (int r = 0; r < net.rules(); ++r) {
      for (int o = 0; o < net.outputs(); ++o) scales[r * net.outputs() + o] = weight_scale(per_joint() ? k : o);
    }
    blocks.push_back({block_name(k, "weight"), ParameterKind::Weight, net.rules(), net.outputs(), scales});
  }
  return blocks;
}

ControllerSpec FnnController::spec() const {
  // The configured networks (before online learning).
  std::vector<FuzzyNeuralNetwork> configured = networks_;
  Eigen::VectorXd own;
  for (int k = 0; k < static_cast<int>(configured.size()); ++k) {
    own.resize(configured[k].parameter_count());
    gather(k, parameters_.tail(network_size_), own);
    configured[k].set_parameters(own);
  }
  return FnnControllerSpec{options_, std::move(configured)};
}

std::unique_ptr<Controller> make_controller(const FnnControllerSpec& spec, const RobotModel& nominal) {
  return std::make_unique<FnnController>(nominal, spec.networks, spec.options);
}

void FnnNetworkOptions::validate(const std::string& where) const {
  require(rules >= 1 && rules <= 10000, where + ".rules", "must be in [1, 10000]", rules);
  require(std::isfinite(error_range) && error_range > 0.0, where + ".error_range", "must be finite and > 0",
          error_range);
  require(std::isfinite(rate_range) && rate_range > 0.0, where + ".rate_range", "must be finite and > 0", rate_range);
}

std::vector<FuzzyNeuralNetwork> make_controller_networks(int dof, const FnnNetworkOptions& options) {
  options.validate();
  const int count = options.per_joint ? dof : 1, joints = options.per_joint ? 1 : dof;
  Eigen::VectorXd upper(2 * joints);
  upper << Eigen::VectorXd::Constant(joints, options.error_range), Eigen::VectorXd::Constant(joints, options.rate_range);
  std::vector<FuzzyNeuralNetwork> networks;
  for (int k = 0; k < count; ++k) {
    const std::uint64_t seed = options.per_joint ? options.seed * static_cast<std::uint64_t>(dof) + k : options.seed;
    networks.emplace_back(2 * joints, options.rules, joints, seed);
    networks.back().initialize_from_ranges(-upper, upper);
  }
  return networks;
}

}  // namespace psofnn
