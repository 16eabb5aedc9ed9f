#pragma once
//! The minimum-jerk quintic point-to-point move.
#include <memory>
#include <string>

#include "psofnn/trajectory/trajectory.hpp"

namespace psofnn {

//! A quintic move's spec.
struct QuinticSpec {
  static constexpr const char* kType = "quintic";  //!< the spec's name (a loop config's reference.type)

  Eigen::VectorXd q0;     //!< start [rad or m]
  Eigen::VectorXd qf;     //!< goal [rad or m]
  double duration = 0.0;  //!< [s]
};

//! Quintic point-to-point move per joint: q = q0 + (qf - q0)(10s^3 - 15s^4 + 6s^5), s = t/T, so the
//! velocity and the acceleration are zero at both ends.
class QuinticTrajectory final : public Trajectory {
 public:
  //! q0, qf: start and goal [rad or m], 1..kMaxDof values; duration > 0 [s].
  QuinticTrajectory(const Eigen::Ref<const Eigen::VectorXd>& q0,
                    const Eigen::Ref<const Eigen::VectorXd>& qf, double duration);
  ReferenceSpec spec() const override;
  void sample(double t, TrajectorySample& out) const override;
  std::unique_ptr<Trajectory> clone() const override;
};

//! The reference of a spec (make_reference of reference_spec.hpp dispatches here).
std::unique_ptr<Trajectory> make_reference(const QuinticSpec& spec);

}  // namespace psofnn
