#pragma once
//! The motor-side (collocated) law that the PID and the FNN controller share: a PD on the motor
//! angle with a feed-forward through the spring, and optionally joint-torque feedback and an online
//! payload estimate feeding the feed-forward's model.
#include <optional>
#include <string>
#include <vector>

#include "psofnn/control/controller.hpp"
#include "psofnn/control/flatness_feedforward.hpp"
#include "psofnn/control/option_fields.hpp"
#include "psofnn/control/payload_estimator.hpp"

namespace psofnn {

//! What the motor-side law feeds forward and back besides the PD (all off by default).
struct CollocatedOptions {
  //! Feed the reference's whole inverse dynamics through the spring (FlatnessFeedforward), not only
  //! gravity; needs gravity_feedforward.
  bool flatness_feedforward = false;
  //! Joint-torque feedback gain on tau_J = K (theta - q), per joint [-]; empty: none (0 on a rigid joint).
  VectorJ torque_kp;
  VectorJ torque_kd;  //!< and on its rate K (thetad - qd) [s]; given with torque_kp
  bool payload_estimate = false;  //!< estimate a tool payload online (PayloadEstimator) for the feed-forward
  double payload_rate = 2.0;      //!< the estimator's bandwidth [1/s]
  double payload_max = 1.0;       //!< the estimate's upper bound [kg]

  //! Throws InvalidInputError naming where + ".<key>" unless the options suit the nominal model.
  void validate(const RobotModel& nominal, const std::string& where) const;
  bool torque_feedback() const { return torque_kp.size() > 0; }
  //! The keys of these options in the table of an options struct O that holds them as `collocated`.
  template <typename O>
  static void append_fields(std::vector<OptionField<O>>& table);
};

//! The motor-side reference theta_ref = q_ref + (tau_ff + extra) / K on a flexible joint (q_ref on a
//! rigid one), with tau_ff = g(q_ref) or, with flatness_feedforward, the deflection of
//! FlatnessFeedforward; the command's parts
//!   feedforward = g(q_ref), or FlatnessFeedforward's motor torque,
//!   feedback    = kp (theta_ref - theta) + kd (thetad_ref - thetad),
//! thetad_ref = qd_ref (+ the deflection's rate with flatness_feedforward), and the model's tool mass
//! the payload estimate when configured. Joint-torque feedback closes a torque loop around the
//! spring whose demand is the spring torque the reference needs plus the owner's feedback torque:
//!   torque_feedback = torque_kp (feedback_torque + tau_J(theta_ref - q_ref) - tau_J(theta - q))
//!                     + torque_kd (K (thetad_ref - qd_ref) - K (thetad - qd)),
//! tau_J(delta) = K delta + D delta' the spring's torque,
//! which makes the rotor look 1 + torque_kp times lighter to the feedback (the DLR joint-torque loop)
//! while the feedback keeps its gains. Its own searched parameters are torque_kp, torque_kd and
//! payload_rate, when configured.
class CollocatedPd {
 public:
  CollocatedPd(const RobotModel& nominal, bool gravity_feedforward, const CollocatedOptions& options);
  int dof() const { return dynamics_.dof(); }
  //! Clears the payload estimate.
  void reset();
  //! Fills the members for this cycle, with `extra` [N m] fed through the spring; dt [s].
  void compute(const TrajectorySample& reference, const Measurement& measured, const VectorJ& kp,
               const VectorJ& kd, const VectorJ& extra, double dt);
  //! The torque loop's share of joint j's command after compute(), given the feedback torque the
  //! owner adds besides `feedforward` and `extra` [N m]; 0 without torque feedback.
  double torque_feedback(int j, double feedback_torque) const;
  const CollocatedOptions& options() const { return options_; }
  //! The payload estimate [kg] (0 without an estimator).
  double payload() const { return estimator_ ? estimator_->mass() : 0.0; }

  //! The searched parameters: torque_kp, torque_kd (with torque feedback), payload_rate (with the
  //! estimator), as blocks and as values.
  std::vector<ParameterBlock> parameter_blocks() const;
  int parameter_count() const;
  void get_parameters(Eigen::Ref<Eigen::VectorXd> out) const;
  //! Takes checked (finite, >= 0) values; allocation-free.
  void set_parameters(const Eigen::Ref<const Eigen::VectorXd>& p);

  VectorJ feedforward;  //!< the feed-forward torque [N m] (zero without gravity feed-forward)
  VectorJ feedback;     //!< the feedback torque [N m]
  VectorJ motor_error;  //!< theta_ref - theta [rad]

 private:
  bool gravity_feedforward_;
  CollocatedOptions options_;
  PayloadDynamics dynamics_;
  std::optional<FlatnessFeedforward> flatness_;
  std::optional<PayloadEstimator> estimator_;
  JointSprings springs_;
  VectorJ torque_error_, torque_rate_error_;  // the spring torque's error and K times the deflection rate's [N m, N m/s]
};

template <typename O>
void CollocatedOptions::append_fields(std::vector<OptionField<O>>& table) {
  table.push_back({"flatness_feedforward", [](O& o) -> bool& { return o.collocated.flatness_feedforward; },
                   Absent::Quiet, "feed the reference's inverse dynamics through the spring"});
  table.push_back({"torque_kp", [](O& o) -> VectorJ& { return o.collocated.torque_kp; }, Absent::Empty,
                   "joint-torque feedback gain [-]; None: none"});
  table.push_back({"torque_kd", [](O& o) -> VectorJ& { return o.collocated.torque_kd; }, Absent::Empty,
                   "joint-torque rate feedback gain [s]; given with torque_kp"});
  table.push_back({"payload_estimate", [](O& o) -> bool& { return o.collocated.payload_estimate; },
                   Absent::Quiet, "estimate a tool payload online for the feed-forward"});
  table.push_back({"payload_rate", [](O& o) -> double& { return o.collocated.payload_rate; }, Absent::Quiet,
                   "the payload estimator's bandwidth [1/s]"});
  table.push_back({"payload_max", [](O& o) -> double& { return o.collocated.payload_max; }, Absent::Quiet,
                   "the payload estimate's upper bound [kg]"});
}

}  // namespace psofnn
