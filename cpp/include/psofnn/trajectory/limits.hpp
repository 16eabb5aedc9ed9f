#pragma once
//! The joint limits a sampled reference exceeds.
#include <string>
#include <vector>

#include "psofnn/trajectory/trajectory.hpp"

namespace psofnn {

//! A joint limit a trajectory exceeds.
struct LimitViolation {
  int joint = 0;         //!< joint index (0-based)
  double time = 0.0;     //!< first sample time at which the limit is exceeded [s]
  std::string quantity;  //!< "q", "qd", "qdd" or "jerk"
  double value = 0.0;    //!< the sampled value there [rad, rad/s, rad/s^2 or rad/s^3]
  double limit = 0.0;    //!< the bound it crosses (q_min or q_max; -max or +max for the others)
};

//! Samples traj at 0, dt, 2 dt, ... and at its duration and reports, for every joint and quantity
//! (q, qd, qdd, jerk), the first sample beyond the limit, ordered by joint then quantity. A value
//! counts as beyond when it exceeds the bound by more than 1e-9 max(1, |bound|) (rounding slack).
//! limits: one per joint (infinity = unlimited); dt > 0 [s].
std::vector<LimitViolation> check_limits(const Trajectory& traj, const std::vector<JointLimits>& limits,
                                         double dt);

}  // namespace psofnn
