#include "psofnn/algorithm/payload_dynamics.hpp"

namespace psofnn {

PayloadDynamics::PayloadDynamics(const RobotModel& nominal) : nominal_(nominal), unit_(nominal.with_tool_payload(1.0)) {
  tau.setZero(nominal.dof());
  regressor.setZero(nominal.dof());
}

const VectorJ& PayloadDynamics::inverse_dynamics(const Eigen::Ref<const VectorJ>& q,
                                                 const Eigen::Ref<const VectorJ>& qd,
                                                 const Eigen::Ref<const VectorJ>& qdd, double mass) {
  tau = nominal_.inverse_dynamics(q, qd, qdd);
  if (mass != 0.0) tau += mass * (unit_.inverse_dynamics(q, qd, qdd) - tau);
  return tau;
}

const VectorJ& PayloadDynamics::gravity_torques(const Eigen::Ref<const VectorJ>& q, double mass) {
  tau = nominal_.gravity_torques(q);
  if (mass != 0.0) tau += mass * (unit_.gravity_torques(q) - tau);
  return tau;
}

void PayloadDynamics::split(const Eigen::Ref<const VectorJ>& q, const Eigen::Ref<const VectorJ>& qd,
                            const Eigen::Ref<const VectorJ>& qdd) {
  tau = nominal_.inverse_dynamics(q, qd, qdd);
  regressor = unit_.inverse_dynamics(q, qd, qdd) - tau;
}

}  // namespace psofnn
