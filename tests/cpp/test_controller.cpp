#include <gtest/gtest.h>

#include <random>

#include "psofnn/control/controller.hpp"
#include "psofnn/io/loop_config.hpp"
#include "psofnn/io/yaml.hpp"
#include "robots.hpp"
#include "support.hpp"

namespace psofnn {
namespace {

using testing::paper3;

using testing::vec;

TrajectorySample sample(const VectorJ& q, const VectorJ& qd, const VectorJ& qdd) {
  TrajectorySample s;
  s.q = q;
  s.qd = qd;
  s.qdd = qdd;
  s.jerk = VectorJ::Zero(q.size());
  s.snap = VectorJ::Zero(q.size());
  return s;
}

// The measurement of an arm exactly on the reference (motor at the deflection carrying `link_torque`).
Measurement on_reference(const RobotModel& model, const TrajectorySample& ref, const VectorJ& link_torque) {
  Measurement m{ref.q, ref.qd, ref.q, ref.qd};
  for (int j = 0; j < model.dof(); ++j) {
    const double k = model.links()[j].flexibility.stiffness;
    if (k > 0.0) m.theta[j] += link_torque[j] / k;
  }
  return m;
}

PidOptions pid_options() {
  PidOptions o;
  o.kp = vec({40, 40, 10});
  o.ki = vec({20, 20, 5});
  o.kd = vec({1, 1, 0.3});
  return o;
}

TEST(Pid, OnReferenceGivesGravityFeedforward) {
  for (const RobotModel& model : {paper3(), paper3().rigid()}) {
    Pid pid(model, pid_options());
    const TrajectorySample ref = sample(vec({0.2, 0.5, -0.7}), vec({0.1, 0.2, 0.3}), VectorJ::Zero(3));
    const VectorJ g = Dynamics(model).gravity_torques(ref.q);
    const VectorJ tau = pid.compute(ref, on_reference(model, ref, g), 1e-3);
    EXPECT_LT((tau - g).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Pid, HandComputedProportionalIntegralDerivative) {
  const RobotModel model = paper3().rigid();
  PidOptions o = pid_options();
  o.gravity_feedforward = false;
  o.derivative_cutoff_hz = 50.0;
  Pid pid(model, o);
  const double dt = 1e-3;
  const TrajectorySample ref = sample(vec({0.1, 0.2, 0.3}), VectorJ::Zero(3), VectorJ::Zero(3));
  Measurement m{ref.q, VectorJ::Zero(3), ref.q, VectorJ::Zero(3)};
  EXPECT_LT(pid.compute(ref, m, dt).cwiseAbs().maxCoeff(), 1e-15);
  // A step of 0.01 rad in joint 1's error: P + I (one sample) + filtered D of the jump.
  m.q[1] = m.theta[1] = ref.q[1] - 0.01;
  const double a = 1.0 - std::exp(-2.0 * M_PI * 50.0 * dt);
  const double expected = 40.0 * 0.01 + 20.0 * 0.01 * dt + 1.0 * a * 0.01 / dt;
  EXPECT_NEAR(pid.compute(ref, m, dt)[1], expected, 1e-12);
  // Next cycle: same error, derivative decays by (1 - a), integral doubles.
  const double next = 40.0 * 0.01 + 20.0 * 0.02 * dt + 1.0 * (1.0 - a) * a * 0.01 / dt;
  EXPECT_NEAR(pid.compute(ref, m, dt)[1], next, 1e-12);
  pid.reset();
  EXPECT_NEAR(pid.compute(ref, m, dt)[1], 40.0 * 0.01 + 20.0 * 0.01 * dt, 1e-12);
}

TEST(Pid, LinkSidePdAddsTheFnnControllersMeasurements) {
  const RobotModel model = paper3();
  PidOptions o = pid_options();
  Pid plain(model, o);
  o.link_kp = vec({30, 20, 10});
  o.link_kd = vec({0.5, 0.4, 0.3});
  Pid linked(model, o);
  EXPECT_EQ(linked.parameters().size(), 15);
  EXPECT_EQ(linked.parameter_names()[9], "link_kp[0]");
  EXPECT_EQ(linked.parameter_names()[14], "link_kd[2]");
  const TrajectorySample ref = sample(vec({0.2, 0.5, -0.7}), vec({0.1, 0.2, 0.3}), VectorJ::Zero(3));
  Measurement m = on_reference(model, ref, Dynamics(model).gravity_torques(ref.q));
  // Link side off the reference, motor side on it: only the link-side PD (and the integral) see it.
  m.q += vec({0.01, -0.02, 0.03});
  m.qd += vec({0.1, 0.0, -0.2});
  const VectorJ extra = linked.compute(ref, m, 1e-3) - plain.compute(ref, m, 1e-3);
  const VectorJ expected = o.link_kp.cwiseProduct(ref.q - m.q) + o.link_kd.cwiseProduct(ref.qd - m.qd);
  EXPECT_LT((extra - expected).cwiseAbs().maxCoeff(), 1e-12);
  // The YAML reads back to the same controller; a lone link_kd is refused.
  const std::unique_ptr<Controller> back = io::read_controller(io::Key(io::write_controller(linked), "controller"), model);
  EXPECT_EQ(back->parameters(), linked.parameters());
  o.link_kp.resize(0);
  EXPECT_THROW(Pid(model, o), InvalidInputError);
}

TEST(Pid, AntiWindupStopsIntegratingWhileSaturated) {
  const RobotModel model = paper3().rigid();
  PidOptions o = pid_options();
  o.gravity_feedforward = false;
  o.ki = vec({100, 100, 100});
  Pid pid(model, o);
  const TrajectorySample ref = sample(vec({0, 0, 0}), VectorJ::Zero(3), VectorJ::Zero(3));
  Measurement m{vec({-0.5, 0, 0}), VectorJ::Zero(3), vec({-0.5, 0, 0}), VectorJ::Zero(3)};
  for (int k = 0; k < 5000; ++k) EXPECT_LE(pid.compute(ref, m, 1e-3)[0], 5.0);
  // Without anti-windup the integral would hold 0.5 * 5 s * 100 = 250 N m; once the error
  // reverses the output must leave saturation at once.
  m.q[0] = m.theta[0] = 0.05;
  EXPECT_LT(pid.compute(ref, m, 1e-3)[0], 5.0);
}

TEST(ComputedTorque, MatchesInverseDynamicsOnReference) {
  const RobotModel model = paper3().rigid();
  ComputedTorqueOptions o{vec({400, 400, 400}), vec({40, 40, 40}), {}, {}};
  ComputedTorque ct(model, o);
  Dynamics dyn(model);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const TrajectorySample ref = sample(vec({u(rng), u(rng), u(rng)}), vec({u(rng), u(rng), u(rng)}),
                                        vec({u(rng), u(rng), u(rng)}));
    const VectorJ expected = dyn.inverse_dynamics(ref.q, ref.qd, ref.qdd).cwiseMin(model.tau_max()).cwiseMax(-model.tau_max());
    EXPECT_LT((ct.compute(ref, on_reference(model, ref, VectorJ::Zero(3)), 1e-3) - expected).norm(), 1e-12);
  }
}

TEST(ComputedTorque, FlexibleAddsRotorInertiaThroughTheMotor) {
  const RobotModel model = paper3();
  ComputedTorqueOptions o{vec({400, 400, 400}), vec({40, 40, 40}), vec({40, 40, 10}), vec({1, 1, 0.3})};
  ComputedTorque ct(model, o);
  const TrajectorySample ref = sample(vec({0.1, 0.4, -0.5}), vec({0.2, -0.1, 0.3}), vec({0.5, 0.3, -0.2}));
  const VectorJ tau_link = Dynamics(model).inverse_dynamics(ref.q, ref.qd, ref.qdd);
  VectorJ expected = tau_link;
  for (int j = 0; j < 3; ++j) expected[j] += model.links()[j].flexibility.rotor_inertia * ref.qdd[j];
  EXPECT_LT((ct.compute(ref, on_reference(model, ref, tau_link), 1e-3) - expected).norm(), 1e-12);
  EXPECT_EQ(ct.parameters().size(), 12);
  EXPECT_EQ(ComputedTorque(model.rigid(), o).parameters().size(), 6);
}

FuzzyNeuralNetwork network(int dof, std::uint64_t seed = 4) {
  FuzzyNeuralNetwork net(2 * dof, 15, dof, seed);
  Eigen::VectorXd upper = Eigen::VectorXd::Constant(2 * dof, 0.05);
  net.initialize_from_ranges(-upper, upper);
  Eigen::VectorXd p = net.parameters();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 0.2);
  for (Eigen::Index i = p.size() - 15 * dof; i < p.size(); ++i) p[i] = n(rng);  // non-zero weights
  net.set_parameters(p);
  return net;
}

// One network per joint (2 inputs, 5 rules, 1 output) with non-zero weights.
std::vector<FuzzyNeuralNetwork> per_joint_networks(int dof) {
  FnnNetworkOptions o;
  o.rules = 5;
  o.per_joint = true;
  std::vector<FuzzyNeuralNetwork> networks = make_controller_networks(dof, o);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, 0.2);
  for (FuzzyNeuralNetwork& net : networks) {
    Eigen::VectorXd p = net.parameters();
    for (Eigen::Index i = p.size() - 5; i < p.size(); ++i) p[i] = n(rng);
    net.set_parameters(p);
  }
  return networks;
}

// The FNN controller's gains of these tests, gravity fed forward.
FnnControllerOptions fnn_options(double learning_rate, const VectorJ& ki = VectorJ()) {
  FnnControllerOptions o{vec({40, 40, 10}), vec({1, 1, 0.3}), learning_rate, true};
  o.ki = ki;
  return o;
}

TEST(FnnController, PdPlusNetworkTorque) {
  const RobotModel model = paper3();
  FuzzyNeuralNetwork net = network(3);
  const FnnControllerOptions o = fnn_options(0.0);
  FnnController fnn(model, net, o);
  const TrajectorySample ref = sample(vec({0.2, 0.5, -0.7}), vec({0.1, 0.2, 0.3}), VectorJ::Zero(3));
  Measurement m = on_reference(model, ref, VectorJ::Zero(3));
  m.q += vec({0.01, -0.02, 0.005});
  m.qd += vec({-0.1, 0.05, 0.2});
  Eigen::VectorXd x(6);
  x << ref.q - m.q, ref.qd - m.qd;
  const VectorJ y = net.forward(x);
  const VectorJ g = Dynamics(model).gravity_torques(ref.q);
  VectorJ expected(3);
  for (int j = 0; j < 3; ++j) {
    const double theta_ref = ref.q[j] + (g[j] + y[j]) / model.links()[j].flexibility.stiffness;
    expected[j] = g[j] + y[j] + o.kp[j] * (theta_ref - m.theta[j]) + o.kd[j] * (ref.qd[j] - m.thetad[j]);
  }
  EXPECT_LT((fnn.compute(ref, m, 1e-3) - expected).norm(), 1e-12);
  EXPECT_LT((fnn.fnn_torque() - y).norm(), 1e-15);
}

TEST(FnnController, APerJointNetworkSeesOnlyItsJointsErrorAndRate) {
  const RobotModel model = paper3();
  std::vector<FuzzyNeuralNetwork> nets = per_joint_networks(3);
  FnnController fnn(model, nets, fnn_options(0.0));
  // 5 n M parameters: linear in the joints at a fixed number of rules per joint's plane.
  EXPECT_EQ(fnn.parameters().size(), 6 + 1 + 3 * (2 * 2 * 5 + 5));
  const TrajectorySample ref = sample(vec({0.2, 0.5, -0.7}), vec({0.1, 0.2, 0.3}), VectorJ::Zero(3));
  Measurement m = on_reference(model, ref, VectorJ::Zero(3));
  m.q += vec({0.01, -0.02, 0.005});
  m.qd += vec({-0.1, 0.05, 0.2});
  fnn.compute(ref, m, 1e-3);
  const VectorJ y = fnn.fnn_torque();
  for (int j = 0; j < 3; ++j) {
    const Eigen::Vector2d x(ref.q[j] - m.q[j], ref.qd[j] - m.qd[j]);
    EXPECT_EQ(y[j], nets[j].forward(x)[0]) << j;
  }
  // Another joint's error moves only that joint's network torque.
  m.q[1] += 0.03;
  m.qd[1] -= 0.2;
  fnn.compute(ref, m, 1e-3);
  EXPECT_EQ(fnn.fnn_torque()[0], y[0]);
  EXPECT_EQ(fnn.fnn_torque()[2], y[2]);
  EXPECT_NE(fnn.fnn_torque()[1], y[1]);
}

// The network's rate inputs through the first-order low-pass, from 0 at reset; the errors unfiltered.
TEST(FnnController, RateCutoffLowPassesTheNetworksRateInputsOnly) {
  const RobotModel model = paper3();
  std::vector<FuzzyNeuralNetwork> nets = per_joint_networks(3);
  FnnControllerOptions o = fnn_options(0.0);
  o.rate_cutoff_hz = 20.0;
  FnnController fnn(model, nets, o);
  const TrajectorySample ref = sample(vec({0.2, 0.5, -0.7}), vec({0.1, 0.2, 0.3}), VectorJ::Zero(3));
  Measurement m = on_reference(model, ref, VectorJ::Zero(3));
  m.q += vec({0.01, -0.02, 0.005});
  m.qd += vec({-0.1, 0.05, 0.2});
  const double dt = 1e-3, a = 1.0 - std::exp(-2.0 * M_PI * 20.0 * dt);
  const auto expect_rate = [&](double fraction) {
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector2d x(ref.q[j] - m.q[j], fraction * (ref.qd[j] - m.qd[j]));
      EXPECT_NEAR(fnn.fnn_torque()[j], nets[j].forward(x)[0], 1e-12) << j;
    }
  };
  fnn.compute(ref, m, dt);
  expect_rate(a);
  fnn.compute(ref, m, dt);
  expect_rate(1.0 - (1.0 - a) * (1.0 - a));
  for (int k = 0; k < 2000; ++k) fnn.compute(ref, m, dt);
  expect_rate(1.0);  // settled: the unfiltered input
  fnn.reset();
  fnn.compute(ref, m, dt);
  expect_rate(a);
  o.rate_cutoff_hz = -1.0;
  EXPECT_NE(testing::invalid_input([&] { FnnController(model, nets, o); }).find("controller.rate_cutoff_hz"),
            std::string::npos);
}

