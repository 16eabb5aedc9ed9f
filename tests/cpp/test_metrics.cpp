#include <gtest/gtest.h>

#include "psofnn/control/metrics.hpp"
#include "robots.hpp"
#include "support.hpp"

namespace psofnn {
namespace {

using testing::paper3;

// A log of `rows` cycles at 1 kHz whose arm sits exactly on a fixed reference q_ref.
LoopLog resting_log(const RobotModel& model, int rows, const VectorJ& q_ref) {
  LoopLog log(3, rows, 1e-3);
  Kinematics kin(model);
  const Eigen::Vector3d tool = kin.tool_pose(q_ref).translation();
  const auto links = kin.compute_link_positions(q_ref);
  for (int k = 0; k < rows; ++k) {
    log.t[k] = k * 1e-3;
    log.q_ref.row(k) = q_ref.transpose();
    log.q.row(k) = q_ref.transpose();
    log.tool.row(k) = tool.transpose();
    for (int i = 0; i < 3; ++i) log.links.block<1, 3>(k, 3 * i) = links.row(i);
  }
  log.size = rows;
  return log;
}

VectorJ q_goal() {
  VectorJ q(3);
  q << 1.0, 0.9, -1.2;
  return q;
}

TEST(Metrics, PerfectTrackingIsZero) {
  const RobotModel model = paper3();
  const LoopLog log = resting_log(model, 100, q_goal());
  const Metrics m = evaluate(log, model, 0.05);
  EXPECT_EQ(m.rms_error.maxCoeff(), 0.0);
  EXPECT_LT(m.tool_peak_mm, 1e-12);
  EXPECT_LT(m.jitter_peak_mm, 1e-12);
  EXPECT_LT(m.static_error_mm, 1e-12);
  EXPECT_TRUE(m.settled);
  EXPECT_EQ(m.settling_time, 0.0);
  EXPECT_EQ(m.hold_samples, 50);
  EXPECT_EQ(m.samples, 100);
}

TEST(Metrics, HandComputedJointAndDisplacementErrors) {
  const RobotModel model = paper3();
  LoopLog log = resting_log(model, 4, q_goal());
  // Joint 0 errors 0.01, -0.03, 0, 0.02 rad: RMS sqrt(14e-4 / 4), peak 0.03.
  const double e[] = {0.01, -0.03, 0.0, 0.02};
  for (int k = 0; k < 4; ++k) log.q(k, 0) -= e[k];
  // Tool displaced by 3 mm and 4 mm along x in the last two rows.
  log.tool(2, 0) += 3e-3;
  log.tool(3, 1) += 4e-3;
  // Link 1's end displaced by 1 mm in row 0.
  log.links(0, 2) += 1e-3;
  const Metrics m = evaluate(log, model, 10.0);
  EXPECT_NEAR(m.rms_error[0], std::sqrt(14e-4 / 4.0), 1e-15);
  EXPECT_NEAR(m.peak_error[0], 0.03, 1e-15);
  EXPECT_NEAR(m.tool_rms_mm, std::sqrt((9.0 + 16.0) / 4.0), 1e-9);
  EXPECT_NEAR(m.tool_peak_mm, 4.0, 1e-9);
  EXPECT_NEAR(m.link_rms_mm[0], std::sqrt(1.0 / 4.0), 1e-9);
  EXPECT_NEAR(m.link_peak_mm[0], 1.0, 1e-9);
  EXPECT_LT(m.link_peak_mm[1], 1e-12);
  // No row at or after t = 10 s: the hold metrics are infinite, not NaN.
  EXPECT_EQ(m.hold_samples, 0);
  EXPECT_TRUE(std::isinf(m.jitter_peak_mm) && std::isinf(m.static_error_mm));
  EXPECT_FALSE(m.settled);
}

// The hold window of the vibration tests: rows 500.. of a 1 kHz log, hold_start 0.5 s.
constexpr int kHoldRow = 500;
constexpr double kHoldStart = 0.5;

TEST(Metrics, PureDriftIsNoVibration) {
  const RobotModel model = paper3();
  LoopLog log = resting_log(model, 2000, q_goal());
  // From the hold start the tool creeps along x at 0.2 mm/s and sits 2 mm off in z.
  for (int k = kHoldRow; k < 2000; ++k) {
    log.tool(k, 0) += 0.2e-3 * (log.t[k] - kHoldStart);
    log.tool(k, 2) += 2e-3;
  }
  for (double cutoff : {1.0, 3.0, 0.0}) {
    const Metrics m = evaluate(log, model, kHoldStart, 0.1, cutoff);
    EXPECT_LT(m.jitter_peak_mm, 1e-9) << cutoff;
    EXPECT_LT(m.jitter_rms_mm, 1e-9) << cutoff;
    EXPECT_LT(m.oscillation_pp_mm, 1e-9) << cutoff;
    // The trend ends 0.2 mm/s x 1.499 s along x from where it started, 2 mm off in z.
    EXPECT_NEAR(m.drift_mm, 0.2 * 1.499, 1e-9) << cutoff;
    EXPECT_NEAR(m.static_error_mm, std::hypot(0.2 * 1.499, 2.0), 1e-9) << cutoff;
    EXPECT_FALSE(m.settled);
  }
}

TEST(Metrics, PureSineKeepsItsAmplitude) {
  const RobotModel model = paper3();
  LoopLog log = resting_log(model, 2500, q_goal());
  // A 10 Hz, 0.1 mm tool vibration along y over the 2 s hold.
  const double amplitude = 0.1;
  for (int k = kHoldRow; k < 2500; ++k) log.tool(k, 1) += 1e-3 * amplitude * std::sin(2.0 * M_PI * 10.0 * log.t[k]);
  const Metrics m = evaluate(log, model, kHoldStart);
  EXPECT_NEAR(m.jitter_rms_mm, amplitude / std::sqrt(2.0), 0.005 * amplitude);
  // Within T_c / 2 of either end the trend window is shifted: at most 6 f_c / (2 pi f) of the
  // amplitude leaks in (here 9.5 %).
  EXPECT_GE(m.jitter_peak_mm, amplitude * (1.0 - 1e-6));
  EXPECT_LE(m.jitter_peak_mm, amplitude * (1.0 + 6.0 / (2.0 * M_PI * 10.0)));
  EXPECT_NEAR(m.oscillation_pp_mm, 2.0 * amplitude, 0.1 * amplitude);
  // The same leak, from both ends, bounds the trend's wander.
  EXPECT_LT(m.drift_mm, 2.0 * 6.0 / (2.0 * M_PI * 10.0) * amplitude);
  EXPECT_LT(m.static_error_mm, 6.0 / (2.0 * M_PI * 10.0) * amplitude);
}

TEST(Metrics, SettlingTimeIsTheLastExitFromTheBand) {
  const RobotModel model = paper3();
  LoopLog log = resting_log(model, 200, q_goal());
  // Hold window from t = 0.1 s: 0.3 mm off in y until row 160, then within 0.05 mm of the goal.
  for (int k = 100; k < 160; ++k) log.tool(k, 1) += 0.3e-3;
  for (int k = 160; k < 200; ++k) log.tool(k, 0) += 0.05e-3;
  const Metrics m = evaluate(log, model, 0.1);
  EXPECT_TRUE(m.settled);
  EXPECT_NEAR(m.settling_time, 0.06, 1e-12);
  // A band narrower than the final 0.05 mm offset is never reached.
  EXPECT_FALSE(evaluate(log, model, 0.1, 0.01).settled);
  EXPECT_THROW(evaluate(log, model, 0.1, 0.1, -1.0), InvalidInputError);
}

TEST(Metrics, HandComputedTorqueSmoothness) {
  const RobotModel model = paper3();
  LoopLog log = resting_log(model, 5, q_goal());
  const double tau[] = {0.0, 0.1, 0.3, 0.2, -0.4};
  for (int k = 0; k < 5; ++k) log.tau(k, 1) = tau[k];
  const Metrics m = evaluate(log, model, 0.0);
  // |dtau| = 0.1, 0.2, 0.1, 0.6 over 4 intervals of 1 ms.
  EXPECT_NEAR(m.torque_rate_mean[1], 1.0 / 4.0 / 1e-3, 1e-9);
  EXPECT_EQ(m.torque_peak[1], 0.4);
  EXPECT_EQ(m.torque_peak[0], 0.0);
}

TEST(Metrics, RejectsBadInputAndAllocatesNothing) {
  const RobotModel model = paper3();
  LoopLog empty(3, 10, 1e-3);
  EXPECT_THROW(evaluate(empty, model, 0.0), InvalidInputError);
  const LoopLog log = resting_log(model, 50, q_goal());
  EXPECT_THROW(evaluate(log, model, std::numeric_limits<double>::quiet_NaN()), InvalidInputError);
  EXPECT_THROW(evaluate(log, model, 0.0, -1.0), InvalidInputError);
  EXPECT_THROW(evaluate(LoopLog(2, 10, 1e-3), model, 0.0), InvalidInputError);
  EXPECT_THROW(LoopLog(3, 0, 1e-3), InvalidInputError);
  MetricsEvaluator evaluator(model);
  testing::AllocationCounter counter;
  evaluator.evaluate(log, 0.02);
  EXPECT_EQ(counter.count(), 0u);
}

}  // namespace
}  // namespace psofnn
