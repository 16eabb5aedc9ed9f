#include "psofnn/control/disturbances.hpp"

#include <cmath>

#include "loop_detail.hpp"

namespace psofnn {

using control_detail::active;
using control_detail::indexed;

void TorqueDisturbance::validate(int dof, const std::string& where) const {
  require_finite(amplitude, where + ".amplitude");
  require_nonnegative(frequency_hz, where + ".frequency_hz");
  require_finite(phase, where + ".phase");
  require(kind != DisturbanceKind::Noise || amplitude >= 0.0, where + ".amplitude",
          "must be >= 0 for noise (it is the sigma)", amplitude);
  control_detail::require_joint(joint, dof, true, where);
  control_detail::require_window(start, stop, where);
}

void DisturbanceOptions::validate(int dof, const std::string& where) const {
  for (std::size_t i = 0; i < torques.size(); ++i) torques[i].validate(dof, indexed(where + ".torques", i));
  for (std::size_t i = 0; i < payload_changes.size(); ++i) {
    const std::string w = indexed(where + ".payload_changes", i);
    require_finite(payload_changes[i].time, w + ".time");
    require_nonnegative(payload_changes[i].mass, w + ".mass");
  }
}

DisturbanceGenerator::DisturbanceGenerator(const std::vector<TorqueDisturbance>& torques, std::uint64_t seed, int dof)
    : torques_(torques), seed_(seed), n_(dof) {
  motor_.setZero(n_);
  link_.setZero(n_);
}

void DisturbanceGenerator::reset() {
  rng_.seed(seed_);
  normal_.reset();
}

void DisturbanceGenerator::sample(double t) {
  motor_.setZero();
  link_.setZero();
  for (const TorqueDisturbance& d : torques_) {
    if (!active(t, d.start, d.stop)) continue;
    VectorJ& target = d.side == DisturbanceSide::Motor ? motor_ : link_;
    const int first = d.joint < 0 ? 0 : d.joint;
    const int last = d.joint < 0 ? n_ : d.joint + 1;
    // One sin() per disturbance, not per joint.
    const double sine =
        d.kind == DisturbanceKind::Sine ? d.amplitude * std::sin(2.0 * M_PI * d.frequency_hz * t + d.phase) : 0.0;
    for (int j = first; j < last; ++j) {
      switch (d.kind) {
        case DisturbanceKind::Sine: target[j] += sine; break;
        case DisturbanceKind::Step: target[j] += d.amplitude; break;
        case DisturbanceKind::Noise: target[j] += d.amplitude * normal_(rng_); break;
      }
    }
  }
}

}  // namespace psofnn