TEST(FnnController, PerJointParametersRunByKindAndRoundTripThroughTheSpecAndTheFile) {
  const RobotModel model = paper3();
  FnnController fnn(model, per_joint_networks(3), fnn_options(0.01));
  const std::vector<std::string> names = fnn.parameter_names();
  EXPECT_EQ(names[7], "network[0].centre[0][0]");
  EXPECT_EQ(names[7 + 10], "network[1].centre[0][0]");
  EXPECT_EQ(names[7 + 30], "network[0].width[0][0]");
  EXPECT_EQ(names[7 + 60], "network[0].weight[0][0]");
  EXPECT_EQ(names.back(), "network[2].weight[4][0]");
  // The network part scatters to each network's own layout and back.
  Eigen::VectorXd p = fnn.parameters();
  for (Eigen::Index i = 7; i < p.size(); ++i) p[i] += i >= 37 && i < 67 ? 1e-3 : 1e-2;
  fnn.set_parameters(p);
  EXPECT_EQ(fnn.parameters(), p);
  EXPECT_EQ(fnn.network_parameters(), p.tail(p.size() - 7));
  EXPECT_EQ(fnn.networks()[1].parameters()[0], p[7 + 10]);
  EXPECT_EQ(fnn.networks()[1].parameters()[10], p[7 + 40]);
  EXPECT_EQ(fnn.networks()[1].parameters()[20], p[7 + 65]);
  EXPECT_EQ(make_controller(fnn.spec(), model)->parameters(), p);
  const YAML::Node file = io::write_controller(fnn);
  ASSERT_TRUE(file["network"].IsSequence());
  EXPECT_EQ(file["network"].size(), 3u);
  const auto back = io::read_controller(io::Key(file, "controller"), model);
  EXPECT_EQ(back->parameters(), p);
  EXPECT_EQ(io::emit_yaml(io::write_controller(*back)), io::emit_yaml(file));
  // A width <= 0 is refused naming its entry, and nothing changes.
  Eigen::VectorXd bad = p;
  bad[7 + 45] = 0.0;
  try {
    fnn.set_parameters(bad);
    ADD_FAILURE();
  } catch (const InvalidInputError& e) {
    EXPECT_STREQ(e.what(), "FnnController.set_parameters[52] (network[1].width[2][1]): must be > 0, got 0");
  }
  EXPECT_EQ(fnn.parameters(), p);
  EXPECT_EQ(fnn.network_parameters(), p.tail(p.size() - 7));
}

