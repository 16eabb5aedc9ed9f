#pragma once
//! The PID controller: motor-side P and D, link-side I, and an optional link-side PD.
#include <memory>
#include <string>
#include <vector>

#include "psofnn/control/collocated_pd.hpp"
#include "psofnn/control/controller.hpp"
#include "psofnn/control/option_fields.hpp"

namespace psofnn {

//! PID gains and options; vectors hold one value per joint.
struct PidOptions {
  static constexpr const char* kType = "pid";  //!< the spec's name (a loop config's controller.type)

  VectorJ kp;  //!< motor-side proportional gain [N m/rad]
  VectorJ ki;  //!< integral gain on the link-side error [N m/(rad s)]
  VectorJ kd;  //!< motor-side derivative gain [N m s/rad]
  //! Link-side proportional gain on q_ref - q [N m/rad]; empty (with link_kd): no link-side PD.
  VectorJ link_kp;
  VectorJ link_kd;  //!< link-side derivative gain on qd_ref - qd [N m s/rad]; empty with link_kp
  double derivative_cutoff_hz = 100.0;  //!< first-order filter on the error derivative [Hz]
  bool gravity_feedforward = true;      //!< add g_nom(q_ref) and its spring deflection
  CollocatedOptions collocated;  //!< flatness feed-forward, joint-torque feedback, payload estimate

  //! Throws InvalidInputError naming where + ".<key>" unless the options suit the nominal model.
  void validate(const RobotModel& nominal, const std::string& where = "controller") const;
  //! Whether the link-side PD is configured (then it is part of the parameters).
  bool link_feedback() const { return link_kp.size() > 0; }
  //! The options' keys, in the order a loop config writes them.
  static const std::vector<OptionField<PidOptions>>& fields();
};

//! Per joint: tau = g_nom(q_ref) + kp e_m + kd D[e_m] + ki integral(q_ref - q) dt
//!                  [+ link_kp (q_ref - q) + link_kd (qd_ref - qd)], where
//! e_m = theta_ref - theta is the motor-side error (theta_ref = q_ref + g_nom(q_ref)/K on a
//! flexible joint, q_ref and theta = q on a rigid one) and D[.] the backward difference of e_m
//! through a first-order low-pass. Anti-windup by conditional integration: the integrator stops
//! while the output is saturated at tau_max and the error would drive it further out.
//! The optional link-side PD sees what the FNN controller sees (link-side error and rate).
//! options.collocated adds what CollocatedPd describes (with the flatness feed-forward, the
//! feed-forward above is the motor torque of the reference's whole dynamics).
//! parameters(): kp[0..n), ki[0..n), kd[0..n), then link_kp, link_kd when configured, then
//! CollocatedPd's (torque_kp, torque_kd, payload_rate) when configured.
class Pid final : public Controller {
 public:
  Pid(const RobotModel& nominal, const PidOptions& options);
  int dof() const override { return n_; }
  void reset() override;
  const VectorJ& compute(const TrajectorySample& reference, const Measurement& measured, double dt) override;
  const Eigen::VectorXd& parameters() const override { return parameters_; }
  void set_parameters(const Eigen::Ref<const Eigen::VectorXd>& p) override;
  std::vector<ParameterBlock> parameter_blocks() const override;
  ControllerSpec spec() const override;
  std::unique_ptr<Controller> clone() const override { return std::make_unique<Pid>(*this); }
  const PidOptions& options() const { return options_; }
  //! The payload estimate [kg] (0 without an estimator).
  double payload() const { return pd_.payload(); }

 private:
  // Entries of parameters() before CollocatedPd's.
  int gains() const { return (options_.link_feedback() ? 5 : 3) * n_; }

  int n_;
  PidOptions options_;
  Eigen::VectorXd parameters_;
  CollocatedPd pd_;
  VectorJ tau_max_, zero_, integral_, derivative_, previous_error_, tau_;
  bool first_ = true;
  double filter_dt_ = 0.0, filter_a_ = 0.0;  // derivative filter coefficient for the period filter_dt_
};

//! The controller of a spec (make_controller of controller_spec.hpp dispatches here).
std::unique_ptr<Controller> make_controller(const PidOptions& options, const RobotModel& nominal);

}  // namespace psofnn
