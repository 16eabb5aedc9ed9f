// The motor-side law's additions: the flatness feed-forward, joint-torque feedback and the payload
// estimate (control/flatness_feedforward.hpp, payload_estimator.hpp, collocated_pd.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "psofnn/control/control_loop.hpp"
#include "psofnn/control/controller_spec.hpp"
#include "psofnn/io/loop_config.hpp"
#include "psofnn/io/yaml.hpp"
#include "psofnn/trajectory/quintic.hpp"
#include "robots.hpp"
#include "support.hpp"

namespace psofnn {
namespace {

using testing::config;
using testing::paper3;
using testing::vec;

// An exact plant (no payload, friction, disturbance or sensor noise) under a soft PID, with `extra`
// controller keys.
std::string exact_plant(const std::string& controller_extra) {
  return "plant: {flexible: true, payload: 0.0, substeps: 1}\n"
         "sensors: {noise: 0.0, velocity_cutoff_hz: 200, seed: 1}\n"
         "disturbances: {}\n"
         "controller: {type: pid, kp: [10, 10, 2.5], ki: [0, 0, 0], kd: [0.25, 0.25, 0.075]" +
         controller_extra + "}\n";
}

double max_link_error(const LoopLog& log) {
  return (log.q.topRows(log.size) - log.q_ref.topRows(log.size)).cwiseAbs().maxCoeff();
}

TEST(FlatnessFeedforward, DeflectionRateIsTheDeflectionsTimeDerivativeAlongTheReference) {
  const RobotModel model = paper3();
  const QuinticTrajectory move(vec({0, 0.3, -0.6}), vec({1.0, 0.9, -1.2}), 1.5);
  FlatnessFeedforward ff(model);
  Dynamics payload(model.with_tool_payload(0.2));
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> time(0.05, 1.45);
  constexpr double h = 1e-5;
  for (int trial = 0; trial < 50; ++trial) {
    const double t = time(rng);
    TrajectorySample s;
    move.sample(t - h, s);
    ff.compute(s, 0.2);
    const VectorJ before = ff.deflection, rate_before = ff.deflection_rate;
    move.sample(t + h, s);
    ff.compute(s, 0.2);
    const VectorJ after = ff.deflection, rate_after = ff.deflection_rate;
    move.sample(t, s);
    ff.compute(s, 0.2);
    // The link torque is the model's with the payload; the rates are the time derivatives.
    EXPECT_LT((ff.link_torque - payload.inverse_dynamics(s.q, s.qd, s.qdd)).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((ff.deflection_rate - (after - before) / (2 * h)).cwiseAbs().maxCoeff(), 1e-7) << "t " << t;
    // The motor torque drives the rotor through the deflection's second derivative.
    for (int j = 0; j < 3; ++j) {
      const JointFlexibility& f = model.links()[j].flexibility;
      const double acceleration = s.qdd[j] + (rate_after[j] - rate_before[j]) / (2 * h);
      const double expected = f.rotor_inertia * acceleration + f.stiffness * ff.deflection[j] + f.damping * ff.deflection_rate[j];
      // To first order in D/K: the rotor's B D tau_l''' / K^2 is left out (~1e-6 N m here).
      EXPECT_NEAR(ff.motor_torque[j], expected, 1e-5) << "t " << t << " joint " << j;
    }
  }
}

TEST(FlatnessFeedforward, MakesAnExactPlantTrackTheReference) {
  auto run = [](const std::string& extra) {
    auto loop = config("paper3_pid.yaml", exact_plant(extra)).make_loop();
    loop->run(3000);
    return max_link_error(loop->log());
  };
  // What is left is mostly the start: the quintic's jerk steps at t = 0, which no motor can follow
  // through a spring (the deflection's rate would have to jump).
  const double gravity_only = run(""), flat = run(", flatness_feedforward: true");
  EXPECT_LT(flat, 2e-4);
  EXPECT_GT(gravity_only, 40 * flat);
}

// The torque loop makes the rotor look 1 + torque_kp times lighter to the rest of the law: an arm
// with torque_kp = 1 moves as the same arm with half the rotor inertia and no torque loop, with
// link-side disturbances and flatness feed-forward (a motor-side disturbance would be divided too).
TEST(CollocatedPd, JointTorqueFeedbackDividesTheRotorInertia) {
  const std::string bump = "disturbances: {torques: [{type: step, amplitude: 0.5, joint: 1, side: link, start: 2.0, "
                           "stop: 2.05}, {type: sine, amplitude: 0.05, frequency_hz: 3, joint: all, side: link, stop: 1.5}]}\n";
  const io::LoopConfig lighter = config("paper3_pid.yaml", exact_plant(", flatness_feedforward: true") + bump);
  std::vector<JointFlexibility> halved;
  for (const LinkSpec& link : lighter.robot->links()) {
    halved.push_back(link.flexibility);
    halved.back().rotor_inertia /= 2.0;
  }
  const RobotModel light_model = lighter.robot->with_flexibility(halved);
  ControlLoop light(light_model, *lighter.reference, *make_controller(lighter.controller->spec(), light_model),
                    lighter.options);
  auto heavy = config("paper3_pid.yaml",
                      exact_plant(", flatness_feedforward: true, torque_kp: [1, 1, 1], torque_kd: [0, 0, 0]") + bump)
                   .make_loop();
  auto plain_loop = lighter.make_loop();
  light.run(3000);
  heavy->run(3000);
  plain_loop->run(3000);
  // Equal in continuous time; the torque loop samples the spring once a cycle (and its damping at the
  // filtered speeds), so at 1 kHz the arms are close, and far from the arm without the torque loop.
  const double to_light = (light.log().q - heavy->log().q).cwiseAbs().maxCoeff();
  const double to_plain = (plain_loop->log().q - heavy->log().q).cwiseAbs().maxCoeff();
  EXPECT_LT(to_light, 0.05 * to_plain);  // measured: 2.6e-4 rad against 0.016 rad
  // torque_kd adds its gain times K times the deflection rate's error.
  Pid plain(*lighter.robot, std::get<PidOptions>(lighter.controller->spec()));
  PidOptions o = std::get<PidOptions>(lighter.controller->spec());
  o.collocated.torque_kp = vec({0, 0, 0});
  o.collocated.torque_kd = vec({0.01, 0.02, 0.03});
  Pid rate(*lighter.robot, o);
  TrajectorySample s;
  lighter.reference->sample(0.0, s);
  Measurement m{s.q, vec({0.1, 0, 0}), s.q, vec({0, 0.2, 0.3})};
  const VectorJ difference = rate.compute(s, m, 1e-3) - plain.compute(s, m, 1e-3);
  for (int j = 0; j < 3; ++j) {
    const double k = lighter.robot->links()[j].flexibility.stiffness;
    EXPECT_NEAR(difference[j], -o.collocated.torque_kd[j] * k * (m.thetad[j] - m.qd[j]), 1e-12) << j;
  }
}

TEST(PayloadEstimator, ConvergesToAConstantUnknownPayloadWithinTwoPercent) {
  for (double payload : {0.05, 0.3}) {
    auto loop = config("paper3_pid.yaml", "plant: {flexible: true, payload: " + format_number(payload) +
                                              ", substeps: 1}\ncontroller: {type: pid, kp: [40, 40, 10], ki: [20, 20, 5], "
                                              "kd: [1.0, 1.0, 0.3], payload_estimate: true}\n")
                    .make_loop();
    loop->run(3000);
    EXPECT_NEAR(dynamic_cast<const Pid&>(loop->controller()).payload(), payload, 0.02 * payload);
  }
}

// The estimate stays in [0, payload_max] whatever the sensors say, and holds on a non-finite value.
TEST(PayloadEstimator, StaysBoundedUnderFailedSensors) {
  const RobotModel model = paper3();
  PayloadEstimator estimator(model, 50.0, 0.5);
  const VectorJ q = vec({0.2, 0.5, -0.7}), zero = VectorJ::Zero(3);
  const VectorJ g = Dynamics(model.with_tool_payload(0.2)).gravity_torques(q);
  Measurement m{q, zero, q, zero};
  for (int j = 0; j < 3; ++j) m.theta[j] += g[j] / model.links()[j].flexibility.stiffness;
  for (int k = 0; k < 2000; ++k) estimator.update(m, 1e-3);
  EXPECT_NEAR(estimator.mass(), 0.2, 1e-9);
  Measurement bad = m;
  bad.theta[1] = std::nan("");
  for (int k = 0; k < 100; ++k) EXPECT_EQ(estimator.update(bad, 1e-3), estimator.mass());
  EXPECT_NEAR(estimator.mass(), 0.2, 1e-9);
  // A stuck motor encoder far from the link: the estimate runs to a bound and stays there.
  for (double offset : {1.0, -1.0}) {
    bad = m;
    bad.theta[1] += offset;
    for (int k = 0; k < 2000; ++k) estimator.update(bad, 1e-3);
    EXPECT_EQ(estimator.mass(), offset > 0 ? 0.5 : 0.0);
  }
  estimator.reset();
  EXPECT_EQ(estimator.mass(), 0.0);
}

TEST(CollocatedPd, OptionsAreValidatedNamingTheKey) {
  const RobotModel model = paper3();
  PidOptions o;
  o.kp = vec({40, 40, 10});
  o.ki = vec({0, 0, 0});
  o.kd = vec({1, 1, 0.3});
  PidOptions bad = o;
  bad.collocated.torque_kp = vec({1, 1, 1});
  testing::expect_invalid([&] { Pid(model, bad); }, "controller.torque_kd: must be given together with torque_kp");
  bad.collocated.torque_kd = vec({0.1, -0.1, 0.1});
  testing::expect_invalid([&] { Pid(model, bad); }, "controller.torque_kd[1]: must be finite and >= 0, got -0.1");
  bad.collocated.torque_kd = vec({0.1, 0.1, 0.1});
  testing::expect_invalid([&] { Pid(model.rigid(), bad); }, "controller.torque_kp[0]: must be 0 on a rigid joint");
  bad = o;
  bad.collocated.payload_estimate = true;
  testing::expect_invalid([&] { Pid(model.rigid(), bad); }, "controller.payload_estimate: needs a flexible joint");
  bad.collocated.payload_max = 0.0;
  testing::expect_invalid([&] { Pid(model, bad); }, "controller.payload_max: must be finite and > 0 [kg], got 0");
  bad.collocated.payload_max = 1.0;
  bad.collocated.payload_rate = std::nan("");
  testing::expect_invalid([&] { Pid(model, bad); }, "controller.payload_rate: must be finite and >= 0");
  bad = o;
  bad.gravity_feedforward = false;
  bad.collocated.flatness_feedforward = true;
  testing::expect_invalid([&] { Pid(model, bad); }, "controller.flatness_feedforward: needs gravity_feedforward");
}

// The searched parameters of the additions follow the controller's own; a config round-trips them.
TEST(CollocatedPd, ParametersAndConfigKeysRoundTrip) {
  const RobotModel model = paper3();
  const std::string keys = "torque_kp: [0.5, 0.5, 0.25], torque_kd: [0.01, 0.01, 0.005], payload_estimate: true, "
                           "payload_rate: 3, payload_max: 0.8, flatness_feedforward: true";
  for (const std::string& controller :
       {"{type: pid, kp: [40, 40, 10], kd: [1, 1, 0.3], " + keys + "}",
        "{type: fnn, kp: [40, 40, 10], kd: [1, 1, 0.3], learning_rate: 0.01, " + keys +
            ", network: {rules: 3, seed: 1}}"}) {
    SCOPED_TRACE(controller);
    const auto c = io::read_controller(io::Key(io::parse_yaml(controller, "<test>"), "controller"), model);
    const std::vector<std::string> names = c->parameter_names();
    const int first = controller.find("fnn") != std::string::npos ? 6 : 9;
    EXPECT_EQ(names[first], "torque_kp[0]");
    EXPECT_EQ(names[first + 3], "torque_kd[0]");
    EXPECT_EQ(names[first + 6], "payload_rate");
    EXPECT_EQ(c->parameters()[first + 6], 3.0);
    Eigen::VectorXd p = c->parameters();
    p[first + 6] = 4.5;
    p[first + 4] = 0.02;
    c->set_parameters(p);
    const auto back = io::read_controller(io::Key(io::write_controller(*c), "controller"), model);
    EXPECT_EQ(back->parameters(), p);
    EXPECT_NE(io::emit_yaml(io::write_controller(*back)).find("payload_max: 0.8"), std::string::npos);
  }
}

}  // namespace
}  // namespace psofnn