TEST(FnnController, PerJointNetworksOfTheWrongCountOrShapeAreRefusedNamingTheNetwork) {
  const RobotModel model = paper3();
  std::vector<FuzzyNeuralNetwork> nets = per_joint_networks(3);
  nets.pop_back();
  testing::expect_invalid([&] { (void)FnnController(model, nets, fnn_options(0.0)); },
                          "controller.network: must be one network or one per joint (3), got this many, got 2");
  nets.push_back(FuzzyNeuralNetwork(3, 5, 1));
  testing::expect_invalid([&] { (void)FnnController(model, nets, fnn_options(0.0)); },
                          "controller.network[2].inputs: must be 2, got 3");
  nets.back() = FuzzyNeuralNetwork(2, 5, 2);
  testing::expect_invalid([&] { (void)FnnController(model, nets, fnn_options(0.0)); },
                          "controller.network[2].outputs: must be 1, got 2");
  // The file names the same keys.
  YAML::Node file = io::write_controller(FnnController(model, per_joint_networks(3), fnn_options(0.0)));
  file["network"][1]["inputs"] = 4;
  testing::expect_invalid([&] { (void)io::read_controller(io::Key(file, "controller"), model); },
                          "controller.network[1]");
}

TEST(FnnController, FeedbackErrorLearningTakesOverTheFeedback) {
  const RobotModel model = paper3().rigid();
  FnnControllerOptions o{vec({40, 40, 10}), vec({1, 1, 0.3}), 0.05, false};
  const TrajectorySample ref = sample(vec({0.2, 0.5, -0.7}), VectorJ::Zero(3), VectorJ::Zero(3));
  Measurement m{ref.q - vec({0.01, 0.02, -0.01}), VectorJ::Zero(3), ref.q - vec({0.01, 0.02, -0.01}), VectorJ::Zero(3)};
  const VectorJ feedback = vec({0.4, 0.8, -0.1});  // kp times the motor error
  for (const bool per_joint : {false, true}) {
    SCOPED_TRACE(per_joint ? "per joint" : "coupled");
    FnnController fnn = per_joint ? FnnController(model, per_joint_networks(3), o) : FnnController(model, network(3), o);
    fnn.compute(ref, m, 1e-3);
    const VectorJ y0 = fnn.fnn_torque();
    for (int k = 0; k < 400; ++k) fnn.compute(ref, m, 1e-3);
    // The network output moved along the feedback torque it learns from; a per-joint network along
    // its own joint's.
    EXPECT_GT((fnn.fnn_torque() - y0).dot(feedback), 0.05);
    if (per_joint) {
      for (int j = 0; j < 3; ++j) EXPECT_GT((fnn.fnn_torque()[j] - y0[j]) * feedback[j], 1e-3) << j;
    }
    // reset() restores the configured networks.
    fnn.reset();
    fnn.compute(ref, m, 1e-3);
    EXPECT_LT((fnn.fnn_torque() - y0).norm(), 1e-15);
  }
}

