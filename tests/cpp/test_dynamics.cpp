// Dynamics cross-checks: KDL's solvers, Pinocchio reference values, the planar closed form,
// physical identities, and no heap use.
#include <gtest/gtest.h>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfdsolver_recursive_newton_euler.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>

#include "psofnn/algorithm/dynamics.hpp"
#include "psofnn/algorithm/kinematics.hpp"
#include "psofnn/io/robot_file.hpp"
#include "robots.hpp"
#include "support.hpp"

using namespace psofnn;
using psofnn::testing::for_random_chains;
using psofnn::testing::random_vector;

namespace {

double relative_error(const Eigen::MatrixXd& ours, const Eigen::MatrixXd& reference) {
  return (ours - reference).norm() / std::max(reference.norm(), 1e-12);
}

struct KdlDynamics {
  explicit KdlDynamics(const RobotModel& model)
      : n(model.dof()),
        grav(model.gravity().x(), model.gravity().y(), model.gravity().z()),
        rne(model.chain(), grav),
        param(model.chain(), grav),
        q(n), qd(n), qdd(n), tau(n), mass(n), wrenches(model.chain().getNrOfSegments(), KDL::Wrench::Zero()) {}

  Eigen::VectorXd inverse(const VectorJ& q_, const VectorJ& qd_, const VectorJ& qdd_) {
    q.data = q_;
    qd.data = qd_;
    qdd.data = qdd_;
    EXPECT_GE(rne.CartToJnt(q, qd, qdd, wrenches, tau), 0);
    return tau.data;
  }
  Eigen::MatrixXd mass_matrix(const VectorJ& q_) {
    q.data = q_;
    EXPECT_GE(param.JntToMass(q, mass), 0);
    return mass.data;
  }
  Eigen::VectorXd coriolis(const VectorJ& q_, const VectorJ& qd_) {
    q.data = q_;
    qd.data = qd_;
    EXPECT_GE(param.JntToCoriolis(q, qd, tau), 0);
    return tau.data;
  }
  Eigen::VectorXd gravity(const VectorJ& q_) {
    q.data = q_;
    EXPECT_GE(param.JntToGravity(q, tau), 0);
    return tau.data;
  }

  int n;
  KDL::Vector grav;
  KDL::ChainIdSolver_RNE rne;
  KDL::ChainDynParam param;
  KDL::JntArray q, qd, qdd, tau;
  KDL::JntSpaceInertiaMatrix mass;
  KDL::Wrenches wrenches;
};

void expect_matches_kdl(const RobotModel& model, std::mt19937_64& rng, int states) {
  Dynamics dyn(model);
  KdlDynamics kdl(model);
  const int n = model.dof();
  for (int s = 0; s < states; ++s) {
    const VectorJ q = random_vector(rng, n, M_PI), qd = random_vector(rng, n, 2.0), qdd = random_vector(rng, n, 5.0);
    EXPECT_LT(relative_error(dyn.inverse_dynamics(q, qd, qdd), kdl.inverse(q, qd, qdd)), 1e-9) << model.name();
    EXPECT_LT(relative_error(dyn.mass_matrix(q), kdl.mass_matrix(q)), 1e-9) << model.name();
    EXPECT_LT(relative_error(dyn.gravity_torques(q), kdl.gravity(q)), 1e-9) << model.name();
    const Eigen::VectorXd cv = dyn.nonlinear_effects(q, qd) - dyn.gravity_torques(q);
    EXPECT_LT(relative_error(cv, kdl.coriolis(q, qd)), 1e-9) << model.name();
  }
}

Eigen::MatrixXd rows(const YAML::Node& node) {
  Eigen::MatrixXd m(node.size(), node[0].size());
  for (std::size_t i = 0; i < node.size(); ++i)
    for (std::size_t j = 0; j < node[i].size(); ++j) m(i, j) = node[i][j].as<double>();
  return m;
}

Eigen::MatrixXd matrix_at(const YAML::Node& node, int index) { return rows(node[index]); }

}  // namespace

TEST(Dynamics, MatchesKdlOnPresets) {
  std::mt19937_64 rng(1);
  expect_matches_kdl(psofnn::testing::paper3(), rng, 50);
  expect_matches_kdl(psofnn::testing::arm7(), rng, 50);
}

