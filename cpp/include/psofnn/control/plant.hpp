#pragma once
//! Simulated manipulator: rigid or flexible-joint (Spong) dynamics, friction, actuator saturation,
//! an optional unmodelled tool payload, RK4 integration with substeps. Stepping allocates nothing.
#include <vector>

#include "psofnn/algorithm/dynamics.hpp"
#include "psofnn/control/option_fields.hpp"
#include "psofnn/model/robot_model.hpp"

namespace psofnn {

//! Physical options of the plant that the controllers' nominal model does not know.
struct PlantOptions {
  double payload = 0.0;             //!< point mass at the tool point [kg]
  VectorJ viscous_friction;         //!< per joint, on the motor side [N m s/rad]; empty = none
  VectorJ coulomb_friction;         //!< per joint, on the motor side [N m]; empty = none
  double coulomb_velocity = 1e-3;   //!< tanh smoothing speed of the Coulomb term [rad/s]
  int substeps = 1;                 //!< RK4 steps per advance() call
  double velocity_limit = 1e3;      //!< |speed| beyond which the plant counts as diverged [rad/s]
  //! Rated holding torque of each joint's brake, on the motor side [N m]; empty = 2 tau_max
  VectorJ brake_torque;
  //! Natural frequency of an engaged brake's compliance on the braked inertia (critically damped) [Hz]
  double brake_frequency_hz = 50.0;

  //! Throws InvalidInputError naming `where`.<field>[joint] for an invalid value.
  void validate(int dof, const std::string& where = "plant") const;
  //! The options' keys, in the order a loop config writes them.
  static const std::vector<OptionField<PlantOptions>>& fields();
};

//! Outcome of Plant::advance.
enum class PlantStatus {
  Ok,            //!< state advanced
  Diverged,      //!< the integration gave a non-finite or over-speed state; state kept
  InvalidInput,  //!< a non-finite or wrongly sized torque or step; state kept
};

//! Link side: M(q) qdd + C(q, qd) qd + g(q) = K (theta - q) + D (thetad - qd) + tau_link.
//! Motor side: B thetadd + K (theta - q) + D (thetad - qd) = sat(tau) + tau_motor - friction(thetad).
//! A rigid joint (stiffness 0) has theta = q; its rotor inertia adds to M's diagonal and its
//! actuator torque and friction act on the link equation directly.
//!
//! Holding brakes (docs/design.md §3): an engaged brake acts on the motor angle (the link angle of a
//! rigid joint) as an elasto-plastic friction element, tau_b = clamp(-k (theta - a) - c thetad,
//! +-brake_torque): a stiff, critically damped spring to its anchor a (the angle at engagement),
//! with k and c set by brake_frequency_hz on the inertia it holds; while the spring would need more
//! than the rated torque the brake slips and its anchor follows. Engaged brakes hold until reset().
class Plant {
 public:
  Plant(const RobotModel& model, const PlantOptions& options = PlantOptions());

  int dof() const { return n_; }
  bool is_flexible() const { return any_flexible_; }
  const PlantOptions& options() const { return options_; }

  //! Rest state at link angles q0 with every spring deflected to carry gravity (theta = q0 + g/K).
  void reset(const Eigen::Ref<const VectorJ>& q0);
  //! Arbitrary state; theta and thetad are ignored for rigid joints.
  void set_state(const Eigen::Ref<const VectorJ>& q, const Eigen::Ref<const VectorJ>& qd,
                 const Eigen::Ref<const VectorJ>& theta, const Eigen::Ref<const VectorJ>& thetad);

  //! Integrates over dt [s]: tau [N m] is saturated at tau_max, then tau_motor [N m] (ripple,
  //! cogging) is added on the motor side and tau_link [N m] (contact) on the link side.
  //! A non-finite or over-speed result leaves the state untouched and returns Diverged.
  PlantStatus advance(const Eigen::Ref<const VectorJ>& tau, const Eigen::Ref<const VectorJ>& tau_motor,
                      const Eigen::Ref<const VectorJ>& tau_link, double dt);

  //! Precomputes the dynamics with `mass` [kg] at the tool (allocates); returns its index.
  int prepare_payload(double mass);
  //! Switches to a prepared payload (index 0 is options().payload). Allocation-free.
  void select_payload(int index);

  //! Engages joint's holding brake at the current state (no effect when engaged). Allocation-free.
  void engage_brake(int joint);
  const JointFlags& braked() const { return braked_; }  //!< per joint: its brake is engaged

  //! The link dynamics of the selected payload (e.g. for frame origins at the current q, which
  //! the next advance() then reuses).
  Dynamics& dynamics() { return variants_[variant_]; }

  //! Total energy: link kinetic + potential + rotor kinetic + spring [J].
  double energy();

  const VectorJ& q() const { return q_; }          //!< link angles [rad]
  const VectorJ& qd() const { return qd_; }        //!< link speeds [rad/s]
  const VectorJ& theta() const { return theta_; }  //!< motor angles (= q for rigid joints) [rad]
  const VectorJ& thetad() const { return thetad_; }  //!< motor speeds [rad/s]
  const VectorJ& applied_torque() const { return tau_sat_; }  //!< last saturated command [N m]

 private:
  struct State {
    VectorJ q, qd, theta, thetad;
  };
  void derivative(const State& x, State& dx);
  void axpy(const State& x, double h, const State& dx, State& out) const;
  bool acceptable(const State& x) const;
  double friction(int joint, double speed) const;
  double brake(int joint, const State& x) const;
  void slip_brakes();

  int n_;
  PlantOptions options_;
  RobotModel model_;
  std::vector<Dynamics> variants_;
  int variant_ = 0;
  JointSprings springs_;
  VectorJ armature_, tau_max_;
  bool any_flexible_ = false;
  VectorJ q_, qd_, theta_, thetad_;
  VectorJ tau_sat_, tau_motor_, tau_link_;
  State x_, k1_, k2_, k3_, k4_, tmp_;
  VectorJ rhs_;
  JointFlags braked_;
  VectorJ brake_torque_, brake_k_, brake_c_, brake_anchor_;
  Eigen::LDLT<MatrixJ> inertia_;  // the joint-space inertia when a rigid joint's brake engages
};

}  // namespace psofnn