TEST(FnnController, IntegralActionAddsTheIntegratedLinkErrorAndStopsWhenSaturated) {
  const RobotModel model = paper3();
  FnnController plain(model, network(3), fnn_options(0.0));
  FnnController integral(model, network(3), fnn_options(0.0, vec({20, 20, 5})));
  const TrajectorySample ref = sample(vec({0.2, 0.5, -0.7}), VectorJ::Zero(3), VectorJ::Zero(3));
  Measurement m = on_reference(model, ref, Dynamics(model).gravity_torques(ref.q));
  const VectorJ error = vec({0.01, -0.02, 0.005});
  m.q -= error;
  const double dt = 1e-3;
  for (int k = 1; k <= 50; ++k) {
    const VectorJ expected = plain.compute(ref, m, dt) + vec({20, 20, 5}).cwiseProduct(error) * (k * dt);
    EXPECT_LT((integral.compute(ref, m, dt) - expected).cwiseAbs().maxCoeff(), 1e-12) << k;
  }
  integral.reset();
  const VectorJ first = plain.compute(ref, m, dt) + vec({20, 20, 5}).cwiseProduct(error) * dt;
  EXPECT_LT((integral.compute(ref, m, dt) - first).cwiseAbs().maxCoeff(), 1e-12);
  // Near the torque limit the integral stops growing (conditional integration): how long the error
  // pushed there does not change how soon the command comes off once the error reverses (a
  // wound-up integral would take longer).
  auto cycles_off_the_limit = [&](int pushed_cycles) {
    FnnController c(model, network(3), fnn_options(0.0, vec({1e3, 1e3, 1e3})));
    Measurement pushed = m;
    for (int k = 0; k < pushed_cycles; ++k) c.compute(ref, pushed, dt);
    // Within one integration step (ki |e| dt <= 0.02 N m) of the limit.
    EXPECT_LT((model.tau_max() - c.compute(ref, pushed, dt).cwiseAbs()).maxCoeff(), 0.021);
    pushed.q += 2.0 * error;
    int cycles = 1;
    const VectorJ margin = model.tau_max().array() - 0.1;
    while (cycles < 10000 && (c.compute(ref, pushed, dt).cwiseAbs().array() >= margin.array()).any()) ++cycles;
    return cycles;
  };
  const int cycles = cycles_off_the_limit(1000);
  EXPECT_LT(cycles, 100);
  EXPECT_EQ(cycles_off_the_limit(3000), cycles);
}

