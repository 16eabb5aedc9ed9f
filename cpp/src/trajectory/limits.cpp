#include "psofnn/trajectory/limits.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

namespace psofnn {

std::vector<LimitViolation> check_limits(const Trajectory& traj, const std::vector<JointLimits>& limits,
                                         double dt) {
  const int n = traj.dof();
  require(std::isfinite(dt) && dt > 0.0, "check_limits: dt", "must be positive and finite [s]", dt);
  require_size(static_cast<Eigen::Index>(limits.size()), n, "check_limits: limits (one per joint)");
  for (int i = 0; i < n; ++i) limits[i].validate("check_limits: limits[" + std::to_string(i) + "]");

  static const char* const kQuantities[4] = {"q", "qd", "qdd", "jerk"};
  std::vector<std::optional<LimitViolation>> first(4 * n);
  const auto record = [&](int joint, int quantity, double time, double value, double bound,
                          bool exceeded) {
    auto& slot = first[4 * joint + quantity];
    if (!slot && exceeded) slot = LimitViolation{joint, time, kQuantities[quantity], value, bound};
  };
  // Symmetric limits are magnitudes: the bound crossed carries the sign of the value.
  const auto record_magnitude = [&](int joint, int quantity, double time, double value,
                                    double max) {
    record(joint, quantity, time, value, std::copysign(max, value), JointLimits::magnitude_beyond(value, max));
  };
  const double duration = traj.duration();
  const auto steps = static_cast<long long>(std::floor(duration / dt));
  TrajectorySample s;
  for (long long k = 0; k <= steps + 1; ++k) {
    const double t = std::min(static_cast<double>(k) * dt, duration);
    traj.sample(t, s);
    for (int i = 0; i < n; ++i) {
      const JointLimits& lim = limits[i];
      record(i, 0, t, s.q[i], s.q[i] > lim.q_max ? lim.q_max : lim.q_min, lim.position_beyond(s.q[i]));
      record_magnitude(i, 1, t, s.qd[i], lim.qd_max);
      record_magnitude(i, 2, t, s.qdd[i], lim.qdd_max);
      record_magnitude(i, 3, t, s.jerk[i], lim.jerk_max);
    }
  }
  std::vector<LimitViolation> violations;
  for (auto& slot : first) {
    if (slot) violations.push_back(std::move(*slot));
  }
  return violations;
}

}  // namespace psofnn
