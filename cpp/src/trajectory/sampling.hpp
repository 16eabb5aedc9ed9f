#pragma once
// Checks and sample writes shared by the trajectory types (private to the trajectory layer).
#include <cmath>
#include <string>

#include "psofnn/trajectory/trajectory.hpp"

namespace psofnn::trajectory_detail {

// Start and goal of a joint-space move: 1..kMaxDof finite values of matching size.
inline VectorJ joint_vector(const Eigen::Ref<const Eigen::VectorXd>& values, const std::string& where) {
  require(values.size() >= 1 && values.size() <= kMaxDof, where,
          "needs between 1 and " + std::to_string(kMaxDof) + " joint values",
          static_cast<double>(values.size()));
  require_finite(values, where);
  return values;
}

inline void check_duration(double duration, const std::string& where) {
  require(std::isfinite(duration) && duration > 0.0, where, "duration must be positive and finite [s]",
          duration);
}

inline void set_zero_derivatives(TrajectorySample& out, int dof) {
  out.qd.setZero(dof);
  out.qdd.setZero(dof);
  out.jerk.setZero(dof);
  out.snap.setZero(dof);
}

// Writes the held end point outside (0, duration); returns whether t lies there.
inline bool sample_hold(double t, double duration, const VectorJ& q0, const VectorJ& qf,
                 TrajectorySample& out) {
  if (std::isnan(t)) throw InvalidInputError("Trajectory::sample: time must not be NaN");
  if (t > 0.0 && t < duration) return false;
  out.q = t <= 0.0 ? q0 : qf;
  set_zero_derivatives(out, static_cast<int>(q0.size()));
  return true;
}

inline void resize_sample(TrajectorySample& out, int dof) {
  out.q.resize(dof);
  out.qd.resize(dof);
  out.qdd.resize(dof);
  out.jerk.resize(dof);
  out.snap.resize(dof);
}

}  // namespace psofnn::trajectory_detail