TEST(Controllers, GainsAreWrittenUnderTheirBlockNamesInTheFilesOrder) {
  const RobotModel model = paper3();
  PidOptions o = pid_options();
  o.link_kp = vec({0, 0, 0.5});
  o.link_kd = vec({0, 0.25, 0});
  EXPECT_EQ(io::emit_yaml(io::write_controller(Pid(model, o))),
            "type: pid\nkp: [40, 40, 10]\nki: [20, 20, 5]\nkd: [1, 1, 0.3]\nlink_kp: [0, 0, 0.5]\n"
            "link_kd: [0, 0.25, 0]\nderivative_cutoff_hz: 100\ngravity_feedforward: true\n");
  const ComputedTorqueOptions ct{vec({400, 400, 400}), vec({40, 40, 40}), vec({40, 40, 10}), vec({1, 1, 0.3})};
  EXPECT_EQ(io::emit_yaml(io::write_controller(ComputedTorque(model, ct))),
            "type: computed_torque\nkp: [400, 400, 400]\nkd: [40, 40, 40]\nmotor_kp: [40, 40, 10]\n"
            "motor_kd: [1, 1, 0.3]\n");
  // A rigid model has no motor side, so no motor gains.
  EXPECT_EQ(io::emit_yaml(io::write_controller(ComputedTorque(model.rigid(), ct))),
            "type: computed_torque\nkp: [400, 400, 400]\nkd: [40, 40, 40]\n");
  const std::string fnn = io::emit_yaml(io::write_controller(
      FnnController(model, network(3), fnn_options(0.01))));
  EXPECT_EQ(fnn.rfind("type: fnn\nkp: [40, 40, 10]\nkd: [1, 1, 0.3]\nlearning_rate: 0.01\n"
                      "gravity_feedforward: true\nlearning: {", 0), 0u) << fnn;
  const std::string fnn_i =
      io::emit_yaml(io::write_controller(FnnController(model, network(3), fnn_options(0.01, vec({20, 20, 5})))));
  EXPECT_EQ(fnn_i.rfind("type: fnn\nkp: [40, 40, 10]\nkd: [1, 1, 0.3]\nki: [20, 20, 5]\nlearning_rate: 0.01\n", 0), 0u)
      << fnn_i;
}

