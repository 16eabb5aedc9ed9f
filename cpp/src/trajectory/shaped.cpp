#include "psofnn/trajectory/shaped.hpp"

#include <cmath>

#include "psofnn/trajectory/reference_spec.hpp"
#include "sampling.hpp"

namespace psofnn {

using namespace trajectory_detail;

namespace {

constexpr double kPi = 3.14159265358979323846;

}  // namespace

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
    out.snap += amplitudes_[i] * delayed.snap;
  }
}

std::unique_ptr<Trajectory> ShapedTrajectory::clone() const {
  return std::make_unique<ShapedTrajectory>(*base_, frequency_hz_, damping_ratio_);
}

ReferenceSpec ShapedTrajectory::spec() const {
  return ShapedSpec{std::make_shared<const ReferenceSpec>(base_->spec()), frequency_hz_, damping_ratio_};
}

std::unique_ptr<Trajectory> make_reference(const ShapedSpec& spec) {
  require(spec.base != nullptr, "ShapedTrajectory: base", "must be given", 0.0);
  return std::make_unique<ShapedTrajectory>(*make_reference(*spec.base), spec.frequency_hz, spec.damping_ratio);
}

}  // namespace psofnn
