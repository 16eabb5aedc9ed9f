#include "psofnn/trajectory/quintic.hpp"

#include "psofnn/trajectory/reference_spec.hpp"
#include "sampling.hpp"

namespace psofnn {

using namespace trajectory_detail;

QuinticTrajectory::QuinticTrajectory(const Eigen::Ref<const Eigen::VectorXd>& q0,
                                     const Eigen::Ref<const Eigen::VectorXd>& qf, double duration) {
  q0_ = joint_vector(q0, "QuinticTrajectory: q0");
  qf_ = joint_vector(qf, "QuinticTrajectory: qf");
  duration_ = duration;
  require_size(qf.size(), q0.size(), "QuinticTrajectory: qf (same size as q0)");
  check_duration(duration, "QuinticTrajectory");
}

void QuinticTrajectory::sample(double t, TrajectorySample& out) const {
  if (sample_hold(t, duration_, q0_, qf_, out)) return;
  const double s = t / duration_;
  const double inv_t = 1.0 / duration_;
  const double shape = s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
  const double r = 1.0 - s;  // factored forms keep the relative precision near both ends
  const double shape_d = 30.0 * s * s * r * r * inv_t;
  const double shape_dd = 60.0 * s * r * (r - s) * inv_t * inv_t;
  const double shape_ddd = 60.0 * (1.0 + s * (-6.0 + 6.0 * s)) * inv_t * inv_t * inv_t;
  out.q = q0_ + shape * (qf_ - q0_);
  out.qd = shape_d * (qf_ - q0_);
  out.qdd = shape_dd * (qf_ - q0_);
  out.jerk = shape_ddd * (qf_ - q0_);
  out.snap = (360.0 * (2.0 * s - 1.0) * inv_t * inv_t * inv_t * inv_t) * (qf_ - q0_);
}

std::unique_ptr<Trajectory> QuinticTrajectory::clone() const {
  return std::make_unique<QuinticTrajectory>(*this);
}

ReferenceSpec QuinticTrajectory::spec() const { return QuinticSpec{q0_, qf_, duration_}; }

std::unique_ptr<Trajectory> make_reference(const QuinticSpec& spec) {
  return std::make_unique<QuinticTrajectory>(spec.q0, spec.qf, spec.duration);
}

}  // namespace psofnn