TEST(Controllers, ParametersRoundTripNamesAndBounds) {
  const RobotModel model = paper3();
  std::vector<std::unique_ptr<Controller>> controllers;
  controllers.push_back(std::make_unique<Pid>(model, pid_options()));
  controllers.push_back(std::make_unique<ComputedTorque>(
      model, ComputedTorqueOptions{vec({400, 400, 400}), vec({40, 40, 40}), vec({40, 40, 10}), vec({1, 1, 0.3})}));
  controllers.push_back(
      std::make_unique<FnnController>(model, network(3), fnn_options(0.01)));
  controllers.push_back(std::make_unique<FnnController>(model, network(3), fnn_options(0.01, vec({20, 20, 5}))));
  controllers.push_back(std::make_unique<FnnController>(model, per_joint_networks(3), fnn_options(0.01)));
  EXPECT_EQ(controllers[3]->parameter_names()[6], "ki[0]");
  EXPECT_EQ(controllers[3]->parameter_names()[9], "learning_rate");
  EXPECT_EQ(controllers[3]->parameters()[9], 0.01);
  for (auto& c : controllers) {
    SCOPED_TRACE(c->parameter_names().front() + " of " + std::to_string(c->parameters().size()));
    const Eigen::VectorXd p = c->parameters();
    EXPECT_EQ(c->parameter_names().size(), static_cast<std::size_t>(p.size()));
    // The blocks tile the parameters, each scale one magnitude per entry (none for a learning rate).
    Eigen::Index total = 0;
    for (const ParameterBlock& b : c->parameter_blocks()) {
      total += b.size();
      EXPECT_EQ(b.scale.size(), b.kind == ParameterKind::LearningRate ? 0 : b.size()) << b.name;
      EXPECT_TRUE((b.scale.array() >= 0.0).all()) << b.name;
    }
    EXPECT_EQ(total, p.size());
    Eigen::VectorXd q = p;
    q[1] *= 1.5;
    c->set_parameters(q);
    EXPECT_EQ(c->parameters(), q);
    // The YAML form reads back to the same parameters, bit for bit.
    EXPECT_EQ(io::read_controller(io::Key(io::write_controller(*c), "controller"), model)->parameters(), q);
    q[1] = -1.0;
    try {
      c->set_parameters(q);
      ADD_FAILURE() << "negative gain accepted";
    } catch (const InvalidInputError& e) {
      EXPECT_NE(std::string(e.what()).find("(kp[1]): must be finite and >= 0, got -1"), std::string::npos) << e.what();
    }
    EXPECT_THROW(c->set_parameters(p.head(2)), InvalidInputError);
  }
  // A non-positive FNN width is rejected by the network.
  Eigen::VectorXd q = controllers[2]->parameters();
  q[7 + 90] = 0.0;
  EXPECT_THROW(controllers[2]->set_parameters(q), InvalidInputError);
}

