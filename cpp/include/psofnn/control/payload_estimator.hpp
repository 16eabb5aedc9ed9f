#pragma once
//! An online estimate of an unknown tool payload from the joint torques the springs measure.
#include "psofnn/algorithm/payload_dynamics.hpp"
#include "psofnn/control/controller.hpp"

namespace psofnn {

//! The link side is linear in a point mass m at the tool: tau_J = tau_0(q, qd, qdd) + m Y(q, qd, qdd)
//! (PayloadDynamics::split), where a flexible joint measures its torque through the spring,
//! tau_J = K (theta - q) + D (thetad - qd). Both sides pass the same first-order low-pass F
//! (kFilterHz): qdd is F of the difference of the measured speeds, and the measured tau_J is F[tau_J],
//! so the regression holds during a move as well as at rest and does not see its own effect on the
//! motor (with the reference's acceleration in its place, the estimate's feed-forward moves the motor
//! before the link, the spring torque rises, and the estimate chases it: unstable above a few 1/s on
//! paper3). Each cycle a normalized gradient step over the flexible joints,
//! m += a Y'(F[tau_J] - tau_0 - m Y) / (Y'Y + kRegressorFloor), a = 1 - exp(-rate dt), then the
//! projection of m onto [0, mass_max]. Where the regressor vanishes (no gravity moment) the estimate
//! holds. A non-finite measurement (a failed sensor's value) leaves the estimate and the filters
//! unchanged, so the estimate stays in [0, mass_max] whatever the sensors do.
class PayloadEstimator {
 public:
  //! rate: bandwidth [1/s] (>= 0; 0 holds the estimate); mass_max [kg] (> 0). The model must have
  //! a flexible joint (InvalidInputError otherwise).
  PayloadEstimator(const RobotModel& nominal, double rate, double mass_max);
  //! Back to zero mass; the filters start again from the next measurement.
  void reset() {
    mass_ = 0.0;
    started_ = false;
  }
  //! One update from this cycle's measurement; returns mass().
  double update(const Measurement& measured, double dt);
  double mass() const { return mass_; }  //!< the estimate [kg]
  double rate() const { return rate_; }  //!< [1/s]
  void set_rate(double rate);            //!< [1/s], finite and >= 0

  //! Regularizes the step where the regressor vanishes [(N m/kg)^2].
  static constexpr double kRegressorFloor = 1e-4;
  //! The cutoff of the filter F on both sides of the regression [Hz].
  static constexpr double kFilterHz = 10.0;

 private:
  PayloadDynamics dynamics_;
  JointSprings springs_;
  VectorJ previous_qd_, qdd_, joint_torque_, next_qdd_, next_torque_;  // F state, and its candidate update
  bool started_ = false;
  double rate_, mass_max_, mass_ = 0.0;
  double gain_dt_ = 0.0, gain_ = 0.0, filter_ = 0.0;  // a and F's coefficient for the period gain_dt_
};

}  // namespace psofnn