TEST(Dynamics, MatchesKdlOnRandomChainsBothConventions) {
  std::mt19937_64 rng(2);
  for_random_chains(rng, 40, 3, 6, [&rng](const RobotModel& chain) { expect_matches_kdl(chain, rng, 5); });
}

class PinocchioReference : public ::testing::TestWithParam<std::string> {};

TEST_P(PinocchioReference, MatchesEveryQuantity) {
  const std::string name = GetParam();
  const RobotModel model = io::load_robot(psofnn::testing::preset_path(name));
  const YAML::Node ref = YAML::LoadFile(psofnn::testing::data_path("ref_" + name + ".json"));
  Dynamics dyn(model);
  Kinematics kin(model);
  const Eigen::MatrixXd q = rows(ref["q"]), v = rows(ref["v"]), a = rows(ref["a"]);
  const Eigen::MatrixXd tau = rows(ref["tau_rnea"]), g = rows(ref["g"]), cv = rows(ref["cv"]);
  const Eigen::MatrixXd tau_aba = rows(ref["tau_aba"]), ddq = rows(ref["ddq_aba"]);
  ASSERT_EQ(q.rows(), 20);
  for (int s = 0; s < q.rows(); ++s) {
    const VectorJ qs = q.row(s).transpose(), vs = v.row(s).transpose(), as = a.row(s).transpose();
    EXPECT_LT(relative_error(dyn.inverse_dynamics(qs, vs, as), tau.row(s).transpose()), 1e-9) << s;
    EXPECT_LT(relative_error(dyn.mass_matrix(qs), matrix_at(ref["M"], s)), 1e-9) << s;
    EXPECT_LT(relative_error(dyn.gravity_torques(qs), g.row(s).transpose()), 1e-9) << s;
    EXPECT_LT(relative_error(dyn.nonlinear_effects(qs, vs) - dyn.gravity_torques(qs), cv.row(s).transpose()), 1e-9) << s;
    EXPECT_LT(relative_error(dyn.forward_dynamics(qs, vs, tau_aba.row(s).transpose()), ddq.row(s).transpose()), 1e-9) << s;
    EXPECT_LT(relative_error(kin.link_pose(qs, model.dof()).matrix(), matrix_at(ref["tip"], s)), 1e-9) << s;
  }
}

INSTANTIATE_TEST_SUITE_P(Presets, PinocchioReference, ::testing::Values("paper3", "arm7"));

// The paper's eqs 8-10 for a planar two-link arm with point masses at the link ends, derived
// correctly (the printed versions garble indices): gravity along -y of the base plane.
TEST(Dynamics, PlanarTwoLinkClosedForm) {
  const double m1 = 0.46, m2 = 0.38, l1 = 0.14, l2 = 0.10, g0 = 9.81;
  std::vector<LinkSpec> links(2);
  links[0].dh.a = l1;
  links[1].dh.a = l2;
  links[0].inertia = {m1, Eigen::Vector3d::Zero(), 1e-18 * Eigen::Matrix3d::Identity()};
  links[1].inertia = {m2, Eigen::Vector3d::Zero(), 1e-18 * Eigen::Matrix3d::Identity()};
  const RobotModel model = RobotModel::from_dh("planar2", DhConvention::Standard, links, Eigen::Vector3d(0, -g0, 0));
  Dynamics dyn(model);
  std::mt19937_64 rng(3);
  for (int s = 0; s < 50; ++s) {
    const VectorJ q = random_vector(rng, 2, M_PI), qd = random_vector(rng, 2, 3.0), qdd = random_vector(rng, 2, 5.0);
    const double c2 = std::cos(q(1)), s2 = std::sin(q(1));
    Eigen::Matrix2d M;
    M(0, 0) = (m1 + m2) * l1 * l1 + m2 * l2 * l2 + 2.0 * m2 * l1 * l2 * c2;
    M(0, 1) = M(1, 0) = m2 * l2 * l2 + m2 * l1 * l2 * c2;
    M(1, 1) = m2 * l2 * l2;
    const Eigen::Vector2d C(-m2 * l1 * l2 * (2.0 * qd(0) * qd(1) + qd(1) * qd(1)) * s2, m2 * l1 * l2 * qd(0) * qd(0) * s2);
    const Eigen::Vector2d G((m1 + m2) * g0 * l1 * std::cos(q(0)) + m2 * g0 * l2 * std::cos(q(0) + q(1)),
                            m2 * g0 * l2 * std::cos(q(0) + q(1)));
    const Eigen::Vector2d expected = M * qdd.head<2>() + C + G;
    EXPECT_LT(relative_error(dyn.inverse_dynamics(q, qd, qdd), expected), 1e-12);
    EXPECT_LT(relative_error(dyn.mass_matrix(q), M), 1e-12);
    EXPECT_LT(relative_error(dyn.gravity_torques(q), G), 1e-12);
  }
}

