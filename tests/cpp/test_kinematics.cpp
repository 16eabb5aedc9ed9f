// Kinematics: link frames agree with the dynamics' convention, Jacobian against finite
// differences, IK round trips within limits, clear failure when unreachable, no heap use.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "psofnn/algorithm/kinematics.hpp"
#include "robots.hpp"
#include "support.hpp"

using namespace psofnn;
using psofnn::testing::for_random_chains;
using psofnn::testing::random_vector;

TEST(Kinematics, LinkPositionsAreTheLinkFrameOrigins) {
  const RobotModel model = psofnn::testing::arm7();
  Kinematics kin(model);
  std::mt19937_64 rng(21);
  const VectorJ q = random_vector(rng, 7, 2.0);
  const auto positions = kin.compute_link_positions(q);
  const Eigen::Isometry3d tool_from_pass = kin.tool;  // the same pass fills the tool pose
  for (int i = 0; i < 7; ++i) {
    EXPECT_LT((positions.row(i).transpose() - kin.link_pose(q, i + 1).translation()).norm(), 1e-14);
  }
  // The tool point sits at `tool` in the last frame.
  const Eigen::Isometry3d last = kin.link_pose(q, 7);
  EXPECT_LT((kin.tool_pose(q).translation() - last * model.tool()).norm(), 1e-14);
  EXPECT_LT((tool_from_pass.matrix() - kin.tool_pose(q).matrix()).norm(), 1e-14);
}

TEST(Kinematics, JacobianMatchesFiniteDifferences) {
  std::mt19937_64 rng(22);
  for_random_chains(rng, 20, 3, 6, [&rng](const RobotModel& model) {
    Kinematics kin(model);
    const int n = model.dof();
    const VectorJ q = random_vector(rng, n, M_PI);
    const Matrix6J J = kin.compute_jacobian(q);
    const double h = 1e-6;
    for (int j = 0; j < n; ++j) {
      VectorJ qp = q, qm = q;
      qp(j) += h;
      qm(j) -= h;
      const Eigen::Isometry3d tp = kin.tool_pose(qp), tm = kin.tool_pose(qm);
      const Eigen::Vector3d v = (tp.translation() - tm.translation()) / (2 * h);
      const Eigen::AngleAxisd d(tp.linear() * tm.linear().transpose());
      const Eigen::Vector3d w = d.angle() * d.axis() / (2 * h);
      EXPECT_LT((J.col(j).head<3>() - v).norm(), 1e-7 * (1 + v.norm()));
      EXPECT_LT((J.col(j).tail<3>() - w).norm(), 1e-7 * (1 + w.norm()));
    }
  });
}

TEST(Kinematics, InverseRoundTripsWithinLimits) {
  const RobotModel arm7 = psofnn::testing::arm7();
  Kinematics kin(arm7);
  std::mt19937_64 rng(23);
  for (int trial = 0; trial < 10; ++trial) {
    const VectorJ q_true = random_vector(rng, 7, 1.5);
    const Eigen::Isometry3d target = kin.tool_pose(q_true);
    const VectorJ q = kin.inverse(target, q_true + random_vector(rng, 7, 0.2));
    const Eigen::Isometry3d reached = kin.tool_pose(q);
    EXPECT_LT((reached.translation() - target.translation()).norm(), 1e-6);
    EXPECT_LT(Eigen::AngleAxisd(reached.linear().transpose() * target.linear()).angle(), 1e-5);
    for (int i = 0; i < 7; ++i) {
      EXPECT_GE(q(i), arm7.links()[i].limits.q_min);
      EXPECT_LE(q(i), arm7.links()[i].limits.q_max);
    }
  }
  // Three joints reach a point, not a pose.
  const RobotModel paper3 = psofnn::testing::paper3();
  Kinematics k3(paper3);
  VectorJ qf(3), q0(3);
  qf << 1.0, 0.9, -1.2;
  q0 << 0.0, 0.3, -0.6;
  IkOptions position_only;
  position_only.position_only = true;
  const VectorJ q = k3.inverse(k3.tool_pose(qf), q0, position_only);
  EXPECT_LT((k3.tool_pose(q).translation() - k3.tool_pose(qf).translation()).norm(), 1e-6);
}

TEST(Kinematics, UnreachablePoseFailsClearly) {
  const RobotModel paper3 = psofnn::testing::paper3();
  Kinematics kin(paper3);
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Eigen::Vector3d(1.0, 0.0, 0.0);  // the arm reaches 0.24 m
  IkOptions options;
  options.position_only = true;
  options.max_attempts = 5;
  try {
    kin.inverse(far, VectorJ::Zero(3), options);
    FAIL() << "expected FailureError";
  } catch (const FailureError& e) {
    EXPECT_NE(std::string(e.what()).find("after 5 attempts"), std::string::npos) << e.what();
  }
  options.max_attempts = 0;
  EXPECT_THROW(kin.inverse(far, VectorJ::Zero(3), options), InvalidInputError);
  EXPECT_THROW(kin.link_pose(VectorJ::Zero(3), 4), InvalidInputError);
  EXPECT_THROW(to_isometry(2.0 * Eigen::Matrix4d::Identity(), "pose"), InvalidInputError);
}

TEST(Kinematics, QueriesAllocateNothing) {
  const RobotModel model = psofnn::testing::arm7();
  Kinematics kin(model);
  const VectorJ q = VectorJ::Constant(7, 0.3);
  psofnn::testing::AllocationCounter counter;
  for (int k = 0; k < 100; ++k) {
    kin.tool_pose(q);
    kin.compute_link_positions(q);
    kin.compute_jacobian(q);
  }
  EXPECT_EQ(counter.count(), 0u);
}