TEST(Controllers, OptionValidationNamesTheKey) {
  const RobotModel model = paper3();
  PidOptions o = pid_options();
  o.kp[2] = -1.0;
  try {
    Pid pid(model, o);
    ADD_FAILURE();
  } catch (const InvalidInputError& e) {
    EXPECT_STREQ(e.what(), "controller.kp[2]: must be finite and >= 0, got -1");
  }
  o = pid_options();
  o.kd = vec({1, 1});
  EXPECT_THROW(Pid(model, o), InvalidInputError);
  EXPECT_THROW(ComputedTorque(model, ComputedTorqueOptions{vec({1, 1, 1}), vec({1, 1, 1}), {}, {}}), InvalidInputError);
  EXPECT_THROW(FnnController(model, FuzzyNeuralNetwork(5, 3, 3), FnnControllerOptions{vec({1, 1, 1}), vec({1, 1, 1}), 0, true}),
               InvalidInputError);
  EXPECT_THROW(FnnController(model, network(3), FnnControllerOptions{vec({1, 1, 1}), vec({1, 1, 1}), -0.1, true}),
               InvalidInputError);
  try {
    FnnController fnn(model, network(3), fnn_options(0.0, vec({1, -1, 1})));
    ADD_FAILURE();
  } catch (const InvalidInputError& e) {
    EXPECT_STREQ(e.what(), "controller.ki[1]: must be finite and >= 0, got -1");
  }
  EXPECT_THROW(FnnController(model, network(3), fnn_options(0.0, vec({1, 1}))), InvalidInputError);
}

