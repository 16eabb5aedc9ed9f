#pragma once
//! The simulated encoders: noise, quantization, the measurement delay and injected faults.
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "psofnn/control/encoder_filter.hpp"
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

//! The encoders of every joint of a simulated arm, sampled once per cycle: Gaussian noise,
//! quantization, the measurement delay and the injected faults. Allocation-free after construction.
class Sensors {
 public:
  //! `flexible` per joint: a rigid joint has one encoder, read as both.
  Sensors(const SensorOptions& options, const std::vector<SensorFault>& faults, const JointFlags& flexible);
  //! Starts afresh at link angles q and motor angles theta [rad]: noise stream reseeded, stuck
  //! values cleared, the delay line filled with q and theta (the first delay_cycles readings).
  void reset(const VectorJ& q, const VectorJ& theta);
  //! The encoders' sample at t [s] of an arm at link angles q and motor angles theta [rad].
  void read(double t, const VectorJ& q, const VectorJ& theta, EncoderSample& sample);

 private:
  double quantize(double value) const;

  SensorOptions options_;
  std::vector<SensorFault> faults_;
  JointFlags flexible_;
  int n_;
  std::mt19937_64 rng_;
  // libstdc++ caches a spare normal value between calls: reset() clears it.
  std::normal_distribution<double> normal_;
  std::vector<double> stuck_values_;  // per fault: the repeated value; NaN until the fault starts
  // The delay line: per joint, the samples of the last delay_cycles cycles, delay_head_ the oldest.
  Eigen::MatrixXd delayed_q_, delayed_theta_;
  int delay_head_ = 0;
};

}  // namespace psofnn
