// The simulated encoders' measurement delay (a delay line that shifts every reading by whole
// cycles), and the loop's side of the encoders (EncoderFilter: what is usable, the speeds).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "psofnn/control/encoder_filter.hpp"
#include "psofnn/control/sensors.hpp"
#include "robots.hpp"
#include "support.hpp"

namespace psofnn {
namespace {

constexpr double kPeriod = 1e-3;

// A made-up motion of a flexible joint 0 and a rigid joint 1 at cycle k [rad].
VectorJ link_angles(int k) { return testing::vec({0.3 + 0.2 * std::sin(7.0 * k * kPeriod), -0.4 + 0.5 * k * kPeriod}); }
VectorJ motor_angles(int k) {
  VectorJ theta = link_angles(k);
  theta[0] += 0.01 * std::cos(31.0 * k * kPeriod);  // the spring's deflection
  return theta;
}

SensorOptions noisy_quantized() {
  SensorOptions o;
  o.link_noise = 1e-3;
  o.motor_noise = 2e-3;
  o.quantization = 1e-4;
  o.seed = 3;
  return o;
}

JointFlags flexible_first() {
  JointFlags flexible(2);
  flexible << true, false;
  return flexible;
}

// Every sample of `sensors` over `cycles` cycles from reset() at the motion's start.
std::vector<EncoderSample> readings(Sensors& sensors, int cycles) {
  sensors.reset(link_angles(0), motor_angles(0));
  std::vector<EncoderSample> out(cycles, EncoderSample(2));
  for (int k = 0; k < cycles; ++k) sensors.read(k * kPeriod, link_angles(k), motor_angles(k), out[k]);
  return out;
}

TEST(Sensors, ADelayedReadingIsTheUndelayedOneOfDelayCyclesBefore) {
  constexpr int kDelay = 3;
  SensorOptions late_options = noisy_quantized();
  late_options.delay_cycles = kDelay;
  Sensors now(noisy_quantized(), {}, flexible_first()), late(late_options, {}, flexible_first());
  const std::vector<EncoderSample> undelayed = readings(now, 60), delayed = readings(late, 60);
  for (int k = 0; k < 60; ++k) {
    SCOPED_TRACE(k);
    if (k < kDelay) {  // nothing sampled has arrived yet: the angles reset() was given
      EXPECT_EQ(delayed[k].q, link_angles(0));
      EXPECT_EQ(delayed[k].theta[0], motor_angles(0)[0]);
      EXPECT_EQ(delayed[k].theta[1], delayed[k].q[1]);  // the rigid joint's one encoder
    } else {  // bit for bit, noise and quantization included
      EXPECT_EQ(delayed[k].q, undelayed[k - kDelay].q);
      EXPECT_EQ(delayed[k].theta, undelayed[k - kDelay].theta);
    }
  }
  EXPECT_NE(delayed[30].q, undelayed[30].q);
}

TEST(Sensors, TheDelayLineIsClearedByResetAndAllocatesNothing) {
  SensorOptions o = noisy_quantized();
  o.delay_cycles = 5;
  Sensors sensors(o, {}, flexible_first());
  const std::vector<EncoderSample> first = readings(sensors, 40);
  EncoderSample sample(2);
  testing::AllocationCounter counter;
  sensors.reset(link_angles(0), motor_angles(0));
  for (int k = 0; k < 40; ++k) sensors.read(k * kPeriod, link_angles(k), motor_angles(k), sample);
  EXPECT_EQ(counter.count(), 0u);
  const std::vector<EncoderSample> second = readings(sensors, 40);
  for (int k = 0; k < 40; ++k) {
    EXPECT_EQ(second[k].q, first[k].q) << k;
    EXPECT_EQ(second[k].theta, first[k].theta) << k;
  }
}

TEST(Sensors, ADelayOutsideItsBoundsIsRefusedNamingTheKeyAndValue) {
  for (const int cycles : {-1, kMaxSensorDelayCycles + 1}) {
    SensorOptions o;
    o.delay_cycles = cycles;
    testing::expect_invalid([&] { Sensors(o, {}, flexible_first()); },
                            "sensors.delay_cycles: must be in [0, 100] cycles, got " + std::to_string(cycles));
  }
  SensorOptions longest;
  longest.delay_cycles = kMaxSensorDelayCycles;
  EXPECT_NO_THROW(longest.validate());
}

// ---- EncoderFilter ------------------------------------------------------------------------------

constexpr std::int32_t bit(FaultCode code) { return static_cast<std::int32_t>(code); }

Measurement held(double q, double theta) {
  Measurement m;
  m.q = testing::vec({q, q});
  m.theta = testing::vec({theta, q});
  m.qd = m.thetad = VectorJ::Constant(2, 7.0);
  return m;
}

TEST(EncoderFilter, SpeedsAreLowPassedDifferencesAndRepeatsAreCounted) {
  EncoderFilter filter(flexible_first(), 200.0, kPeriod);
  filter.reset(VectorJ::Zero(2), VectorJ::Zero(2));
  EncoderSample sample(2);
  const double a = 1.0 - std::exp(-2.0 * M_PI * 200.0 * kPeriod);
  double speed = 0.0;
  // The filter's memory is the last valid measurement, which the supervisor keeps: here every value.
  Measurement last = filter.reading.measured;
  for (int k = 0; k < 50; ++k) {
    sample.q = testing::vec({0.5 * k * kPeriod, 0.1});  // a ramp of 0.5 rad/s; a joint at rest
    sample.theta = sample.q;
    EXPECT_EQ(filter.read(sample, last), 0);
    last = filter.reading.measured;
    if (k > 0) speed += a * (0.5 - speed);
    EXPECT_NEAR(filter.reading.measured.qd[0], speed, 1e-9) << k;
    EXPECT_EQ(filter.reading.frozen_q[1], k) << k;
  }
  EXPECT_NEAR(filter.reading.measured.qd[0], 0.5, 1e-9);
  EXPECT_EQ(filter.reading.measured.thetad[1], 0.0);
}

TEST(EncoderFilter, WhatDidNotArriveOrIsNotFiniteIsNotUsedAndHoldsTheLastValidValue) {
  EncoderFilter filter(flexible_first(), 200.0, kPeriod);
  filter.reset(VectorJ::Zero(2), VectorJ::Zero(2));
  EncoderSample sample(2);
  sample.q = testing::vec({0.2, 0.3});
  sample.theta = testing::vec({0.25, -9.0});  // a rigid joint's motor value is not read
  sample.motor_arrived[0] = false;
  EXPECT_EQ(filter.read(sample, held(0.1, 0.15)), bit(FaultCode::SensorMissing));
  const EncoderReading& r = filter.reading;
  EXPECT_TRUE(r.link_ok[0] && !r.motor_ok[0] && r.link_ok[1] && r.motor_ok[1]);
  EXPECT_EQ(r.measured.theta[0], 0.15);  // the last valid value, with speed 0
  EXPECT_EQ(r.measured.thetad[0], 0.0);
  EXPECT_EQ(r.measured.q[0], 0.2);
  EXPECT_EQ(r.measured.theta[1], 0.3);  // the rigid joint's one encoder, read as both
  sample.motor_arrived[0] = true;
  sample.q[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(filter.read(sample, held(0.1, 0.15)), bit(FaultCode::SensorNan));
  EXPECT_TRUE(!r.link_ok[1] && !r.motor_ok[1] && r.link_ok[0] && r.motor_ok[0]);
  EXPECT_EQ(r.measured.q[1], 0.1);
  sample.link_arrived[1] = false;  // a rigid joint whose one encoder is missing: both sides
  EXPECT_EQ(filter.read(sample, held(0.1, 0.15)),
            bit(FaultCode::SensorMissing) | bit(FaultCode::SensorNan));
  EXPECT_FALSE(r.motor_ok[1]);
}

TEST(EncoderFilter, AllocatesNothingAndRefusesABadFilter) {
  EncoderFilter filter(flexible_first(), 50.0, kPeriod);
  EncoderSample sample(2);
  const Measurement last = held(0, 0);
  testing::AllocationCounter counter;
  filter.reset(VectorJ::Zero(2), VectorJ::Zero(2));
  for (int k = 0; k < 10; ++k) filter.read(sample, last);
  EXPECT_EQ(counter.count(), 0u);
  testing::expect_invalid([] { EncoderFilter(flexible_first(), 0.0, kPeriod); }, "velocity_cutoff_hz");
  testing::expect_invalid([] { EncoderFilter(flexible_first(), 50.0, -1.0); }, "period");
}

}  // namespace
}  // namespace psofnn
