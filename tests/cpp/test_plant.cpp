#include <gtest/gtest.h>

#include <random>

#include "psofnn/control/plant.hpp"
#include "psofnn/trajectory/reference_spec.hpp"
#include "robots.hpp"
#include "support.hpp"

namespace psofnn {
namespace {

using testing::paper3;

using testing::vec;

RobotModel undamped(const RobotModel& model) {
  std::vector<JointFlexibility> flex;
  for (const auto& link : model.links()) flex.push_back({link.flexibility.stiffness, 0.0, link.flexibility.rotor_inertia});
  return model.with_flexibility(flex);
}

// The paper3 move tracked by a motor-side PD (written here, independent of the controllers).
Eigen::MatrixXd tracked_move(Plant& plant, const RobotModel& model, int substeps_per_ms) {
  QuinticTrajectory move(vec({0, 0.3, -0.6}), vec({1.0, 0.9, -1.2}), 1.5);
  Dynamics nominal(model);
  TrajectorySample ref;
  move.sample(0.0, ref);
  plant.reset(ref.q);
  const int steps = 3000;
  const double dt = 1e-3 / substeps_per_ms;
  Eigen::MatrixXd q(steps, 3);
  const VectorJ zero = VectorJ::Zero(3);
  VectorJ tau(3);
  for (int k = 0; k < steps; ++k) {
    move.sample(k * 1e-3, ref);
    const VectorJ& g = nominal.gravity_torques(ref.q);
    for (int j = 0; j < 3; ++j) {
      const double theta_ref = ref.q[j] + g[j] / model.links()[j].flexibility.stiffness;
      tau[j] = g[j] + 30.0 * (theta_ref - plant.theta()[j]) + 1.0 * (ref.qd[j] - plant.thetad()[j]);
    }
    q.row(k) = plant.q().transpose();
    for (int s = 0; s < substeps_per_ms; ++s) EXPECT_EQ(plant.advance(tau, zero, zero, dt), PlantStatus::Ok);
  }
  return q;
}

TEST(Plant, PaperMoveWithinMicroradianOfFourTimesFinerStep) {
  const RobotModel model = paper3();
  PlantOptions options;
  options.payload = 0.1;
  Plant coarse(model, options), fine(model, options);
  const Eigen::MatrixXd a = tracked_move(coarse, model, 1);
  const Eigen::MatrixXd b = tracked_move(fine, model, 4);
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-6);
  // The move really happened (the comparison is not between two resting arms).
  EXPECT_GT((a.row(2999) - a.row(0)).cwiseAbs().maxCoeff(), 0.5);
}

TEST(Plant, SubstepsEqualFinerCalls) {
  const RobotModel model = paper3();
  PlantOptions four;
  four.substeps = 4;
  Plant a(model, four), b(model);
  const VectorJ tau = vec({0.3, 1.0, -0.2}), zero = VectorJ::Zero(3);
  a.reset(vec({0.1, 0.2, 0.3}));
  b.reset(vec({0.1, 0.2, 0.3}));
  for (int k = 0; k < 50; ++k) {
    a.advance(tau, zero, zero, 1e-3);
    for (int s = 0; s < 4; ++s) b.advance(tau, zero, zero, 0.25e-3);
  }
  EXPECT_LT((a.q() - b.q()).cwiseAbs().maxCoeff(), 1e-14);
}

// Largest |E(t) - E(0)| over 2 s of free motion from a swinging, deflected state.
double energy_drift(const RobotModel& model, double dt) {
  Plant plant(model);
  const VectorJ q0 = vec({0.2, 0.5, -0.9});
  const VectorJ theta = model.is_flexible() ? VectorJ(q0 + vec({0.05, -0.04, 0.03})) : q0;
  plant.set_state(q0, vec({0.5, -0.3, 0.8}), theta, vec({0.1, 0.2, -0.1}));
  const double e0 = plant.energy();
  const VectorJ zero = VectorJ::Zero(3);
  double drift = 0.0;
  for (int k = 0; k < static_cast<int>(std::lround(2.0 / dt)); ++k) {
    EXPECT_EQ(plant.advance(zero, zero, zero, dt), PlantStatus::Ok);
    drift = std::max(drift, std::abs(plant.energy() - e0));
  }
  return drift;
}

// The arm falls and swings through about 1 J; RK4's drift must be small and shrink at fourth order.
void expect_energy_conserved(const RobotModel& model) {
  const double coarse = energy_drift(model, 1e-3), half = energy_drift(model, 5e-4), fine = energy_drift(model, 2.5e-4);
  EXPECT_LT(fine, 2e-5);
  EXPECT_GT(coarse / half, 10.0);
  EXPECT_GT(half / fine, 10.0);
}

TEST(Plant, EnergyConservedFlexibleWithoutDampingFrictionOrInput) { expect_energy_conserved(undamped(paper3())); }

TEST(Plant, EnergyConservedRigid) { expect_energy_conserved(paper3().rigid()); }

TEST(Plant, ViscousFrictionDissipatesAtTheExpectedRate) {
  PlantOptions options;
  options.viscous_friction = vec({0.05, 0.02, 0.01});
  Plant plant(paper3().rigid(), options);
  const VectorJ qd = vec({0.6, -0.4, 0.9}), zero = VectorJ::Zero(3);
  plant.set_state(vec({0.1, 0.4, -0.5}), qd, vec({0, 0, 0}), zero);
  const double e0 = plant.energy();
  const double dt = 1e-6;
  plant.advance(zero, zero, zero, dt);
  const double expected = -(options.viscous_friction.cwiseProduct(qd.cwiseAbs2())).sum();
  EXPECT_NEAR((plant.energy() - e0) / dt, expected, 1e-4 * std::abs(expected));
}

TEST(Plant, RandomStatesMatchSpongEquations) {
  const RobotModel model = paper3();
  Plant plant(model);
  Dynamics dyn(model);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto random = [&](double scale) { return VectorJ(scale * VectorJ::NullaryExpr(3, [&] { return u(rng); })); };
  for (int trial = 0; trial < 20; ++trial) {
    const VectorJ q = random(1.5), qd = random(1.0), theta = q + random(0.1), thetad = qd + random(0.5);
    const VectorJ tau = random(1.5), zero = VectorJ::Zero(3);
    plant.set_state(q, qd, theta, thetad);
    const double dt = 1e-7;
    ASSERT_EQ(plant.advance(tau, zero, zero, dt), PlantStatus::Ok);
    VectorJ spring(3), motor_acc(3);
    for (int j = 0; j < 3; ++j) {
      const auto& f = model.links()[j].flexibility;
      spring[j] = f.stiffness * (theta[j] - q[j]) + f.damping * (thetad[j] - qd[j]);
      motor_acc[j] = (tau[j] - spring[j]) / f.rotor_inertia;
    }
    const VectorJ qdd = dyn.forward_dynamics(q, qd, spring);
    EXPECT_LT(((plant.qd() - qd) / dt - qdd).norm(), 1e-4 * (1.0 + qdd.norm()));
    EXPECT_LT(((plant.thetad() - thetad) / dt - motor_acc).norm(), 1e-4 * (1.0 + motor_acc.norm()));
  }
}

TEST(Plant, ResetHoldsStillUnderGravityTorque) {
  const RobotModel model = paper3();
  PlantOptions options;
  options.payload = 0.1;
  Plant plant(model, options);
  const VectorJ q0 = vec({0.3, 0.6, -0.4});
  plant.reset(q0);
  // The true gravity includes the payload; the spring already carries it.
  const VectorJ g = Dynamics(model.with_tool_payload(0.1)).gravity_torques(q0);
  const VectorJ zero = VectorJ::Zero(3);
  for (int k = 0; k < 500; ++k) plant.advance(g, zero, zero, 1e-3);
  EXPECT_LT((plant.q() - q0).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT(plant.qd().cwiseAbs().maxCoeff(), 1e-9);
}

TEST(Plant, SaturatesAtTauMax) {
  Plant plant(paper3());
  const VectorJ zero = VectorJ::Zero(3);
  plant.advance(vec({100.0, -100.0, 1.0}), zero, zero, 1e-3);
  EXPECT_EQ(plant.applied_torque(), vec({5.0, -5.0, 1.0}));
}

TEST(Plant, PayloadSwitchChangesGravity) {
  const RobotModel model = paper3();
  Plant plant(model);
  const int heavy = plant.prepare_payload(0.5);
  const VectorJ q0 = vec({0.0, 0.6, -0.4}), zero = VectorJ::Zero(3);
  plant.reset(q0);
  const VectorJ g = Dynamics(model).gravity_torques(q0);
  plant.select_payload(heavy);
  for (int k = 0; k < 50; ++k) plant.advance(g, zero, zero, 1e-3);
  // Holding torque for the bare arm no longer holds the loaded one: joint 2 sags.
  EXPECT_LT(plant.q()[1] - q0[1], -1e-4);
}

TEST(Plant, DivergenceKeepsStateAndReports) {
  Plant plant(paper3());
  const VectorJ q0 = plant.q(), zero = VectorJ::Zero(3);
  EXPECT_EQ(plant.advance(zero, zero, vec({1e9, 0, 0}), 1e-3), PlantStatus::Diverged);
  EXPECT_EQ(plant.q(), q0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(plant.advance(vec({nan, 0, 0}), zero, zero, 1e-3), PlantStatus::InvalidInput);
  EXPECT_EQ(plant.advance(zero, zero, zero, -1.0), PlantStatus::InvalidInput);
  EXPECT_EQ(plant.q(), q0);
}

TEST(Plant, RejectsBadOptions) {
  const RobotModel model = paper3();
  auto message = [&](PlantOptions o) {
    try {
      Plant p(model, o);
    } catch (const InvalidInputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  PlantOptions o;
  o.payload = -1.0;
  EXPECT_EQ(message(o), "plant.payload: must be finite and >= 0, got -1");
  o = PlantOptions();
  o.substeps = 0;
  EXPECT_EQ(message(o), "plant.substeps: must be in [1, 1000], got 0");
  o = PlantOptions();
  o.viscous_friction = vec({0.1, -0.2, 0.0});
  EXPECT_EQ(message(o), "plant.viscous_friction[1]: must be finite and >= 0, got -0.2");
  o = PlantOptions();
  o.coulomb_friction = vec({0.1});
  EXPECT_EQ(message(o), "plant.coulomb_friction: expected 3 values, got 1");
  Plant plant(model);
  EXPECT_THROW(plant.reset(vec({0.0, std::numeric_limits<double>::quiet_NaN(), 0.0})), InvalidInputError);
  EXPECT_THROW(plant.reset(vec({0.0, 0.0})), InvalidInputError);
}

// ---- holding brakes ----------------------------------------------------------------------------

// Zero torque from rest at q0 for `cycles` ms with every brake engaged at the start.
Plant braked_at_rest(const RobotModel& model, const VectorJ& q0, PlantOptions options, int cycles, int substeps = 1) {
  options.substeps = substeps;
  Plant plant(model, options);
  plant.reset(q0);
  for (int j = 0; j < model.dof(); ++j) plant.engage_brake(j);
  const VectorJ zero = VectorJ::Zero(model.dof());
  for (int k = 0; k < cycles; ++k) EXPECT_EQ(plant.advance(zero, zero, zero, 1e-3), PlantStatus::Ok) << k;
  return plant;
}

TEST(Plant, EngagedBrakesHoldTheArmWithTheMotorsOff) {
  const VectorJ q0 = vec({0.3, 0.6, -0.4});
  // Flexible: the brake carries the spring's gravity torque (within its compliance).
  const Plant flexible = braked_at_rest(paper3(), q0, PlantOptions(), 3000);
  EXPECT_LT((flexible.q() - q0).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT(flexible.thetad().cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_TRUE(flexible.braked().all());
  // Rigid: the brake holds the link itself, within its compliance (gravity / (J w_b^2), a few mrad).
  const Plant rigid = braked_at_rest(paper3().rigid(), q0, PlantOptions(), 3000);
  EXPECT_LT((rigid.q() - q0).cwiseAbs().maxCoeff(), 1e-2);
  EXPECT_LT(rigid.qd().cwiseAbs().maxCoeff(), 1e-4);
}

TEST(Plant, ABrakeBelowTheLoadSlipsAndOneAboveItHolds) {
  const RobotModel model = paper3().rigid();
  const VectorJ q0 = vec({0.0, 0.3, 0.0});  // joint 2 carries the arm's weight
  const double gravity = Dynamics(model).gravity_torques(q0)[1];
  PlantOptions weak;
  weak.brake_torque = vec({5.0, 0.5 * std::abs(gravity), 2.0});
  const Plant slipping = braked_at_rest(model, q0, weak, 500);
  EXPECT_GT(std::abs(slipping.q()[1] - q0[1]), 0.05) << "half the holding torque needed: the joint falls";
  PlantOptions strong;
  strong.brake_torque = vec({5.0, 1.2 * std::abs(gravity), 2.0});
  const Plant holding = braked_at_rest(model, q0, strong, 500);
  EXPECT_LT(std::abs(holding.q()[1] - q0[1]), 1e-2);
}

TEST(Plant, BrakedRunWithinMicroradianOfTenTimesFinerStep) {
  const VectorJ q0 = vec({0.3, 0.6, -0.4});
  for (const RobotModel& model : {paper3(), paper3().rigid()}) {
    const Plant coarse = braked_at_rest(model, q0, PlantOptions(), 1000, 1);
    const Plant fine = braked_at_rest(model, q0, PlantOptions(), 1000, 10);
    EXPECT_LT((coarse.q() - fine.q()).cwiseAbs().maxCoeff(), 1e-6);
  }
}

TEST(Plant, ResetReleasesTheBrakesAndBadBrakeOptionsAreRejected) {
  Plant plant(paper3());
  plant.engage_brake(1);
  EXPECT_TRUE(plant.braked()[1]);
  plant.reset(VectorJ::Zero(3));
  EXPECT_FALSE(plant.braked().any());
  PlantOptions o;
  o.brake_torque = vec({1.0, -1.0, 1.0});
  EXPECT_EQ(testing::invalid_input([&] { Plant p(paper3(), o); }), "plant.brake_torque[1]: must be finite and >= 0, got -1");
  o = PlantOptions();
  o.brake_frequency_hz = 0.0;
  EXPECT_EQ(testing::invalid_input([&] { Plant p(paper3(), o); }), "plant.brake_frequency_hz: must be in (0, 1e4] Hz, got 0");
}

TEST(Plant, AdvanceAllocatesNothing) {
  PlantOptions options;
  options.substeps = 2;
  options.coulomb_friction = vec({0.01, 0.01, 0.01});
  Plant plant(paper3(), options), rigid(paper3().rigid(), options);
  const VectorJ tau = vec({0.1, 1.0, 0.2}), zero = VectorJ::Zero(3);
  testing::AllocationCounter counter;
  for (int j = 0; j < 3; ++j) rigid.engage_brake(j);
  rigid.advance(tau, zero, zero, 1e-3);
  for (int k = 0; k < 1000; ++k) plant.advance(tau, zero, zero, 1e-3);
  plant.energy();
  for (int j = 0; j < 3; ++j) plant.engage_brake(j);
  for (int k = 0; k < 1000; ++k) plant.advance(tau, zero, zero, 1e-3);
  EXPECT_EQ(counter.count(), 0u);
}

}  // namespace
}  // namespace psofnn
