#pragma once
//! The motor-side (collocated) PD with gravity and spring-deflection feed-forward that the PID and
//! the FNN controller share.
#include "psofnn/algorithm/dynamics.hpp"
#include "psofnn/control/controller.hpp"

namespace psofnn {

//! theta_ref = q_ref + (g_nom(q_ref) + tau_extra) / K for a flexible joint (q_ref for a rigid one),
//! tau = g_nom(q_ref) + tau_extra + kp (theta_ref - theta) + kd (qd_ref - thetad).
class CollocatedPd {
 public:
  CollocatedPd(const RobotModel& nominal, bool gravity_feedforward);
  int dof() const { return static_cast<int>(stiffness_.size()); }
  //! Feed-forward gravity at q_ref [N m] and the PD feedback with `extra` [N m] fed forward.
  void compute(const TrajectorySample& reference, const Measurement& measured, const VectorJ& kp,
               const VectorJ& kd, const VectorJ& extra);
  VectorJ feedforward;  //!< g_nom(q_ref) [N m] (zero without gravity feed-forward)
  VectorJ feedback;     //!< kp (theta_ref - theta) + kd (qd_ref - thetad) [N m]
  VectorJ motor_error;  //!< theta_ref - theta [rad]

 private:
  Dynamics nominal_;
  bool gravity_feedforward_;
  VectorJ stiffness_;  // 0 for rigid joints
};

}  // namespace psofnn
