#include "psofnn/control/controller.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace psofnn {

namespace {

void require_gains(const VectorJ& gains, int n, const std::string& where) {
  require_nonnegative_joints(gains, n, where, false);
}

// Checks a whole decision vector (allocation-free unless it throws): size, and entries [0, nonnegative) finite and >= 0, the rest finite.
void require_decision(const Eigen::Ref<const Eigen::VectorXd>& p, Eigen::Index size, Eigen::Index nonnegative,
                      const Controller& c) {
  if (p.size() != size) require_size(p.size(), size, c.type() + " parameters");
  for (Eigen::Index i = 0; i < size; ++i) {
    if (!std::isfinite(p[i]) || (i < nonnegative && p[i] < 0.0)) {
      const std::string what = i < nonnegative ? "must be finite and >= 0" : "must be finite";
      require(false, c.type() + " parameters[" + std::to_string(i) + "] (" + c.parameter_names()[i] + ")", what,
              p[i]);
    }
  }
}

VectorJ block(const Eigen::Ref<const Eigen::VectorXd>& p, int index, int n) { return p.segment(index * n, n); }

VectorJ saturate(const VectorJ& tau, const VectorJ& limit) { return tau.cwiseMin(limit).cwiseMax(-limit); }

// The integral term ki * integral added to the rest of a joint's command `fixed`, by conditional
// integration: integrate unless saturated and the error pushes further out.
double integral_term(double fixed, double ki, double limit, double error, double dt, double& integral) {
  const double trial = fixed + ki * (integral + error * dt);
  const bool winding = std::abs(trial) > limit && error * trial > 0.0;
  if (!winding) integral += error * dt;
  return ki * integral;
}

// Gains box: [0, 4 x the current value], at least [0, floor].
ParameterBounds gain_bounds(const Eigen::VectorXd& p, const Eigen::VectorXd& floor) {
  return {Eigen::VectorXd::Zero(p.size()), (4.0 * p).cwiseMax(floor)};
}

// A per-joint block of n entries.
ParameterBlock joint_block(const char* name, ParameterKind kind, int n, const VectorJ& scale) {
  return {name, kind, n, 0, scale};
}

// The gain vectors of the PID and the computed torque in their parameters() order, with the floors
// of their own boxes. PID: kp, ki, kd, then link_kp and link_kd (searched around the motor-side
// gains) when configured.
using PidField = GainController<PidOptions>::Field;
const PidField kPidFields[] = {{"kp", &PidOptions::kp, ParameterKind::Gain, &PidOptions::kp, 200.0},
                               {"ki", &PidOptions::ki, ParameterKind::IntegralGain, &PidOptions::ki, 200.0},
                               {"kd", &PidOptions::kd, ParameterKind::Gain, &PidOptions::kd, 5.0},
                               {"link_kp", &PidOptions::link_kp, ParameterKind::Gain, &PidOptions::kp, 200.0},
                               {"link_kd", &PidOptions::link_kd, ParameterKind::Gain, &PidOptions::kd, 5.0}};

// The floor of the Pid's box for the gain vector `name` of kPidFields.
double pid_floor(std::string_view name) {
  for (const PidField& field : kPidFields) {
    if (name == field.name) return field.floor;
  }
  throw std::logic_error("pid_floor: no PID gain named " + std::string(name));
}

// Computed torque: kp, kd, then motor_kp and motor_kd when the nominal model is flexible.
using ComputedTorqueField = GainController<ComputedTorqueOptions>::Field;
const ComputedTorqueField kComputedTorqueFields[] = {
    {"kp", &ComputedTorqueOptions::kp, ParameterKind::Gain, &ComputedTorqueOptions::kp, 2500.0},
    {"kd", &ComputedTorqueOptions::kd, ParameterKind::Gain, &ComputedTorqueOptions::kd, 100.0},
    {"motor_kp", &ComputedTorqueOptions::motor_kp, ParameterKind::Gain, &ComputedTorqueOptions::motor_kp, 200.0},
    {"motor_kd", &ComputedTorqueOptions::motor_kd, ParameterKind::Gain, &ComputedTorqueOptions::motor_kd, 5.0}};

}  // namespace

// ---- Controller ---------------------------------------------------------------------------------

std::vector<std::string> Controller::parameter_names() const {
  std::vector<std::string> names;
  for (const ParameterBlock& b : parameter_blocks()) {
    if (b.rows == 0) names.push_back(b.name);
    for (int r = 0; r < b.rows; ++r) {
      const std::string row = b.name + "[" + std::to_string(r) + "]";
      if (b.columns == 0) names.push_back(row);
      for (int c = 0; c < b.columns; ++c) names.push_back(row + "[" + std::to_string(c) + "]");
    }
  }
  return names;
}

// ---- GainController -----------------------------------------------------------------------------