// Every addition of the motor-side law on.
CollocatedOptions collocated_all() {
  CollocatedOptions c;
  c.flatness_feedforward = true;
  c.torque_kp = vec({0.5, 0.5, 0.5});
  c.torque_kd = vec({0.01, 0.01, 0.005});
  c.payload_estimate = true;
  return c;
}

TEST(Controllers, ComputeAllocatesNothing) {
  const RobotModel model = paper3();
  Pid pid(model, pid_options());
  PidOptions all = pid_options();
  all.collocated = collocated_all();
  Pid pid_all(model, all);
  FnnControllerOptions fnn_all_options = fnn_options(0.01, vec({20, 20, 5}));
  fnn_all_options.collocated = collocated_all();
  FnnController fnn_all(model, network(3), fnn_all_options);
  ComputedTorque ct(model, ComputedTorqueOptions{vec({400, 400, 400}), vec({40, 40, 40}), vec({40, 40, 10}), vec({1, 1, 0.3})});
  FnnController fnn(model, network(3), fnn_options(0.01));
  FnnController fnn_i(model, network(3), fnn_options(0.01, vec({20, 20, 5})));
  FnnController fnn_joint(model, per_joint_networks(3), fnn_all_options);
  FnnControllerOptions filtered_options = fnn_options(0.01);
  filtered_options.rate_cutoff_hz = 20.0;
  FnnController fnn_filtered(model, network(3), filtered_options);
  const TrajectorySample ref = sample(vec({0.2, 0.5, -0.7}), vec({0.1, 0.2, 0.3}), vec({0.1, 0.1, 0.1}));
  Measurement m = on_reference(model, ref, VectorJ::Zero(3));
  m.q[0] += 0.01;
  const Eigen::VectorXd p = fnn.parameters(), p_i = fnn_i.parameters();
  testing::AllocationCounter counter;
  for (int k = 0; k < 1000; ++k) {
    pid.compute(ref, m, 1e-3);
    ct.compute(ref, m, 1e-3);
    fnn.compute(ref, m, 1e-3);
    fnn_i.compute(ref, m, 1e-3);
    pid_all.compute(ref, m, 1e-3);
    fnn_all.compute(ref, m, 1e-3);
    fnn_joint.compute(ref, m, 1e-3);
    fnn_filtered.compute(ref, m, 1e-3);
  }
  fnn_filtered.reset();
  fnn_joint.set_parameters(fnn_joint.parameters());
  fnn_joint.reset();
  pid_all.set_parameters(pid_all.parameters());
  pid_all.reset();
  fnn_all.set_parameters(fnn_all.parameters());
  fnn_all.reset();
  fnn.set_parameters(p);
  fnn.reset();
  fnn_i.set_parameters(p_i);
  fnn_i.reset();
  pid.reset();
  EXPECT_EQ(counter.count(), 0u);
}

}  // namespace
}  // namespace psofnn
