// The encoders' measurement delay: a delay line that shifts every reading by whole cycles.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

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

// Every reading of `sensors` over `cycles` cycles from reset() at the motion's start.
std::vector<Measurement> readings(Sensors& sensors, int cycles) {
  Measurement rest;  // what the loop would hold as last valid: unused, as every value arrives
  for (VectorJ* v : {&rest.q, &rest.qd, &rest.theta, &rest.thetad}) v->setZero(2);
  sensors.reset(link_angles(0), motor_angles(0));
  std::vector<Measurement> out;
  for (int k = 0; k < cycles; ++k) {
    sensors.read(k * kPeriod, link_angles(k), motor_angles(k), rest);
    out.push_back(sensors.reading.measured);
  }
  return out;
}

TEST(Sensors, ADelayedReadingIsTheUndelayedOneOfDelayCyclesBefore) {
  constexpr int kDelay = 3;
  SensorOptions late_options = noisy_quantized();
  late_options.delay_cycles = kDelay;
  Sensors now(noisy_quantized(), {}, flexible_first(), kPeriod), late(late_options, {}, flexible_first(), kPeriod);
  const std::vector<Measurement> undelayed = readings(now, 60), delayed = readings(late, 60);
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
  Sensors sensors(o, {}, flexible_first(), kPeriod);
  const std::vector<Measurement> first = readings(sensors, 40);
  testing::AllocationCounter counter;
  Measurement rest;
  for (VectorJ* v : {&rest.q, &rest.qd, &rest.theta, &rest.thetad}) v->setZero(2);
  sensors.reset(link_angles(0), motor_angles(0));
  for (int k = 0; k < 40; ++k) sensors.read(k * kPeriod, link_angles(k), motor_angles(k), rest);
  EXPECT_EQ(counter.count(), 0u);
  const std::vector<Measurement> second = readings(sensors, 40);
  for (int k = 0; k < 40; ++k) {
    EXPECT_EQ(second[k].q, first[k].q) << k;
    EXPECT_EQ(second[k].theta, first[k].theta) << k;
  }
}

TEST(Sensors, ADelayOutsideItsBoundsIsRefusedNamingTheKeyAndValue) {
  for (const int cycles : {-1, kMaxSensorDelayCycles + 1}) {
    SensorOptions o;
    o.delay_cycles = cycles;
    testing::expect_invalid([&] { Sensors(o, {}, flexible_first(), kPeriod); },
                            "sensors.delay_cycles: must be in [0, 100] cycles, got " + std::to_string(cycles));
  }
  SensorOptions longest;
  longest.delay_cycles = kMaxSensorDelayCycles;
  EXPECT_NO_THROW(longest.validate());
}

}  // namespace
}  // namespace psofnn
