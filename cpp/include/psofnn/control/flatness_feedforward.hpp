#pragma once
//! The feed-forward that makes a flexible-joint arm follow a smooth reference exactly: the link
//! angle is a flat output of the joint model, so the reference's q, qd, qdd, jerk and snap give the
//! spring deflection and the motor torque that produce it.
#include "psofnn/algorithm/payload_dynamics.hpp"
#include "psofnn/trajectory/trajectory.hpp"

namespace psofnn {

//! For the link side tau_l(t) = M(q_d) qdd_d + C(q_d, qd_d) qd_d + g(q_d) (with a tool mass), a
//! flexible joint (Spong model, B thetadd + K (theta - q) + D (thetad - qd) = tau) needs the
//! deflection delta with K delta + D delta' = tau_l, taken to first order in D/K:
//!   delta = (tau_l - D tau_l' / K) / K,  delta' = (tau_l' - D tau_l'' / K) / K,  delta'' = tau_l'' / K,
//! and the motor torque tau = B (qdd_d + delta'') + K delta + D delta'. A rigid joint's rotor turns
//! with its link: tau = tau_l + B qdd_d. tau_l' and tau_l'' are central differences of tau_l along
//! the reference's Taylor polynomial through the snap (step kStep: exact for the polynomial to
//! O(kStep^2), and free of the lag a difference over past cycles would have). Allocation-free.
class FlatnessFeedforward {
 public:
  explicit FlatnessFeedforward(const RobotModel& nominal);
  int dof() const { return dynamics_.dof(); }
  //! Fills every member for the reference sample and a tool mass [kg].
  void compute(const TrajectorySample& reference, double mass);

  VectorJ link_torque;      //!< tau_l [N m]
  VectorJ deflection;       //!< delta = theta_d - q_d (0 on a rigid joint) [rad]
  VectorJ deflection_rate;  //!< delta' [rad/s]
  VectorJ motor_torque;     //!< the drive torque that realizes the reference [N m]

  //! The time step of the differences along the reference [s].
  static constexpr double kStep = 1e-3;

 private:
  PayloadDynamics dynamics_;
  JointSprings springs_;
  VectorJ q_, qd_, qdd_, before_, after_;
};

}  // namespace psofnn
