#pragma once
//! The nominal dynamics with a point mass at the tool that can change every cycle (an estimated
//! payload): the dynamics are linear in the mass, so two workspaces give every mass exactly.
#include "psofnn/algorithm/dynamics.hpp"

namespace psofnn {

//! tau(m) = tau_0 + m (tau_1 - tau_0), tau_0 of the nominal model and tau_1 of the nominal model with
//! 1 kg at the tool point (RobotModel::with_tool_payload). At m = 0 the nominal results are returned
//! unchanged (bit for bit). Allocation-free after construction.
class PayloadDynamics {
 public:
  explicit PayloadDynamics(const RobotModel& nominal);
  int dof() const { return nominal_.dof(); }
  //! M q_dd + C q_d + g with `mass` [kg] at the tool. Fills `tau`.
  const VectorJ& inverse_dynamics(const Eigen::Ref<const VectorJ>& q, const Eigen::Ref<const VectorJ>& qd,
                                  const Eigen::Ref<const VectorJ>& qdd, double mass);
  //! g(q) with `mass` [kg] at the tool. Fills `tau`.
  const VectorJ& gravity_torques(const Eigen::Ref<const VectorJ>& q, double mass);
  //! Both parts of inverse_dynamics: `tau` the nominal torque, `regressor` the torque of 1 kg at the
  //! tool (tau_1 - tau_0) [N m/kg].
  void split(const Eigen::Ref<const VectorJ>& q, const Eigen::Ref<const VectorJ>& qd,
             const Eigen::Ref<const VectorJ>& qdd);

  VectorJ tau;        //!< the last query's torque [N m]
  VectorJ regressor;  //!< after split(): the torque per kg of payload [N m/kg]

 private:
  Dynamics nominal_, unit_;
};

}  // namespace psofnn
