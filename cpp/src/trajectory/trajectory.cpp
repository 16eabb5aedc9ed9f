#include "psofnn/trajectory/trajectory.hpp"

#include <cmath>

#include "sampling.hpp"

namespace psofnn {

using namespace trajectory_detail;

namespace {

constexpr double kPi = 3.14159265358979323846;

}  // namespace

void Trajectory::set_interior(const Eigen::Ref<const Eigen::MatrixXd>& interior) {
  require_size(interior.rows(), 0, "set_interior: rows (this reference has no interior points)");
}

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
}

std::unique_ptr<Trajectory> QuinticTrajectory::clone() const {
  return std::make_unique<QuinticTrajectory>(*this);
}

// ---------------------------------------------------------------------------------------------
ShapedTrajectory::ShapedTrajectory(const Trajectory& base, double frequency_hz, double damping_ratio)
    : frequency_hz_(frequency_hz), damping_ratio_(damping_ratio) {
  const auto* inner = dynamic_cast<const ShapedTrajectory*>(&base);
  depth_ = inner != nullptr ? inner->depth() + 1 : 1;
  require(depth_ <= kMaxShapingDepth, "ShapedTrajectory: shapers",
          "must nest at most " + std::to_string(kMaxShapingDepth) + " deep (each triples a cycle's reference samples)",
          depth_);
  base_ = base.clone();
  require(std::isfinite(frequency_hz) && frequency_hz > 0.0, "ShapedTrajectory: frequency_hz",
          "must be positive and finite [Hz]", frequency_hz);
  require(std::isfinite(damping_ratio) && damping_ratio >= 0.0 && damping_ratio < 1.0,
          "ShapedTrajectory: damping_ratio", "must lie in [0, 1)", damping_ratio);
  const double root = std::sqrt(1.0 - damping_ratio * damping_ratio);
  const double k = std::exp(-damping_ratio * kPi / root);
  const double norm = (1.0 + k) * (1.0 + k);
  amplitudes_ = {1.0 / norm, 2.0 * k / norm, k * k / norm};
  const double damped_period = 1.0 / (frequency_hz * root);
  times_ = {0.0, 0.5 * damped_period, damped_period};
  duration_ = base_->duration() + damped_period;
  q0_ = base_->start();
  qf_ = base_->goal();
}

void ShapedTrajectory::sample(double t, TrajectorySample& out) const {
  if (sample_hold(t, duration_, q0_, qf_, out)) return;
  out.q.setZero(dof());
  set_zero_derivatives(out, dof());
  TrajectorySample delayed;  // inline storage: lives on the stack
  for (int i = 0; i < 3; ++i) {
    base_->sample(t - times_[i], delayed);
    out.q += amplitudes_[i] * delayed.q;
    out.qd += amplitudes_[i] * delayed.qd;
    out.qdd += amplitudes_[i] * delayed.qdd;
    out.jerk += amplitudes_[i] * delayed.jerk;
  }
}

std::unique_ptr<Trajectory> ShapedTrajectory::clone() const {
  return std::make_unique<ShapedTrajectory>(*base_, frequency_hz_, damping_ratio_);
}

}  // namespace psofnn