TEST(Dynamics, MassMatrixSymmetricPositiveDefiniteAndForwardInvertsInverse) {
  std::mt19937_64 rng(4);
  for_random_chains(rng, 30, 3, 6, [&rng](const RobotModel& model) {
    Dynamics dyn(model);
    const int n = model.dof();
    const VectorJ q = random_vector(rng, n, M_PI), qd = random_vector(rng, n, 2.0), qdd = random_vector(rng, n, 5.0);
    const MatrixJ M = dyn.mass_matrix(q);
    EXPECT_EQ((M - M.transpose()).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M).eigenvalues().minCoeff(), 0.0);
    const VectorJ tau = dyn.inverse_dynamics(q, qd, qdd);
    EXPECT_LT(relative_error(dyn.forward_dynamics(q, qd, tau), qdd), 1e-9);
  });
}

namespace {

// The fused forward dynamics (RNEA + CRBA on shared placements, LDL^T) against KDL's
// ChainFdSolver_RNE, and its armature against an explicit solve with M + diag(armature).
void expect_forward_matches(const RobotModel& model, std::mt19937_64& rng, int states) {
  Dynamics dyn(model);
  const int n = model.dof();
  const KDL::Vector grav(model.gravity().x(), model.gravity().y(), model.gravity().z());
  KDL::ChainFdSolver_RNE fd(model.chain(), grav);
  KDL::JntArray q(n), qd(n), tau(n), qdd(n);
  const KDL::Wrenches wrenches(model.chain().getNrOfSegments(), KDL::Wrench::Zero());
  for (int s = 0; s < states; ++s) {
    q.data = random_vector(rng, n, M_PI);
    qd.data = random_vector(rng, n, 2.0);
    tau.data = random_vector(rng, n, 3.0);
    ASSERT_GE(fd.CartToJnt(q, qd, tau, wrenches, qdd), 0);
    EXPECT_LT(relative_error(dyn.forward_dynamics(q.data, qd.data, tau.data), qdd.data), 1e-9) << model.name();
    const VectorJ armature = random_vector(rng, n, 0.05).cwiseAbs();
    MatrixJ m = dyn.mass_matrix(q.data);
    m.diagonal() += armature;
    const VectorJ expected = m.llt().solve(tau.data - dyn.nonlinear_effects(q.data, qd.data));
    EXPECT_LT(relative_error(dyn.forward_dynamics(q.data, qd.data, tau.data, armature), expected), 1e-12)
        << model.name();
    EXPECT_LT(relative_error(dyn.mass_matrix(q.data), m - MatrixJ(armature.asDiagonal())), 1e-15)
        << "mass stays M(q)";
  }
}

}  // namespace

TEST(Dynamics, ForwardDynamicsMatchesKdlAndArmatureAddsToTheDiagonal) {
  std::mt19937_64 rng(9);
  expect_forward_matches(psofnn::testing::paper3(), rng, 30);
  expect_forward_matches(psofnn::testing::arm7(), rng, 30);
  for_random_chains(rng, 40, 1, 12, [&rng](const RobotModel& chain) { expect_forward_matches(chain, rng, 5); });
}

TEST(Dynamics, FrameOriginsAreTheKinematicsLinkPositionsBitForBit) {
  std::mt19937_64 rng(10);
  for_random_chains(rng, 20, 2, 8, [&rng](const RobotModel& model) {
    Dynamics dyn(model);
    Kinematics kin(model);
    const VectorJ q = random_vector(rng, model.dof(), M_PI);
    EXPECT_EQ(dyn.frame_origins(q), kin.compute_link_positions(q));
    EXPECT_EQ(dyn.tool_position, kin.tool.translation());
    EXPECT_LT((dyn.tool_position - kin.tool_pose(q).translation()).norm(), 1e-12) << "KDL's tool point";
  });
}