template <typename Options>
GainController<Options>::GainController(int dof, const Options& options, std::vector<Field> table)
    : n_(dof), options_(options), fields_(std::move(table)) {
  parameters_.resize(fields() * n_);
  for (int i = 0; i < fields(); ++i) parameters_.segment(i * n_, n_) = options_.*fields_[i].gains;
}

template <typename Options>
void GainController<Options>::set_parameters(const Eigen::Ref<const Eigen::VectorXd>& p) {
  require_decision(p, parameters_.size(), parameters_.size(), *this);
  parameters_ = p;
  for (int i = 0; i < fields(); ++i) options_.*fields_[i].gains = block(p, i, n_);
}

template <typename Options>
std::vector<ParameterBlock> GainController<Options>::parameter_blocks() const {
  std::vector<ParameterBlock> blocks;
  for (const Field& f : fields_) blocks.push_back(joint_block(f.name, f.kind, n_, options_.*f.scale));
  return blocks;
}

template <typename Options>
ParameterBounds GainController<Options>::parameter_bounds() const {
  Eigen::VectorXd floor(parameters_.size());
  for (int i = 0; i < fields(); ++i) floor.segment(i * n_, n_).setConstant(fields_[i].floor);
  return gain_bounds(parameters_, floor);
}

template class GainController<PidOptions>;
template class GainController<ComputedTorqueOptions>;

// ---- CollocatedPd -------------------------------------------------------------------------------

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

// ---- Pid ----------------------------------------------------------------------------------------

void PidOptions::validate(int dof, const std::string& where) const {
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
}

namespace {

PidOptions validated(const PidOptions& options, int dof) {
  options.validate(dof);
  return options;
}

}  // namespace

Pid::Pid(const RobotModel& nominal, const PidOptions& options)
    : GainController(nominal.dof(), validated(options, nominal.dof()),
                     {kPidFields, kPidFields + (options.link_feedback() ? 5 : 3)}),
      pd_(nominal, options.gravity_feedforward) {
  tau_max_ = nominal.tau_max();
  zero_.setZero(n_);
  integral_.setZero(n_);
  derivative_.setZero(n_);
  previous_error_.setZero(n_);
  tau_.setZero(n_);
}

void Pid::reset() {
  integral_.setZero();
  derivative_.setZero();
  previous_error_.setZero();
  tau_.setZero();
  first_ = true;
}

const VectorJ& Pid::compute(const TrajectorySample& reference, const Measurement& measured, double dt) {
  pd_.compute(reference, measured, options_.kp, zero_, zero_);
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
    tau_[j] = fixed + integral_term(fixed, options_.ki[j], tau_max_[j], link_error, dt, integral_[j]);
  }
  tau_ = saturate(tau_, tau_max_);
  return tau_;
}

// ---- ComputedTorque -----------------------------------------------------------------------------

void ComputedTorqueOptions::validate(int dof, bool flexible, const std::string& where) const {
  require_gains(kp, dof, where + ".kp");
  require_gains(kd, dof, where + ".kd");
  if (flexible) {
    require_gains(motor_kp, dof, where + ".motor_kp");
    require_gains(motor_kd, dof, where + ".motor_kd");
  }
}

namespace {

// Rigid: the motor-side gains are ignored (zero).
ComputedTorqueOptions validated(const ComputedTorqueOptions& options, const RobotModel& nominal) {
  ComputedTorqueOptions o = options;
  o.validate(nominal.dof(), nominal.is_flexible());
  if (!nominal.is_flexible()) {
    o.motor_kp.setZero(nominal.dof());
    o.motor_kd.setZero(nominal.dof());
  }
  return o;
}

}  // namespace

ComputedTorque::ComputedTorque(const RobotModel& nominal, const ComputedTorqueOptions& options)
    : GainController(nominal.dof(), validated(options, nominal),
                     {kComputedTorqueFields, kComputedTorqueFields + (nominal.is_flexible() ? 4 : 2)}),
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

// ---- FnnController ------------------------------------------------------------------------------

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

