#include <gtest/gtest.h>

#include "psofnn/metrics.hpp"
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

TEST(Metrics, HandComputedJitterStaticErrorAndSettling) {
  const RobotModel model = paper3();
  LoopLog log = resting_log(model, 200, q_goal());
  // Hold window from t = 0.1 s: the tool oscillates +-0.3 mm in y about a point 2 mm off in z,
  // then from row 160 on rests at the goal (within 0.05 mm).
  for (int k = 100; k < 160; ++k) {
    log.tool(k, 1) += (k % 2 ? 0.3e-3 : -0.3e-3);
    log.tool(k, 2) += 2e-3;
  }
  for (int k = 160; k < 200; ++k) log.tool(k, 0) += 0.05e-3;
  const Metrics m = evaluate(log, model, 0.1);
  // Mean: z offset 2 mm * 60/100, x offset 0.05 mm * 40/100.
  const Eigen::Vector3d mean_offset(0.05 * 0.4, 0.0, 2.0 * 0.6);
  EXPECT_NEAR(m.static_error_mm, mean_offset.norm(), 1e-9);
  double sq = 0.0, peak = 0.0;
  for (int k = 100; k < 200; ++k) {
    const Eigen::Vector3d d = k < 160 ? Eigen::Vector3d(-mean_offset.x(), k % 2 ? 0.3 : -0.3, 2.0 - mean_offset.z())
                                      : Eigen::Vector3d(0.05 - mean_offset.x(), 0.0, -mean_offset.z());
    sq += d.squaredNorm();
    peak = std::max(peak, d.norm());
  }
  EXPECT_NEAR(m.jitter_peak_mm, peak, 1e-9);
  EXPECT_NEAR(m.jitter_rms_mm, std::sqrt(sq / 100.0), 1e-9);
  EXPECT_TRUE(m.settled);
  EXPECT_NEAR(m.settling_time, 0.06, 1e-12);
  // A band narrower than the final 0.05 mm offset is never reached.
  EXPECT_FALSE(evaluate(log, model, 0.1, 0.01).settled);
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
