#pragma once
//! An online estimate of an unknown tool payload from the joint torques the springs measure.
#include "psofnn/algorithm/payload_dynamics.hpp"
#include "psofnn/control/controller.hpp"

namespace psofnn {

//! The link side is linear in a point mass m at the tool: tau_J = tau_0(q, qd, qdd) + m Y(q, qd, qdd)
//! (PayloadDynamics::split), where a flexible joint measures its torque through the spring,
//! tau_J = K (theta - q) + D (thetad - qd). Each cycle a normalized gradient step over the flexible
//! joints, m += a Y'(tau_J - tau_0 - m Y) / (Y'Y + kRegressorFloor), a = 1 - exp(-rate dt), then the
//! projection of m onto [0, mass_max]. qdd is the reference's: the measured acceleration would be a
//! second difference of encoder noise; the error this leaves during a move averages out at a low rate.
//! Where the regressor vanishes (no gravity moment, at rest) the estimate holds. A non-finite
//! residual (a failed sensor's value) leaves it unchanged, so it stays in [0, mass_max] whatever
//! the sensors do.
class PayloadEstimator {
 public:
  //! rate: bandwidth [1/s] (>= 0; 0 holds the estimate); mass_max [kg] (> 0). The model must have
  //! a flexible joint (InvalidInputError otherwise).
  PayloadEstimator(const RobotModel& nominal, double rate, double mass_max);
  //! Back to zero mass.
  void reset() { mass_ = 0.0; }
  //! One update from this cycle's measurement and the reference acceleration [rad/s^2]; returns mass().
  double update(const Measurement& measured, const VectorJ& qdd_reference, double dt);
  double mass() const { return mass_; }  //!< the estimate [kg]
  double rate() const { return rate_; }  //!< [1/s]
  void set_rate(double rate);            //!< [1/s], finite and >= 0

  //! Regularizes the step where the regressor vanishes [(N m/kg)^2].
  static constexpr double kRegressorFloor = 1e-4;

 private:
  PayloadDynamics dynamics_;
  VectorJ stiffness_, damping_;
  double rate_, mass_max_, mass_ = 0.0;
  double gain_dt_ = 0.0, gain_ = 0.0;  // a for the period gain_dt_
};

}  // namespace psofnn
