#pragma once
//! Computed-torque control on the nominal model, through the motor when the joints are flexible.
#include <memory>
#include <string>
#include <vector>

#include "psofnn/algorithm/dynamics.hpp"
#include "psofnn/control/controller.hpp"
#include "psofnn/control/option_fields.hpp"

namespace psofnn {

//! Computed-torque gains; vectors hold one value per joint.
struct ComputedTorqueOptions {
  static constexpr const char* kType = "computed_torque";  //!< the spec's name (controller.type)

  VectorJ kp;        //!< outer-loop stiffness [1/s^2]
  VectorJ kd;        //!< outer-loop damping [1/s]
  VectorJ motor_kp;  //!< motor-side PD for flexible joints [N m/rad] (required then; dropped when rigid)
  VectorJ motor_kd;  //!< [N m s/rad] (as motor_kp)

  //! Throws InvalidInputError naming where + ".<key>" unless the options suit the nominal model.
  void validate(const RobotModel& nominal, const std::string& where = "controller") const;
  //! The options' keys, in the order a loop config writes them.
  static const std::vector<OptionField<ComputedTorqueOptions>>& fields();
};

//! tau_l = M_nom(q) (qdd_ref + kd (qd_ref - qd) + kp (q_ref - q)) + C_nom(q, qd) qd + g_nom(q) on the
//! link side. Rigid joints apply tau_l. Flexible joints apply it through the motor with the spring
//! fed forward, tau = tau_l + B qdd_ref + motor_kp (theta_ref - theta) + motor_kd (qd_ref - thetad),
//! theta_ref = q_ref + tau_l / K: the approximation neglects the spring dynamics (the link follows
//! the motor quasi-statically), which holds well below the joint's elastic mode.
//! parameters(): kp, kd, then motor_kp, motor_kd when the nominal model is flexible.
class ComputedTorque final : public GainController<ComputedTorqueOptions> {
 public:
  ComputedTorque(const RobotModel& nominal, const ComputedTorqueOptions& options);
  void reset() override {}
  const VectorJ& compute(const TrajectorySample& reference, const Measurement& measured, double dt) override;
  ControllerSpec spec() const override;
  std::unique_ptr<Controller> clone() const override { return std::make_unique<ComputedTorque>(*this); }

 private:
  Dynamics nominal_;
  VectorJ stiffness_, rotor_, tau_max_, qdd_, tau_;
};

//! The controller of a spec (make_controller of controller_spec.hpp dispatches here).
std::unique_ptr<Controller> make_controller(const ComputedTorqueOptions& options, const RobotModel& nominal);

}  // namespace psofnn