// Power balance: along any motion d(T + V)/dt = qd . tau; free motion conserves energy.
TEST(Dynamics, PowerBalanceAndEnergyConservation) {
  std::mt19937_64 rng(5);
  for (const RobotModel& model : {psofnn::testing::paper3(), psofnn::testing::arm7()}) {
    Dynamics dyn(model);
    const int n = model.dof();
    for (int s = 0; s < 10; ++s) {
      const VectorJ q = random_vector(rng, n, M_PI), qd = random_vector(rng, n, 1.0), tau = random_vector(rng, n, 1.0);
      const VectorJ qdd = dyn.forward_dynamics(q, qd, tau);
      const double h = 1e-5;
      auto energy = [&](double t) {
        const VectorJ qt = q + t * qd + 0.5 * t * t * qdd, qdt = qd + t * qdd;
        return dyn.kinetic_energy(qt, qdt) + dyn.potential_energy(qt);
      };
      const double power = (energy(h) - energy(-h)) / (2.0 * h);
      EXPECT_NEAR(power, qd.dot(tau), 1e-6 * (1.0 + std::abs(qd.dot(tau)))) << model.name();
    }
    // Free motion by RK4: energy drifts only by the integration error.
    VectorJ q = random_vector(rng, n, 1.0), qd = VectorJ::Zero(n);
    const VectorJ zero = VectorJ::Zero(n);
    const double e0 = dyn.kinetic_energy(q, qd) + dyn.potential_energy(q);
    const double dt = 2e-4;
    for (int k = 0; k < 2500; ++k) {
      const VectorJ a1 = dyn.forward_dynamics(q, qd, zero);
      const VectorJ a2 = dyn.forward_dynamics(q + 0.5 * dt * qd, qd + 0.5 * dt * a1, zero);
      const VectorJ a3 = dyn.forward_dynamics(q + 0.5 * dt * qd + 0.25 * dt * dt * a1, qd + 0.5 * dt * a2, zero);
      const VectorJ a4 = dyn.forward_dynamics(q + dt * qd + 0.5 * dt * dt * a2, qd + dt * a3, zero);
      q += dt * qd + dt * dt / 6.0 * (a1 + a2 + a3);
      qd += dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
    }
    const double e1 = dyn.kinetic_energy(q, qd) + dyn.potential_energy(q);
    EXPECT_GT(qd.norm(), 0.1) << "the arm should have moved under gravity";
    EXPECT_NEAR(e1, e0, 1e-7 * (1.0 + std::abs(e0))) << model.name();
  }
}

TEST(Dynamics, QueriesAllocateNothing) {
  const RobotModel model = psofnn::testing::arm7();
  Dynamics dyn(model);
  std::mt19937_64 rng(6);
  const VectorJ q = random_vector(rng, 7, 1.0), qd = random_vector(rng, 7, 1.0), qdd = random_vector(rng, 7, 1.0);
  psofnn::testing::AllocationCounter counter;
  for (int k = 0; k < 100; ++k) {
    dyn.inverse_dynamics(q, qd, qdd);
    dyn.mass_matrix(q);
    dyn.gravity_torques(q);
    dyn.nonlinear_effects(q, qd);
    dyn.forward_dynamics(q, qd, dyn.tau);
    dyn.forward_dynamics(q, qd, dyn.tau, qdd);
    dyn.frame_origins(q);
    dyn.kinetic_energy(q, qd);
    dyn.potential_energy(q);
  }
  EXPECT_EQ(counter.count(), 0u);
}

TEST(Dynamics, WrongSizeIsAClearError) {
  Dynamics dyn(psofnn::testing::paper3());
  const VectorJ q = VectorJ::Zero(2), ok = VectorJ::Zero(3);
  try {
    dyn.inverse_dynamics(q, ok, ok);
    FAIL() << "expected an error";
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("q: expected 3 values, got 2"), std::string::npos) << e.what();
  }
}