FnnController::FnnController(const RobotModel& nominal, const FuzzyNeuralNetwork& network,
                             const FnnControllerOptions& options)
    : n_(nominal.dof()),
      options_(options),
      network_(network),
      pd_(nominal, options.gravity_feedforward) {
  options_.validate(n_);
  require(network.inputs() == 2 * n_, "controller.network.inputs", "must be 2 x dof = " + std::to_string(2 * n_),
          network.inputs());
  require(network.outputs() == n_, "controller.network.outputs", "must be dof = " + std::to_string(n_),
          network.outputs());
  parameters_.resize(head() + network.parameter_count());
  parameters_.head(2 * n_) << options_.kp, options_.kd;
  if (options_.integral()) parameters_.segment(2 * n_, n_) = options_.ki;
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

void FnnController::network_box(const Eigen::Ref<const Eigen::VectorXd>& p, double weight_range,
                                Eigen::Ref<Eigen::VectorXd> lower, Eigen::Ref<Eigen::VectorXd> upper) const {
  const int nm = network_.inputs() * network_.rules();
  // Centres may move by two widths, widths shrink or grow fourfold, weights span the torque range.
  lower.head(nm) = p.head(nm) - 2.0 * p.segment(nm, nm);
  upper.head(nm) = p.head(nm) + 2.0 * p.segment(nm, nm);
  lower.segment(nm, nm) = (0.25 * p.segment(nm, nm)).cwiseMax(network_.width_floor());
  upper.segment(nm, nm) = 4.0 * p.segment(nm, nm);
  for (int r = 0; r < network_.rules(); ++r) {
    for (int k = 0; k < n_; ++k) {
      const double limit = std::isfinite(tau_max_[k]) ? tau_max_[k] : 10.0;
      const int i = 2 * nm + r * n_ + k;
      const double centre = weight_range > 0.0 ? p[i] : 0.0;
      const double half = weight_range > 0.0 ? weight_range * limit : limit;
      lower[i] = centre - half;
      upper[i] = centre + half;
    }
  }
}

// The learning box around the configured network, or none; allocation-free.
void FnnController::set_projection() {
  if (options_.projection) {
    network_box(parameters_.tail(network_.parameter_count()), options_.projection_weight_range, box_lower_, box_upper_);
  } else {
    box_lower_.setConstant(-std::numeric_limits<double>::infinity());
    box_upper_.setConstant(std::numeric_limits<double>::infinity());
  }
  network_.set_learning_bounds(box_lower_, box_upper_);
}

void FnnController::reset() {
  network_.set_parameters(parameters_.tail(network_.parameter_count()));
  fnn_torque_.setZero();
  tau_.setZero();
  integral_.setZero();
}

const VectorJ& FnnController::compute(const TrajectorySample& reference, const Measurement& measured, double dt) {
  x_.head(n_) = reference.q - measured.q;
  x_.tail(n_) = reference.qd - measured.qd;
  fnn_torque_ = network_.forward(x_);
  pd_.compute(reference, measured, options_.kp, options_.kd, fnn_torque_);
  tau_ = pd_.feedforward + fnn_torque_ + pd_.feedback;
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
  require_decision(p, parameters_.size(), head(), *this);
  // The network validates its own block (widths > 0) before anything changes.
  network_.set_parameters(p.tail(network_.parameter_count()));
  parameters_ = p;
  options_.kp = block(p, 0, n_);
  options_.kd = block(p, 1, n_);
  if (options_.integral()) options_.ki = block(p, 2, n_);
  options_.learning_rate = p[head() - 1];
  set_projection();
}

std::vector<ParameterBlock> FnnController::parameter_blocks() const {
  const int rules = network_.rules(), inputs = network_.inputs();
  std::vector<ParameterBlock> blocks = {joint_block("kp", ParameterKind::Gain, n_, options_.kp),
                                        joint_block("kd", ParameterKind::Gain, n_, options_.kd)};
  if (options_.integral()) blocks.push_back(joint_block("ki", ParameterKind::IntegralGain, n_, options_.ki));
  blocks.insert(blocks.end(), {{"learning_rate", ParameterKind::LearningRate, 0, 0, {}},
                               {"network.centre", ParameterKind::Centre, rules, inputs, {}},
                               {"network.width", ParameterKind::Width, rules, inputs, {}},
                               {"network.weight", ParameterKind::Weight, rules, network_.outputs(), {}}});
  return blocks;
}

ParameterBounds FnnController::parameter_bounds() const {
  // The gains' floors are the Pid's; the learning rate's 0.1.
  Eigen::VectorXd floor(head());
  floor.head(n_).setConstant(pid_floor("kp"));
  floor.segment(n_, n_).setConstant(pid_floor("kd"));
  if (options_.integral()) floor.segment(2 * n_, n_).setConstant(pid_floor("ki"));
  floor[head() - 1] = 0.1;
  ParameterBounds b = gain_bounds(parameters_.head(head()), floor);
  b.lower.conservativeResize(parameters_.size());
  b.upper.conservativeResize(parameters_.size());
  const int count = network_.parameter_count();
  network_box(parameters_.tail(count), 0.0, b.lower.tail(count), b.upper.tail(count));
  return b;
}

FuzzyNeuralNetwork make_controller_network(int dof, int rules, std::uint64_t seed, double error_range,
                                           double rate_range) {
  require(rules >= 1 && rules <= 10000, "rules", "must be in [1, 10000]", rules);
  require(std::isfinite(error_range) && error_range > 0.0, "error_range", "must be finite and > 0", error_range);
  require(std::isfinite(rate_range) && rate_range > 0.0, "rate_range", "must be finite and > 0", rate_range);
  FuzzyNeuralNetwork network(2 * dof, rules, dof, seed);
  Eigen::VectorXd upper(2 * dof);
  upper << Eigen::VectorXd::Constant(dof, error_range), Eigen::VectorXd::Constant(dof, rate_range);
  network.initialize_from_ranges(-upper, upper);
  return network;
}

}  // namespace psofnn
