#pragma once
//! The loop's side of the encoders: what arrived from the robot, which values are usable, and
//! the speed estimates.
#include <cstdint>

#include "psofnn/control/controller.hpp"

namespace psofnn {

//! What a robot's encoders deliver in one cycle, before any check.
struct EncoderSample {
  VectorJ q;                 //!< link encoder angles [rad]
  VectorJ theta;             //!< motor encoder angles [rad]; a rigid joint's is not read
  JointFlags link_arrived;   //!< the link encoder's value arrived
  JointFlags motor_arrived;  //!< the motor encoder's value arrived; a rigid joint's is not read

  //! Sized for n joints, every value 0 and arrived.
  explicit EncoderSample(int n = 0);
};

//! One cycle's encoder readings, as the loop's safety layer sees them.
struct EncoderReading {
  Measurement measured;      //!< encoder angles [rad] and speed estimates [rad/s]
  JointFlags link_ok;        //!< the link encoder's value arrived, finite
  JointFlags motor_ok;       //!< the motor encoder's value arrived, finite
  JointCounts frozen_q;      //!< cycles the link encoder has repeated its value [-]
  JointCounts frozen_theta;  //!< cycles the motor encoder has repeated its value [-]
};

//! Turns each cycle's EncoderSample into an EncoderReading: a value that did not arrive is
//! SensorMissing and a non-finite one SensorNan (neither is usable); a rigid joint's one encoder
//! reads as both; repeated values are counted; speeds are low-passed differences of consecutive
//! usable values. Allocation-free after construction.
class EncoderFilter {
 public:
  //! `flexible` per joint; `velocity_cutoff_hz` [Hz] and `period` [s] set the speed filter.
  EncoderFilter(const JointFlags& flexible, double velocity_cutoff_hz, double period);
  //! Starts afresh at link angles q and motor angles theta [rad], at rest.
  void reset(const VectorJ& q, const VectorJ& theta);
  //! This cycle's reading from `sample`; a value that is not usable holds `last_valid`'s, with
  //! speed 0. Returns the cycle's SensorNan and SensorMissing bits.
  std::int32_t read(const EncoderSample& sample, const Measurement& last_valid);

  //! This cycle's reading; the safety supervisor replaces the values it distrusts.
  EncoderReading reading;

 private:
  void estimate_speeds(const Measurement& last_valid);

  JointFlags flexible_;
  int n_;
  double period_;
  double velocity_filter_;  // low-pass coefficient of the speeds, 1 - exp(-2 pi fc period)
  VectorJ previous_q_, previous_theta_;
  JointFlags has_previous_q_, has_previous_theta_;  // the speed filter has a previous value
};

}  // namespace psofnn
