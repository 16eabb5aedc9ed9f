#pragma once
//! Joint torque disturbances and payload changes, and the generator of each cycle's torques.
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "psofnn/common.hpp"

namespace psofnn {

enum class DisturbanceKind { Sine, Step, Noise };
inline constexpr Named<DisturbanceKind> kDisturbanceKindNames[] = {
    {"sine", DisturbanceKind::Sine}, {"step", DisturbanceKind::Step}, {"noise", DisturbanceKind::Noise}};
enum class DisturbanceSide { Motor, Link };
inline constexpr Named<DisturbanceSide> kDisturbanceSideNames[] = {{"motor", DisturbanceSide::Motor},
                                                                   {"link", DisturbanceSide::Link}};

//! One joint torque disturbance, active for start <= t < stop.
struct TorqueDisturbance {
  DisturbanceKind kind = DisturbanceKind::Sine;
  double amplitude = 0.0;     //!< sine amplitude, step value or noise sigma [N m]
  double frequency_hz = 0.0;  //!< sine frequency [Hz]
  double phase = 0.0;         //!< sine phase [rad]
  int joint = -1;             //!< joint index; -1 = every joint
  double start = 0.0;         //!< [s]
  double stop = std::numeric_limits<double>::infinity();  //!< [s]
  DisturbanceSide side = DisturbanceSide::Motor;  //!< added to the actuator torque or on the link

  void validate(int dof, const std::string& where) const;
};

//! The tool payload becomes `mass` [kg] from `time` [s] on.
struct PayloadChange {
  double time = 0.0;  //!< [s]
  double mass = 0.0;  //!< [kg]
};

struct DisturbanceOptions {
  std::vector<TorqueDisturbance> torques;       //!< summed each cycle (zero-order hold)
  std::vector<PayloadChange> payload_changes;   //!< applied in time order
  std::uint64_t seed = 0;                       //!< noise disturbances' stream

  void validate(int dof, const std::string& where = "disturbances") const;
};

//! The disturbance torques of each cycle (zero-order hold), with one noise stream.
//! Allocation-free after construction.
class DisturbanceGenerator {
 public:
  DisturbanceGenerator(const std::vector<TorqueDisturbance>& torques, std::uint64_t seed, int dof);
  //! Reseeds the noise stream: a run after reset() equals the first.
  void reset();
  //! Sets motor() and link() to the sum of the disturbances active at t [s].
  void sample(double t);
  const VectorJ& motor() const { return motor_; }  //!< added to the actuator torques [N m]
  const VectorJ& link() const { return link_; }    //!< acting on the links [N m]

 private:
  std::vector<TorqueDisturbance> torques_;
  std::uint64_t seed_;
  int n_;
  std::mt19937_64 rng_;
  // libstdc++ caches a spare normal value between calls: reset() clears it.
  std::normal_distribution<double> normal_;
  VectorJ motor_, link_;
};

}  // namespace psofnn
