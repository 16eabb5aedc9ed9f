#pragma once
//! The simulated robot behind the loop: the flexible-joint plant, its encoders, the disturbances
//! and the payload schedule, as one Hardware.
#include <vector>

#include "psofnn/control/disturbances.hpp"
#include "psofnn/control/hardware.hpp"
#include "psofnn/control/plant.hpp"
#include "psofnn/control/sensors.hpp"

namespace psofnn {

//! A Plant read through simulated Sensors, driven by the command plus the disturbances, its payload
//! changed on schedule. Allocation-free after construction.
class SimulatedWorld final : public Hardware {
 public:
  //! The options are the loop config's plant, sensors, faults and disturbances; each is validated.
  SimulatedWorld(const RobotModel& model, const PlantOptions& plant, const SensorOptions& sensors,
                 const std::vector<SensorFault>& faults, const DisturbanceOptions& disturbances);

  int dof() const override { return plant_.dof(); }
  //! The plant at rest at q_start (its springs deflected under gravity), the noise streams
  //! reseeded, the delay line filled, the nominal payload back.
  void reset(const VectorJ& q_start, VectorJ& q, VectorJ& theta) override;
  //! Applies the payload changes due at t, then samples the encoders.
  void read(double t, EncoderSample& sample) noexcept override;
  //! Engages the brakes the command asks for, then advances the plant by the command plus the
  //! disturbances of t.
  HardwareStatus write(double t, double period, const HardwareCommand& command) noexcept override;
  void record(LoopLog& log, int k) noexcept override;

  Plant& plant() { return plant_; }

 private:
  Plant plant_;
  Sensors sensors_;
  DisturbanceGenerator disturbance_;
  std::vector<PayloadChange> payload_changes_;  // in time order
  std::vector<int> payload_variants_;           // the Plant variant of each
  std::size_t next_payload_ = 0;
};

}  // namespace psofnn
