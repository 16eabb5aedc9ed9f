#pragma once
// What the controllers' sources share.
#include <cmath>
#include <string>

#include "psofnn/common.hpp"

namespace psofnn::controller_detail {

inline void require_gains(const VectorJ& gains, int n, const std::string& where) {
  require_nonnegative_joints(gains, n, where, false);
}

inline VectorJ saturate(const VectorJ& tau, const VectorJ& limit) { return tau.cwiseMin(limit).cwiseMax(-limit); }

// The integral term ki * integral added to the rest of a joint's command `fixed`, by conditional
// integration: integrate unless saturated and the error pushes further out.
inline double integral_term(double fixed, double ki, double limit, double error, double dt, double& integral) {
  const double trial = fixed + ki * (integral + error * dt);
  const bool winding = std::abs(trial) > limit && error * trial > 0.0;
  if (!winding) integral += error * dt;
  return ki * integral;
}

}  // namespace psofnn::controller_detail
