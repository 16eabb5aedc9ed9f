#include "psofnn/trajectory/shaped.hpp"

#include <cmath>

#include "psofnn/trajectory/reference_spec.hpp"
#include "sampling.hpp"

namespace psofnn {

using namespace trajectory_detail;

namespace {

constexpr double kPi = 3.14159265358979323846;
// EI's tolerated residual vibration at its design frequency [-], and the damping ratio up to which
// its construction holds (above it the weights below stop being positive) [-].
constexpr double kEiVibration = 0.05;
constexpr double kEiMaxDamping = 0.5;

}  // namespace

std::string to_string(Shaper shaper) { return name_of(kShaperNames, shaper); }

Shaper shaper_from_string(const std::string& name, std::string_view where) { return value_of(kShaperNames, name, where); }

ShaperImpulses shaper_impulses(Shaper shaper, double frequency_hz, double damping_ratio) {
  require(std::isfinite(frequency_hz) && frequency_hz > 0.0, "ShapedTrajectory: frequency_hz",
          "must be positive and finite [Hz]", frequency_hz);
  const double most = shaper == Shaper::Ei ? kEiMaxDamping : 1.0;
  require(std::isfinite(damping_ratio) && damping_ratio >= 0.0 && damping_ratio < most,
          "ShapedTrajectory: damping_ratio", shaper == Shaper::Ei ? "must lie in [0, 0.5) for EI" : "must lie in [0, 1)",
          damping_ratio);
  const double root = std::sqrt(1.0 - damping_ratio * damping_ratio);
  const double damped_period = 1.0 / (frequency_hz * root);
  const double k = std::exp(-damping_ratio * kPi / root);
  ShaperImpulses s;
  s.times = {0.0, 0.5 * damped_period, damped_period};
  if (shaper == Shaper::Zvd) {
    const double norm = (1.0 + k) * (1.0 + k);
    s.amplitudes = {1.0 / norm, 2.0 * k / norm, k * k / norm};
    return s;
  }
  // The undamped EI's amplitudes (1 + V)/4, (1 - V)/2, (1 + V)/4, weighted by K^i as ZV and ZVD are
  // for damping, with V chosen so that the vibration left at the design frequency is exactly
  // kEiVibration.
  const double quarter = 0.25 * kEiVibration;
  const double v = quarter * (1.0 + k) * (1.0 + k) / (k * k - quarter * (1.0 - k) * (1.0 - k));
  const std::array<double, 3> weights = {0.25 * (1.0 + v), 0.5 * (1.0 - v) * k, 0.25 * (1.0 + v) * k * k};
  const double norm = weights[0] + weights[1] + weights[2];
  s.amplitudes = {weights[0] / norm, weights[1] / norm, weights[2] / norm};
  return s;
}

ShapedTrajectory::ShapedTrajectory(const Trajectory& base, double frequency_hz, double damping_ratio, Shaper shaper)
    : frequency_hz_(frequency_hz), damping_ratio_(damping_ratio), shaper_(shaper) {
  const auto* inner = dynamic_cast<const ShapedTrajectory*>(&base);
  depth_ = inner != nullptr ? inner->depth() + 1 : 1;
  require(depth_ <= kMaxShapingDepth, "ShapedTrajectory: shapers",
          "must nest at most " + std::to_string(kMaxShapingDepth) + " deep (each triples a cycle's reference samples)",
          depth_);
  base_ = base.clone();
  impulses_ = shaper_impulses(shaper, frequency_hz, damping_ratio);
  duration_ = base_->duration() + impulses_.times[2];
  q0_ = base_->start();
  qf_ = base_->goal();
}

void ShapedTrajectory::sample(double t, TrajectorySample& out) const {
  if (sample_hold(t, duration_, q0_, qf_, out)) return;
  out.q.setZero(dof());
  set_zero_derivatives(out, dof());
  TrajectorySample delayed;  // inline storage: lives on the stack
  for (int i = 0; i < 3; ++i) {
    const double a = impulses_.amplitudes[i];
    base_->sample(t - impulses_.times[i], delayed);
    out.q += a * delayed.q;
    out.qd += a * delayed.qd;
    out.qdd += a * delayed.qdd;
    out.jerk += a * delayed.jerk;
    out.snap += a * delayed.snap;
  }
}

std::unique_ptr<Trajectory> ShapedTrajectory::clone() const {
  return std::make_unique<ShapedTrajectory>(*base_, frequency_hz_, damping_ratio_, shaper_);
}

ReferenceSpec ShapedTrajectory::spec() const {
  return ShapedSpec{std::make_shared<const ReferenceSpec>(base_->spec()), frequency_hz_, damping_ratio_, shaper_};
}

std::unique_ptr<Trajectory> make_reference(const ShapedSpec& spec) {
  require(spec.base != nullptr, "ShapedTrajectory: base", "must be given", 0.0);
  return std::make_unique<ShapedTrajectory>(*make_reference(*spec.base), spec.frequency_hz, spec.damping_ratio,
                                            spec.shaper);
}

}  // namespace psofnn
