// The supervisor's motion checks in the hold: the share of cycles above hold_speed_limit qd_max
// (a violent swing, at once) and the share of cycles with the link speed's RMS above
// hold_motion_limit qd_max, over hold_motion_time (a sustained oscillation, which the first misses).
// A bump's decaying ringing and the move itself trip neither. The growth check: a link speed RMS
// that grows by hold_growth_limit in every 0.5 s window for hold_growth_time (an instability,
// stopped while it is small); growth that stops, slow growth and noise below the floor do not.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "psofnn/control/safety_supervisor.hpp"
#include "psofnn/io/loop_config.hpp"
#include "robots.hpp"
#include "support.hpp"

namespace psofnn {
namespace {

constexpr double kPeriod = 1e-3;
constexpr double kQdMax = 3.0;  // paper3's speed limit [rad/s]

// The first cycle at which the supervisor reports over_speed while joint 2's link speed follows
// speed(t) [rad/s] (its angle the integral, the motor with it); -1 when it does not in `seconds`.
int first_over_speed(const std::function<double(double)>& speed, double seconds, bool holding = true,
                     const SafetyOptions& options = SafetyOptions()) {
  SafetySupervisor supervisor(testing::paper3(), options, 0.0, kPeriod);
  EncoderReading r;
  const VectorJ q0 = testing::vec({1.0, 0.9, -1.2});
  r.measured.q = r.measured.theta = q0;
  r.measured.qd = r.measured.thetad = VectorJ::Zero(3);
  r.link_ok = r.motor_ok = JointFlags::Constant(3, true);
  r.frozen_q = r.frozen_theta = JointCounts::Zero(3);
  supervisor.reset(r.measured, q0);
  const VectorJ applied = VectorJ::Zero(3);
  for (int k = 0; k < static_cast<int>(std::lround(seconds / kPeriod)); ++k) {
    const double v = speed(k * kPeriod);
    r.measured.qd[2] = r.measured.thetad[2] = v;
    r.measured.q[2] += v * kPeriod;
    r.measured.theta[2] = r.measured.q[2];
    if (supervisor.check_measurement(r, q0, holding, applied, 0) & static_cast<std::int32_t>(FaultCode::OverSpeed)) {
      return k;
    }
  }
  return -1;
}

std::function<double(double)> sine(double amplitude) {
  return [amplitude](double t) { return amplitude * std::sin(2.0 * M_PI * 6.0 * t); };
}

TEST(SafetySupervisor, ASustainedOscillationTripsOnceItHasLastedTheMotionTime) {
  // The study's limit cycle: 6 Hz at 1.5 qd_max, above qd_max in a third of its cycles only.
  SafetyOptions share_only;
  share_only.hold_motion_limit = INFINITY;
  EXPECT_EQ(first_over_speed(sine(1.5 * kQdMax), 5.0, true, share_only), -1);
  const int tripped = first_over_speed(sine(1.5 * kQdMax), 5.0);
  const int rms_reached = 130;  // cycles until the RMS filter (0.2 s) first passes 0.5 qd_max
  EXPECT_GE(tripped, 2000);
  EXPECT_LE(tripped, 2000 + rms_reached + 50);
  // Its RMS is amplitude / sqrt(2): just below the limit it never trips, just above it does.
  const double at_limit = SafetyOptions().hold_motion_limit * kQdMax * std::sqrt(2.0);
  EXPECT_EQ(first_over_speed(sine(0.95 * at_limit), 8.0), -1);
  EXPECT_GT(first_over_speed(sine(1.05 * at_limit), 8.0), 2000);
  // An oscillation that beats, pausing 0.4 s of every second so that its RMS dips below the limit
  // each time, is not started afresh at each dip: it trips within 5 s.
  const auto beating = [](double t) { return std::fmod(t, 1.0) < 0.6 ? 1.5 * kQdMax * std::sin(2 * M_PI * 6.0 * t) : 0.0; };
  const int beat = first_over_speed(beating, 8.0);
  EXPECT_GT(beat, 2000);
  EXPECT_LT(beat, 5000);
  // A shorter motion time trips sooner.
  SafetyOptions quick;
  quick.hold_motion_time = 0.5;
  EXPECT_LE(first_over_speed(sine(1.5 * kQdMax), 5.0, true, quick), 500 + rms_reached + 50);
}

TEST(SafetySupervisor, ABumpsDecayingRingingAndTheMoveDoNotTrip) {
  // A kick to 1.5 qd_max ringing at 6 Hz with a 0.4 s decay: far above the limit at first, below it
  // within the motion time.
  const auto ring = [](double t) { return t < 0.5 ? 0.0 : 1.5 * kQdMax * std::exp(-(t - 0.5) / 0.4) * std::sin(2 * M_PI * 6 * (t - 0.5)); };
  EXPECT_EQ(first_over_speed(ring, 4.0), -1);
  // Before the reference rests, the move's own speed is no fault of the hold's checks.
  EXPECT_EQ(first_over_speed([](double) { return 0.9 * kQdMax; }, 4.0, false), -1);
  EXPECT_GT(first_over_speed([](double) { return 0.9 * kQdMax; }, 4.0, true), 0);
}

// A 6 Hz oscillation of joint 2 whose amplitude starts at `start` qd_max and grows by `per_window`
// every kHoldGrowthWindow, up to `ceiling` qd_max.
std::function<double(double)> growing(double start, double per_window, double ceiling = INFINITY) {
  return [=](double t) {
    const double amplitude = std::min(ceiling, start * std::pow(per_window, t / kHoldGrowthWindow));
    return amplitude * kQdMax * std::sin(2.0 * M_PI * 6.0 * t);
  };
}

TEST(SafetySupervisor, AGrowingOscillationTripsWhileItIsSmall) {
  // The second move's ZVD instability grew 1.6 x per window. From 0.004 qd_max (RMS 0.0028), its
  // RMS passes the floor (0.01 qd_max) in the fourth window, grows in three more, and trips at the
  // end of the seventh, at an RMS of 0.076 qd_max, far below the motion check's 0.5.
  EXPECT_EQ(first_over_speed(growing(0.004, 1.6), 8.0), 3499);
  // The motion check alone trips more than 3 s later, once the RMS has been above 0.5 qd_max in
  // most cycles of its 2 s.
  SafetyOptions motion_only;
  motion_only.hold_growth_limit = INFINITY;
  EXPECT_GT(first_over_speed(growing(0.004, 1.6), 12.0, true, motion_only), 3499 + 3000);
  // A shorter growth time trips sooner; before the reference rests, nothing trips.
  SafetyOptions quick;
  quick.hold_growth_time = 1.0;
  EXPECT_EQ(first_over_speed(growing(0.004, 1.6), 8.0, true, quick), 2499);
  EXPECT_EQ(first_over_speed(growing(0.004, 1.6), 4.0, false), -1);
}

TEST(SafetySupervisor, GrowthThatStopsIsSlowOrIsBelowTheFloorDoesNotTrip) {
  // Growth for 1.5 s (a swap's transient), then a steady 0.3 qd_max, below the motion limit.
  EXPECT_EQ(first_over_speed(growing(0.3 / 1.6 / 1.6 / 1.6, 1.6, 0.3), 10.0), -1);
  // Growth by 1.1 x per window, slower than the limit of 1.2 x, up to 0.5 qd_max RMS.
  EXPECT_EQ(first_over_speed(growing(0.05, 1.1, 0.6), 10.0), -1);
  // Growth below the floor: an RMS from 0.0001 to 0.007 qd_max.
  EXPECT_EQ(first_over_speed(growing(1.4e-4, 1.6, 0.01), 10.0), -1);
}

TEST(SafetySupervisor, TheStudysLimitCycleOnQuantizedEncodersFaultsAndComesToRest) {
  const io::LoopConfig c = testing::config("paper3_pso_nn_quantized_plan.yaml");
  auto loop = c.make_loop();
  loop->run(c.options.steps);
  EXPECT_EQ(loop->log().first_fault, FaultCode::OverSpeed);
  const double fault_time = loop->log().fault_cycle * c.options.period;
  EXPECT_GT(fault_time, 3.5);  // the hold began at 1.5 s: two seconds of swinging, then the check
  EXPECT_LT(fault_time, 5.0);
  const LoopLog& log = loop->log();
  double end_speed = 0.0;
  for (int k = log.size - 100; k < log.size; ++k) end_speed = std::max(end_speed, log.qd.row(k).cwiseAbs().maxCoeff());
  EXPECT_LT(end_speed, 0.01);
  // Without the motion check the same run swings on to its end without a fault.
  io::LoopConfig unchecked = testing::config("paper3_pso_nn_quantized_plan.yaml", "safety: {hold_motion_limit: .inf}");
  auto swinging = unchecked.make_loop();
  swinging->run(c.options.steps);
  EXPECT_EQ(swinging->log().first_fault, FaultCode::None);
  EXPECT_GT(swinging->log().qd.bottomRows(100).col(2).cwiseAbs().maxCoeff(), 3.0);
}

// The second move's ZVD seed-1 plan after the held-out instrument swap (0.3 kg, 0.5 s into the
// hold): joint 1 (the base) grows unstable, 1.6 x per 0.5 s from about 1 s after the swap.
TEST(SafetySupervisor, AnInstabilityAfterAnInstrumentSwapIsStoppedWhileItIsSmall) {
  const auto swing_before_fault = [](const LoopLog& log) {
    const int from = std::max(0, log.fault_cycle - 500);
    const auto q1 = log.q.col(0).segment(from, log.fault_cycle - from);
    return q1.maxCoeff() - q1.minCoeff();
  };
  const io::LoopConfig c = testing::config("paper3_move2_zvd_swap_plan.yaml");
  auto loop = c.make_loop();
  loop->run(c.options.steps);
  const LoopLog& log = loop->log();
  ASSERT_EQ(log.first_fault, FaultCode::OverSpeed);
  EXPECT_LT(log.fault_cycle * c.options.period, 7.5);
  EXPECT_LT(swing_before_fault(log), 0.05);
  EXPECT_LT(log.qd.bottomRows(100).cwiseAbs().maxCoeff(), 0.01);
  // The motion check alone waits for a swing eight times larger.
  auto late = testing::config("paper3_move2_zvd_swap_plan.yaml", "safety: {hold_growth_limit: .inf}").make_loop();
  late->run(c.options.steps);
  ASSERT_EQ(late->log().first_fault, FaultCode::OverSpeed);
  EXPECT_GT(late->log().fault_cycle * c.options.period, 10.0);
  EXPECT_GT(swing_before_fault(late->log()), 0.3);
}

}  // namespace
}  // namespace psofnn
