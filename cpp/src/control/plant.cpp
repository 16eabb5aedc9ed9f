#include "psofnn/control/plant.hpp"

#include <algorithm>
#include <cmath>

namespace psofnn {

namespace {

// Allocation-free unless it throws (reset() runs between PSO evaluations).
void check_vector(const Eigen::Ref<const VectorJ>& v, int dof, const char* name) {
  require_size(v.size(), dof, name);
  require_finite(v, name);
}

VectorJ or_zero(const VectorJ& values, int dof) { return values.size() == 0 ? VectorJ(VectorJ::Zero(dof)) : values; }

}  // namespace

const std::vector<OptionField<PlantOptions>>& PlantOptions::fields() {
  using O = PlantOptions;
  static const std::vector<OptionField<O>> table = {
      {"payload", [](O& o) -> double& { return o.payload; }, Absent::Default, "point mass at the tool point [kg]"},
      {"coulomb_velocity", [](O& o) -> double& { return o.coulomb_velocity; }, Absent::Default,
       "tanh smoothing speed of the Coulomb term [rad/s]"},
      {"substeps", [](O& o) -> int& { return o.substeps; }, Absent::Default, "RK4 steps per control period"},
      {"velocity_limit", [](O& o) -> double& { return o.velocity_limit; }, Absent::Default,
       "|speed| beyond which the plant counts as diverged [rad/s]"},
      {"viscous_friction", [](O& o) -> VectorJ& { return o.viscous_friction; }, Absent::Empty,
       "motor-side viscous friction per joint [N m s/rad]; None: none"},
      {"coulomb_friction", [](O& o) -> VectorJ& { return o.coulomb_friction; }, Absent::Empty,
       "motor-side Coulomb friction per joint [N m]; None: none"},
      {"brake_torque", [](O& o) -> VectorJ& { return o.brake_torque; }, Absent::Empty,
       "rated holding torque of each joint's brake [N m]; None: 2 tau_max"},
      {"brake_frequency_hz", [](O& o) -> double& { return o.brake_frequency_hz; }, Absent::Default,
       "an engaged brake's compliance, critically damped [Hz]"}};
  return table;
}

void PlantOptions::validate(int dof, const std::string& where) const {
  require_nonnegative(payload, where + ".payload");
  require_nonnegative_joints(viscous_friction, dof, where + ".viscous_friction", true);
  require_nonnegative_joints(coulomb_friction, dof, where + ".coulomb_friction", true);
  require_positive(coulomb_velocity, where + ".coulomb_velocity");
  require(substeps >= 1 && substeps <= 1000, where + ".substeps", "must be in [1, 1000]", substeps);
  require(velocity_limit > 0.0, where + ".velocity_limit", "must be > 0", velocity_limit);
  require_nonnegative_joints(brake_torque, dof, where + ".brake_torque", true);
  require(std::isfinite(brake_frequency_hz) && brake_frequency_hz > 0.0 && brake_frequency_hz <= 1e4,
          where + ".brake_frequency_hz", "must be in (0, 1e4] Hz", brake_frequency_hz);
}

Plant::Plant(const RobotModel& model, const PlantOptions& options)
    : n_(model.dof()), options_(options), model_(model), springs_(model.springs()) {
  options_.validate(n_);
  options_.viscous_friction = or_zero(options.viscous_friction, n_);
  options_.coulomb_friction = or_zero(options.coulomb_friction, n_);
  armature_.resize(n_);
  for (int j = 0; j < n_; ++j) {
    const double rotor = springs_.rotor_inertia[j];
    // A rigid joint's rotor turns with its link: its inertia adds to M's diagonal.
    armature_[j] = springs_.flexible[j] ? 0.0 : rotor;
    // The motor equation divides by the rotor inertia.
    if (springs_.flexible[j]) {
      require(rotor > 0.0, "robot.links[" + std::to_string(j) + "].rotor_inertia", "must be > 0 for a flexible joint",
              rotor);
    }
  }
  any_flexible_ = springs_.flexible.any();
  tau_max_ = model.tau_max();
  variants_.reserve(4);
  prepare_payload(options_.payload);
  for (State* s : {&x_, &k1_, &k2_, &k3_, &k4_, &tmp_}) {
    s->q.setZero(n_);
    s->qd.setZero(n_);
    s->theta.setZero(n_);
    s->thetad.setZero(n_);
  }
  tau_sat_.setZero(n_);
  tau_motor_.setZero(n_);
  tau_link_.setZero(n_);
  rhs_.setZero(n_);
  brake_torque_ = options.brake_torque.size() == 0 ? VectorJ(2.0 * tau_max_) : options.brake_torque;
  for (VectorJ* v : {&brake_k_, &brake_c_, &brake_anchor_}) v->setZero(n_);
  braked_.setConstant(n_, false);
  reset(VectorJ::Zero(n_));
}

int Plant::prepare_payload(double mass) {
  require_nonnegative(mass, "payload");
  variants_.emplace_back(mass > 0.0 ? model_.with_tool_payload(mass) : model_);
  return static_cast<int>(variants_.size()) - 1;
}

void Plant::select_payload(int index) {
  if (index >= 0 && index < static_cast<int>(variants_.size())) variant_ = index;
}

void Plant::reset(const Eigen::Ref<const VectorJ>& q0) {
  check_vector(q0, n_, "plant.reset q0");
  variant_ = 0;
  const VectorJ& g = variants_[0].gravity_torques(q0);
  VectorJ theta = q0;
  for (int j = 0; j < n_; ++j) {
    if (springs_.flexible[j]) theta[j] += g[j] / springs_.stiffness[j];
  }
  set_state(q0, VectorJ::Zero(n_), theta, VectorJ::Zero(n_));
}

void Plant::set_state(const Eigen::Ref<const VectorJ>& q, const Eigen::Ref<const VectorJ>& qd,
                      const Eigen::Ref<const VectorJ>& theta, const Eigen::Ref<const VectorJ>& thetad) {
  check_vector(q, n_, "plant state q");
  check_vector(qd, n_, "plant state qd");
  check_vector(theta, n_, "plant state theta");
  check_vector(thetad, n_, "plant state thetad");
  q_ = q;
  qd_ = qd;
  theta_ = theta;
  thetad_ = thetad;
  for (int j = 0; j < n_; ++j) {
    if (!springs_.flexible[j]) {
      theta_[j] = q_[j];
      thetad_[j] = qd_[j];
    }
  }
  tau_sat_.setZero();
  braked_.setConstant(false);
}

void Plant::engage_brake(int joint) {
  if (joint < 0 || joint >= n_ || braked_[joint]) return;
  double inertia = springs_.rotor_inertia[joint];
  if (!springs_.flexible[joint]) {
    // The least inertia the brake can meet (every other joint free), so that its spring stays well
    // inside RK4's stability region whatever the other joints do.
    MatrixJ m = variants_[variant_].mass_matrix(q_);
    m.diagonal() += armature_;
    inertia_.compute(m);
    rhs_.setZero();
    rhs_[joint] = 1.0;
    const VectorJ response = inertia_.solve(rhs_);
    inertia = 1.0 / response[joint];
    rhs_.setZero();
  }
  const double omega = 2.0 * M_PI * options_.brake_frequency_hz;
  brake_k_[joint] = inertia * omega * omega;
  brake_c_[joint] = 2.0 * inertia * omega;
  brake_anchor_[joint] = springs_.flexible[joint] ? theta_[joint] : q_[joint];
  braked_[joint] = true;
}

double Plant::brake(int joint, const State& x) const {
  const bool motor = springs_.flexible[joint];
  const double angle = motor ? x.theta[joint] : x.q[joint], speed = motor ? x.thetad[joint] : x.qd[joint];
  const double held = brake_torque_[joint];
  return std::clamp(-brake_k_[joint] * (angle - brake_anchor_[joint]) - brake_c_[joint] * speed, -held, held);
}

// A brake whose spring would carry more than its rated torque slips: its anchor follows the angle.
void Plant::slip_brakes() {
  for (int j = 0; j < n_; ++j) {
    if (!braked_[j]) continue;
    const double angle = springs_.flexible[j] ? theta_[j] : q_[j];
    const double stretch = brake_torque_[j] / brake_k_[j];
    brake_anchor_[j] = std::clamp(brake_anchor_[j], angle - stretch, angle + stretch);
  }
}

double Plant::friction(int joint, double speed) const {
  double f = options_.viscous_friction[joint] * speed;
  // tanh is the costliest call of a plant step; most joints have no Coulomb term.
  if (options_.coulomb_friction[joint] != 0.0) {
    f += options_.coulomb_friction[joint] * std::tanh(speed / options_.coulomb_velocity);
  }
  return f;
}

void Plant::derivative(const State& x, State& dx) {
  for (int j = 0; j < n_; ++j) {
    const double drive = tau_sat_[j] + tau_motor_[j] + (braked_[j] ? brake(j, x) : 0.0);
    const double f_motor = friction(j, x.thetad[j]);
    double joint_torque;
    if (springs_.flexible[j]) {
      const double spring = springs_.stiffness[j] * (x.theta[j] - x.q[j]) + springs_.damping[j] * (x.thetad[j] - x.qd[j]);
      joint_torque = spring;
      dx.thetad[j] = (drive - f_motor - spring) / springs_.rotor_inertia[j];
    } else {
      joint_torque = drive - f_motor;
    }
    rhs_[j] = joint_torque + tau_link_[j];
  }
  dx.q = x.qd;
  dx.qd = variants_[variant_].forward_dynamics(x.q, x.qd, rhs_, armature_);
  for (int j = 0; j < n_; ++j) {
    if (springs_.flexible[j]) {
      dx.theta[j] = x.thetad[j];
    } else {
      dx.theta[j] = x.qd[j];
      dx.thetad[j] = dx.qd[j];
    }
  }
}

void Plant::axpy(const State& x, double h, const State& dx, State& out) const {
  out.q = x.q + h * dx.q;
  out.qd = x.qd + h * dx.qd;
  out.theta = x.theta + h * dx.theta;
  out.thetad = x.thetad + h * dx.thetad;
}

bool Plant::acceptable(const State& x) const {
  return x.q.allFinite() && x.qd.allFinite() && x.theta.allFinite() && x.thetad.allFinite() &&
         x.qd.cwiseAbs().maxCoeff() <= options_.velocity_limit &&
         x.thetad.cwiseAbs().maxCoeff() <= options_.velocity_limit;
}

PlantStatus Plant::advance(const Eigen::Ref<const VectorJ>& tau, const Eigen::Ref<const VectorJ>& tau_motor,
                           const Eigen::Ref<const VectorJ>& tau_link, double dt) {
  if (tau.size() != n_ || tau_motor.size() != n_ || tau_link.size() != n_ || !tau.allFinite() ||
      !tau_motor.allFinite() || !tau_link.allFinite() || !(dt > 0.0) || !std::isfinite(dt)) {
    return PlantStatus::InvalidInput;
  }
  tau_sat_ = tau.cwiseMin(tau_max_).cwiseMax(-tau_max_);
  tau_motor_ = tau_motor;
  tau_link_ = tau_link;
  x_.q = q_;
  x_.qd = qd_;
  x_.theta = theta_;
  x_.thetad = thetad_;
  const double h = dt / options_.substeps;
  for (int s = 0; s < options_.substeps; ++s) {
    derivative(x_, k1_);
    axpy(x_, 0.5 * h, k1_, tmp_);
    derivative(tmp_, k2_);
    axpy(x_, 0.5 * h, k2_, tmp_);
    derivative(tmp_, k3_);
    axpy(x_, h, k3_, tmp_);
    derivative(tmp_, k4_);
    x_.q += h / 6.0 * (k1_.q + 2.0 * k2_.q + 2.0 * k3_.q + k4_.q);
    x_.qd += h / 6.0 * (k1_.qd + 2.0 * k2_.qd + 2.0 * k3_.qd + k4_.qd);
    x_.theta += h / 6.0 * (k1_.theta + 2.0 * k2_.theta + 2.0 * k3_.theta + k4_.theta);
    x_.thetad += h / 6.0 * (k1_.thetad + 2.0 * k2_.thetad + 2.0 * k3_.thetad + k4_.thetad);
    if (!acceptable(x_)) return PlantStatus::Diverged;
  }
  q_ = x_.q;
  qd_ = x_.qd;
  theta_ = x_.theta;
  thetad_ = x_.thetad;
  slip_brakes();
  return PlantStatus::Ok;
}

double Plant::energy() {
  Dynamics& dyn = variants_[variant_];
  double e = dyn.kinetic_energy(q_, qd_) + dyn.potential_energy(q_);
  for (int j = 0; j < n_; ++j) {
    e += 0.5 * springs_.rotor_inertia[j] * thetad_[j] * thetad_[j];
    if (springs_.flexible[j]) e += 0.5 * springs_.stiffness[j] * (theta_[j] - q_[j]) * (theta_[j] - q_[j]);
  }
  return e;
}

}  // namespace psofnn
