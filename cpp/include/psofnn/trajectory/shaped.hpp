#pragma once
//! ZVD input shaping of a base reference.
#include <array>
#include <memory>
#include <string>

#include "psofnn/trajectory/trajectory.hpp"

namespace psofnn {

//! A ZVD-shaped reference's spec.
struct ShapedSpec {
  static constexpr const char* kType = "shaped";  //!< the spec's name (reference.type)

  std::shared_ptr<const ReferenceSpec> base;  //!< the reference before shaping
  double frequency_hz = 0.0;                  //!< the mode's undamped natural frequency [Hz]
  double damping_ratio = 0.0;                 //!< the mode's damping ratio [-]
};

//! ZVD input shaping of a base trajectory: the convolution of the base with three impulses of
//! amplitudes 1/(1+K)^2, 2K/(1+K)^2, K^2/(1+K)^2 (K = exp(-zeta pi / sqrt(1 - zeta^2))) at
//! 0, Td/2 and Td, Td = 1 / (f sqrt(1 - zeta^2)) the damped period. It cancels the residual
//! vibration of a mode of natural frequency f and damping ratio zeta, and its first derivative with
//! respect to f, so it tolerates a model error. Duration = base duration + Td.
//! Shapers that may nest (one per mode): a sample of a shaped reference samples its base three
//! times, so the nesting bounds one control cycle's reference cost at 3^4 = 81 base samples.
constexpr int kMaxShapingDepth = 4;

class ShapedTrajectory final : public Trajectory {
 public:
  //! base: copied (cloned), itself shaped at most kMaxShapingDepth - 1 times; frequency_hz > 0:
  //! undamped natural frequency of the mode [Hz]; damping_ratio in [0, 1) [-].
  ShapedTrajectory(const Trajectory& base, double frequency_hz, double damping_ratio);

  //! Impulse amplitudes (sum 1) [-].
  const std::array<double, 3>& amplitudes() const { return amplitudes_; }
  //! Impulse times [s].
  const std::array<double, 3>& impulse_times() const { return times_; }
  //! The trajectory before shaping.
  const Trajectory& base() const { return *base_; }
  double frequency_hz() const { return frequency_hz_; }    //!< the mode's natural frequency [Hz]
  double damping_ratio() const { return damping_ratio_; }  //!< the mode's damping ratio [-]
  int depth() const { return depth_; }                     //!< shapers in this reference, itself included
  ReferenceSpec spec() const override;
  void sample(double t, TrajectorySample& out) const override;
  std::unique_ptr<Trajectory> clone() const override;

 private:
  std::unique_ptr<Trajectory> base_;
  double frequency_hz_;
  double damping_ratio_;
  int depth_;
  std::array<double, 3> amplitudes_{};
  std::array<double, 3> times_{};
};

//! The reference of a spec (make_reference of reference_spec.hpp dispatches here).
std::unique_ptr<Trajectory> make_reference(const ShapedSpec& spec);

}  // namespace psofnn
