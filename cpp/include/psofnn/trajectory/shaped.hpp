#pragma once
//! Input shaping of a base reference: ZVD, or the extra-insensitive EI shaper.
#include <array>
#include <memory>
#include <string>

#include "psofnn/trajectory/trajectory.hpp"

namespace psofnn {

//! The three-impulse shapers. ZVD cancels the mode's residual vibration at its frequency and its
//! derivative there; EI (extra-insensitive, 5 % tolerated vibration) leaves 5 % at the design
//! frequency and none at two frequencies around it, so it keeps the vibration at most 5 % over
//! about 0.8 to 1.2 times the design frequency (ZVD: 0.86 to 1.14) at light damping.
enum class Shaper { Zvd, Ei };
inline constexpr Named<Shaper> kShaperNames[] = {{"zvd", Shaper::Zvd}, {"ei", Shaper::Ei}};
std::string to_string(Shaper shaper);
//! "zvd" or "ei"; InvalidInputError naming `where` otherwise.
Shaper shaper_from_string(const std::string& name, std::string_view where = "shaper");

//! The impulses of a shaper for a mode: amplitudes (sum 1) [-] and times [s], the first at 0.
struct ShaperImpulses {
  std::array<double, 3> amplitudes{};  //!< [-]
  std::array<double, 3> times{};       //!< [s]
};
//! frequency_hz > 0, damping_ratio in [0, 1) for ZVD, [0, 0.5) for EI.
ShaperImpulses shaper_impulses(Shaper shaper, double frequency_hz, double damping_ratio);

//! A shaped reference's spec.
struct ShapedSpec {
  static constexpr const char* kType = "shaped";  //!< the spec's name (reference.type)

  std::shared_ptr<const ReferenceSpec> base;  //!< the reference before shaping
  double frequency_hz = 0.0;                  //!< the mode's undamped natural frequency [Hz]
  double damping_ratio = 0.0;                 //!< the mode's damping ratio [-]
  Shaper shaper = Shaper::Zvd;                //!< which shaper
};

//! Input shaping of a base trajectory: its convolution with a shaper's three impulses. ZVD: amplitudes
//! 1/(1+K)^2, 2K/(1+K)^2, K^2/(1+K)^2 (K = exp(-zeta pi / sqrt(1 - zeta^2))) at 0, Td/2 and Td,
//! Td = 1 / (f sqrt(1 - zeta^2)) the damped period: it cancels the residual vibration of a mode of
//! natural frequency f and damping ratio zeta, and its first derivative with respect to f. EI: the
//! undamped EI's (1 + V)/4, (1 - V)/2, (1 + V)/4 at the same times, weighted by 1, K, K^2 and
//! normalized, V chosen so that exactly 5 % of the vibration remains at f (V = 0.05 at zeta = 0).
//! Duration = base duration + Td.
//! Shapers that may nest (one per mode): a sample of a shaped reference samples its base three
//! times, so the nesting bounds one control cycle's reference cost at 3^4 = 81 base samples.
constexpr int kMaxShapingDepth = 4;

class ShapedTrajectory final : public Trajectory {
 public:
  //! base: copied (cloned), itself shaped at most kMaxShapingDepth - 1 times; frequency_hz > 0:
  //! undamped natural frequency of the mode [Hz]; damping_ratio as shaper_impulses() takes it [-].
  ShapedTrajectory(const Trajectory& base, double frequency_hz, double damping_ratio, Shaper shaper = Shaper::Zvd);

  //! Impulse amplitudes (sum 1) [-].
  const std::array<double, 3>& amplitudes() const { return impulses_.amplitudes; }
  //! Impulse times [s].
  const std::array<double, 3>& impulse_times() const { return impulses_.times; }
  //! The trajectory before shaping.
  const Trajectory& base() const { return *base_; }
  double frequency_hz() const { return frequency_hz_; }    //!< the mode's natural frequency [Hz]
  double damping_ratio() const { return damping_ratio_; }  //!< the mode's damping ratio [-]
  Shaper shaper() const { return shaper_; }                //!< which shaper
  int depth() const { return depth_; }                     //!< shapers in this reference, itself included
  ReferenceSpec spec() const override;
  void sample(double t, TrajectorySample& out) const override;
  std::unique_ptr<Trajectory> clone() const override;

 private:
  std::unique_ptr<Trajectory> base_;
  double frequency_hz_;
  double damping_ratio_;
  Shaper shaper_;
  int depth_;
  ShaperImpulses impulses_;
};

//! The reference of a spec (make_reference of reference_spec.hpp dispatches here).
std::unique_ptr<Trajectory> make_reference(const ShapedSpec& spec);

}  // namespace psofnn
