#pragma once
//! The simulated encoders: noise, quantization, injected faults and the speed estimates.
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "psofnn/control/controller.hpp"
#include "psofnn/control/option_fields.hpp"

namespace psofnn {

//! Longest measurement delay SensorOptions accepts [cycles].
constexpr int kMaxSensorDelayCycles = 100;

//! Dual encoders (motor and link side) per joint; rigid joints have one, read as both.
struct SensorOptions {
  double link_noise = 0.0;            //!< Gaussian noise sigma of the link encoders [rad]
  double motor_noise = 0.0;           //!< Gaussian noise sigma of the motor encoders [rad]
  double quantization = 0.0;          //!< encoder resolution [rad per count]; 0 = continuous
  double velocity_cutoff_hz = 200.0;  //!< low-pass of the position difference giving speeds [Hz]
  std::uint64_t seed = 0;             //!< noise stream
  //! Cycles between an encoder's sample and its arrival: the loop reads the samples of that many
  //! cycles before [-], in [0, kMaxSensorDelayCycles]
  int delay_cycles = 0;

  void validate(const std::string& where = "sensors") const;
  //! The options' keys, in the order a loop config writes them (`noise`, both sigmas at once, is io's).
  static const std::vector<OptionField<SensorOptions>>& fields();
};

enum class SensorFaultKind {
  Nan,      //!< the encoder reads NaN
  Missing,  //!< no value arrives (the driver reports it)
  Stuck,    //!< the encoder repeats the value it had when the fault started, unreported
  Jump,     //!< the encoder's reading steps by `offset`, unreported (a slipped code wheel, a bit error)
  Drift,    //!< the encoder's reading drifts away at `rate` from the fault's start, unreported
};
inline constexpr Named<SensorFaultKind> kSensorFaultKindNames[] = {
    {"sensor_nan", SensorFaultKind::Nan},     {"sensor_missing", SensorFaultKind::Missing},
    {"sensor_stuck", SensorFaultKind::Stuck}, {"sensor_jump", SensorFaultKind::Jump},
    {"sensor_drift", SensorFaultKind::Drift}};

//! An injected encoder failure, for testing the loop's safety logic. A rigid joint has one
//! encoder: either side's fault hits it.
struct SensorFault {
  SensorFaultKind kind = SensorFaultKind::Nan;
  bool motor_side = false; //!< the motor encoder instead of the link encoder
  int joint = 0;           //!< joint index
  double start = 0.0;      //!< [s]
  double stop = std::numeric_limits<double>::infinity();  //!< [s]
  double offset = 0.0;     //!< sensor_jump: the step added to the reading [rad], nonzero
  double rate = 0.0;       //!< sensor_drift: the reading's drift [rad/s], nonzero

  void validate(int dof, const std::string& where) const;
};

//! Largest |offset| of a sensor_jump [rad] and |rate| of a sensor_drift [rad/s].
inline constexpr double kMaxSensorFaultMagnitude = 1e3;

//! One cycle's encoder readings, as the loop's safety layer sees them.
struct EncoderReading {
  Measurement measured;      //!< encoder angles [rad] and speed estimates [rad/s]
  JointFlags link_ok;        //!< the link encoder's value arrived
  JointFlags motor_ok;       //!< the motor encoder's value arrived
  JointCounts frozen_q;      //!< cycles the link encoder has repeated its value [-]
  JointCounts frozen_theta;  //!< cycles the motor encoder has repeated its value [-]
};

//! The encoders of every joint, read once per cycle: Gaussian noise, quantization, the measurement
//! delay, the injected faults and low-passed speed estimates. Allocation-free after construction.
class Sensors {
 public:
  //! `flexible` per joint: a rigid joint has one encoder, read as both.
  Sensors(const SensorOptions& options, const std::vector<SensorFault>& faults, const JointFlags& flexible,
          double period);
  //! Starts afresh at link angles q and motor angles theta [rad], at rest: noise stream reseeded,
  //! speed filter and stuck values cleared, the delay line filled with q and theta (the first
  //! delay_cycles readings).
  void reset(const VectorJ& q, const VectorJ& theta);
  //! Reads the encoders at t [s] of a plant at link angles q and motor angles theta [rad]. A value
  //! that did not arrive holds `last_valid`'s, with speed 0. Returns the cycle's SensorNan and
  //! SensorMissing bits.
  std::int32_t read(double t, const VectorJ& q, const VectorJ& theta, const Measurement& last_valid);

  //! This cycle's readings; the safety supervisor replaces the values it distrusts.
  EncoderReading reading;

 private:
  std::int32_t read_encoders(double t, const VectorJ& q, const VectorJ& theta);
  void estimate_speeds(const Measurement& last_valid);
  double quantize(double value) const;

  SensorOptions options_;
  std::vector<SensorFault> faults_;
  JointFlags flexible_;
  int n_;
  double period_;
  double velocity_filter_;  // low-pass coefficient of the speeds, 1 - exp(-2 pi fc period)
  std::mt19937_64 rng_;
  // libstdc++ caches a spare normal value between calls: reset() clears it.
  std::normal_distribution<double> normal_;
  std::vector<double> stuck_values_;  // per fault: the repeated value; NaN until the fault starts
  // The delay line: per joint, the samples of the last delay_cycles cycles, delay_head_ the oldest.
  Eigen::MatrixXd delayed_q_, delayed_theta_;
  int delay_head_ = 0;
  VectorJ previous_q_, previous_theta_;
  JointFlags has_previous_q_, has_previous_theta_;  // the speed filter has a previous value
};

}  // namespace psofnn
