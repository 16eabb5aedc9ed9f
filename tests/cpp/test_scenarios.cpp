#include <gtest/gtest.h>

#include <functional>
#include <limits>
#include <random>

#include "psofnn/io/cases_file.hpp"
#include "psofnn/planning/planner.hpp"
#include "robots.hpp"
#include "support.hpp"

namespace psofnn {
namespace {

const Eigen::Vector3d kStart(0.0, 0.3, -0.6);
const Eigen::Vector3d kGoal(1.0, 0.9, -1.2);
const Move kPlanned{kStart, kGoal, 1.5};

PlannerOptions small(const std::string& method, int scenarios) {
  PlannerOptions o;
  o.method = plan_method_from_string(method);
  o.pso.particles = 4;
  o.pso.iterations = 2;
  o.family.count = scenarios;
  return o;
}


TEST(ScenarioFamily, DrawsTheNominalFirstThenTheSameSetForTheSameSeed) {
  ScenarioFamily family;
  family.count = 5;
  const RobotModel robot = testing::paper3();
  const std::vector<ScenarioPerturbation> a = family.draw(robot, kPlanned), b = family.draw(robot, kPlanned);
  ASSERT_EQ(a.size(), 5u);
  EXPECT_EQ(a[0].name, "nominal");
  EXPECT_FALSE(a[0].payload.has_value());
  EXPECT_EQ(a[0].stiffness_scale.size(), 0);
  for (std::size_t k = 1; k < a.size(); ++k) {
    EXPECT_EQ(*a[k].payload, *b[k].payload);
    EXPECT_EQ(a[k].stiffness_scale, b[k].stiffness_scale);
    EXPECT_EQ(*a[k].sensor_seed, *b[k].sensor_seed);
    EXPECT_GE(*a[k].payload, family.payload.min);
    EXPECT_LE(*a[k].payload, family.payload.max);
    for (int j = 0; j < 3; ++j) {
      EXPECT_GE(a[k].stiffness_scale[j], family.stiffness_scale.min);
      EXPECT_LE(a[k].stiffness_scale[j], family.stiffness_scale.max);
      EXPECT_GE(a[k].damping_scale[j], family.damping_scale.min);
      EXPECT_LE(a[k].damping_scale[j], family.damping_scale.max);
    }
    EXPECT_GE(a[k].ripple_phase, family.ripple_phase.min);
    EXPECT_LE(a[k].ripple_phase, family.ripple_phase.max);
  }
  EXPECT_NE(*a[1].payload, *a[2].payload);
  family.seed += 1;
  EXPECT_NE(*family.draw(robot, kPlanned)[1].payload, *a[1].payload);
}

// The held-out set lies outside the default tuning ranges wherever a range exists.
TEST(ScenarioFamily, HeldOutCasesLieOutsideTheDefaultRanges) {
  const ScenarioFamily family;
  const auto outside = [](double v, const Interval& i) { return v < i.min || v > i.max; };
  for (const ScenarioPerturbation& c : held_out_cases(3)) {
    SCOPED_TRACE(c.name);
    if (c.payload) EXPECT_TRUE(outside(*c.payload, family.payload));
    if (c.stiffness_scale.size()) EXPECT_TRUE(outside(c.stiffness_scale[0], family.stiffness_scale));
    if (c.damping_scale.size()) EXPECT_TRUE(outside(c.damping_scale[0], family.damping_scale));
    if (c.ripple_scale != 1.0) EXPECT_TRUE(outside(c.ripple_scale, family.ripple_scale));
    if (c.ripple_phase != 0.0) EXPECT_TRUE(outside(c.ripple_phase, family.ripple_phase));
    if (c.ripple_frequency_scale != 1.0) EXPECT_TRUE(outside(c.ripple_frequency_scale, family.ripple_frequency_scale));
    if (c.sensor_seed) EXPECT_LT(*c.sensor_seed, 1'000'000u);  // drawn seeds start at 1e6
  }
}

TEST(ScenarioPerturbation, ChangesThePlantTheRippleTheSeedsAndTheHold) {
  const RobotModel robot = testing::paper3();
  LoopOptions o;
  o.steps = 100;
  TorqueDisturbance ripple;
  ripple.amplitude = 0.05;
  ripple.frequency_hz = 3.0;
  o.disturbances.torques.push_back(ripple);
  ScenarioPerturbation p;
  p.payload = 0.3;
  p.stiffness_scale = testing::vec({0.5, 1.0, 2.0});
  p.damping_scale = testing::vec({2.0, 1.0, 1.0});
  p.coulomb_friction = testing::vec({0.01, 0.02, 0.03});
  p.ripple_scale = 2.0;
  p.ripple_phase = 1.0;
  p.ripple_frequency_scale = 1.5;
  p.sensor_seed = 9;
  p.extra_hold = 0.05;
  const PerturbedScenario s = perturb(robot, o, p);
  EXPECT_EQ(s.model.links()[0].flexibility.stiffness, 0.5 * robot.links()[0].flexibility.stiffness);
  EXPECT_EQ(s.model.links()[2].flexibility.stiffness, 2.0 * robot.links()[2].flexibility.stiffness);
  EXPECT_EQ(s.model.links()[0].flexibility.damping, 2.0 * robot.links()[0].flexibility.damping);
  EXPECT_EQ(s.options.plant.payload, 0.3);
  EXPECT_EQ(s.options.plant.coulomb_friction, p.coulomb_friction);
  EXPECT_EQ(s.options.disturbances.torques[0].amplitude, 0.1);
  EXPECT_EQ(s.options.disturbances.torques[0].phase, 1.0);
  EXPECT_EQ(s.options.disturbances.torques[0].frequency_hz, 4.5);
  EXPECT_EQ(s.options.sensors.seed, 9u);
  EXPECT_EQ(s.options.disturbances.seed, 10u);
  EXPECT_EQ(s.options.steps, 150);
}

TEST(ScenarioPerturbation, RejectsBadValuesNamingTheField) {
  const RobotModel robot = testing::paper3();
  ScenarioPerturbation p;
  p.name = "x";
  p.payload = -1.0;
  EXPECT_NE(testing::invalid_input([&] { perturb(robot, LoopOptions(), p); }).find("perturbation 'x'.payload"), std::string::npos);
  p.payload.reset();
  p.stiffness_scale = testing::vec({1.0, 0.0, 1.0});
  EXPECT_NE(testing::invalid_input([&] { p.validate(3); }).find("stiffness_scale[1]"), std::string::npos);
  p.stiffness_scale = testing::vec({1.0, 1.0});
  EXPECT_NE(testing::invalid_input([&] { p.validate(3); }).find("expected 3 values"), std::string::npos);
  p.stiffness_scale = VectorJ();
  p.ripple_frequency_scale = 0.0;
  EXPECT_NE(testing::invalid_input([&] { p.validate(3); }).find("ripple_frequency_scale"), std::string::npos);
  ScenarioFamily f;
  f.count = 0;
  EXPECT_NE(testing::invalid_input([&] { f.validate(3); }).find("family.count"), std::string::npos);
  f.count = 2;
  f.payload = {0.3, 0.1};
  EXPECT_NE(testing::invalid_input([&] { f.validate(3); }).find("family.payload.max"), std::string::npos);
  PlannerOptions o;
  o.family.worst_weight = -1.0;
  EXPECT_NE(testing::invalid_input([&] { Planner(robot, o); }).find("worst_weight"), std::string::npos);
}

TEST(ScenarioPerturbation, CasesFileRoundTripsAndNamesBadKeys) {
  const std::vector<ScenarioPerturbation> cases = held_out_cases(3);
  const std::vector<ScenarioPerturbation> back = io::parse_perturbations(io::perturbations_to_yaml(cases), 3);
  ASSERT_EQ(back.size(), cases.size());
  for (std::size_t i = 0; i < cases.size(); ++i) EXPECT_EQ(back[i].describe(), cases[i].describe());
  EXPECT_EQ(*io::parse_perturbations("- {name: a, payload: 0.2, damping_scale: 2}", 3)[0].payload, 0.2);
  EXPECT_EQ(io::parse_perturbations("- {name: a, damping_scale: 2}", 3)[0].damping_scale, testing::vec({2, 2, 2}));
  EXPECT_NE(testing::invalid_input([] { io::parse_perturbations("- {name: a, mass: 1}", 3); }).find("cases[0].mass: unknown key"),
            std::string::npos);
  EXPECT_NE(testing::invalid_input([] { io::parse_perturbations("- {payload: 1}", 3); }).find("cases[0].name: missing"),
            std::string::npos);
  EXPECT_NE(testing::invalid_input([] { io::parse_perturbations("- {name: a, payload: -1}", 3); }).find("cases[0].payload"),
            std::string::npos);
  EXPECT_NE(testing::invalid_input([] { io::parse_perturbations("- {name: a, stiffness_scale: [1, 2]}", 3); })
                .find("cases[0].stiffness_scale"),
            std::string::npos);
  EXPECT_NE(testing::invalid_input([] { io::parse_perturbations("[]", 3); }).find("at least one"), std::string::npos);
  EXPECT_NE(testing::invalid_input([] { io::parse_perturbations("{a: 1}", 3); }).find("must be a list"), std::string::npos);
  EXPECT_NE(testing::invalid_input([] { io::load_perturbations("/nonexistent/cases.yaml", 3); }).find("cannot be opened"),
            std::string::npos);
}

TEST(ScenarioPerturbation, HoldFamiliesSetTheLoopsEventsAndEncoders) {
  const RobotModel robot = testing::paper3();
  LoopOptions o;
  o.steps = 2001;
  o.hold_start = 1.0;
  o.sensors.link_noise = 2e-5;
  o.sensors.motor_noise = 3e-5;
  ScenarioPerturbation p;
  p.name = "x";
  p.bump = TorquePulse{0.25, 0.05, 2, 1.5};
  p.payload_change = PayloadChange{0.5, 0.3};
  p.encoder_counts = 4096;
  p.delay_cycles = 2;
  p.noise_scale = 20.0;
  const PerturbedScenario s = perturb(robot, o, p);
  ASSERT_EQ(s.options.disturbances.torques.size(), 1u);
  const TorqueDisturbance& bump = s.options.disturbances.torques[0];
  EXPECT_EQ(bump.kind, DisturbanceKind::Step);
  EXPECT_EQ(bump.side, DisturbanceSide::Link);
  EXPECT_EQ(bump.joint, 2);
  EXPECT_EQ(bump.amplitude, 1.5);
  EXPECT_EQ(bump.start, 1.25);
  EXPECT_EQ(bump.stop, 1.3);
  ASSERT_EQ(s.options.disturbances.payload_changes.size(), 1u);
  EXPECT_EQ(s.options.disturbances.payload_changes[0].time, 1.5);
  EXPECT_EQ(s.options.disturbances.payload_changes[0].mass, 0.3);
  EXPECT_EQ(s.options.sensors.quantization, 2.0 * M_PI / 4096.0);
  EXPECT_EQ(s.options.sensors.delay_cycles, 2);
  EXPECT_EQ(s.options.sensors.link_noise, 20.0 * 2e-5);
  EXPECT_EQ(s.options.sensors.motor_noise, 20.0 * 3e-5);
  EXPECT_EQ(p.describe(),
            "x: bump 1.5 N m on joint 2 at +0.25 s for 0.05 s payload -> 0.3 kg at +0.5 s encoders 4096 counts/rev "
            "delay 2 cycles noise x20");
  // An event must act: it needs the move's end, and must start before the run ends.
  LoopOptions unset = o;
  unset.hold_start = std::nullopt;
  testing::expect_invalid([&] { perturb(robot, unset, p); },
                          "perturbation 'x'.bump.time: needs the loop's hold_start (the move's end) set, got 0.25");
  p.bump->time = 1.5;
  testing::expect_invalid([&] { perturb(robot, o, p); },
                          "perturbation 'x'.bump.time: must fall within the run, which ends 1 s after the move, got 1.5");
  p.extra_hold = 0.5;  // the longer hold takes it in
  EXPECT_EQ(perturb(robot, o, p).options.disturbances.torques[0].start, 2.5);
  p.payload_change->time = 2.0;
  testing::expect_invalid([&] { perturb(robot, o, p); },
                          "perturbation 'x'.payload_change.time: must fall within the run, which ends 1.5 s after the "
                          "move, got 2");
}

TEST(ScenarioPerturbation, RejectsBadHoldFamilyValuesNamingKeyAndValue) {
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  const std::pair<std::function<void(ScenarioPerturbation&)>, std::string> bad[] = {
      {[](ScenarioPerturbation& p) { p.bump->time = -1.0; }, "cases[0].bump.time: must be in [0, 1e4] s, got -1"},
      {[&](ScenarioPerturbation& p) { p.bump->time = inf; }, "cases[0].bump.time: must be in [0, 1e4] s, got inf"},
      {[](ScenarioPerturbation& p) { p.bump->duration = 0.0; }, "cases[0].bump.duration: must be in (0, 1e4] s, got 0"},
      {[](ScenarioPerturbation& p) { p.bump->joint = 3; }, "cases[0].bump.joint: must be in [0, 3), got 3"},
      {[](ScenarioPerturbation& p) { p.bump->joint = -1; }, "cases[0].bump.joint: must be in [0, 3), got -1"},
      {[](ScenarioPerturbation& p) { p.bump->amplitude = -2e6; },
       "cases[0].bump.amplitude: must be finite with |amplitude| <= 1e6 N m, got -2000000"},
      {[&](ScenarioPerturbation& p) { p.bump->amplitude = nan; },
       "cases[0].bump.amplitude: must be finite with |amplitude| <= 1e6 N m, got nan"},
      {[](ScenarioPerturbation& p) { p.payload_change->time = 2e4; },
       "cases[0].payload_change.time: must be in [0, 1e4] s, got 20000"},
      {[](ScenarioPerturbation& p) { p.payload_change->mass = -0.1; },
       "cases[0].payload_change.mass: must be finite and >= 0, got -0.1"},
      {[](ScenarioPerturbation& p) { p.encoder_counts = 8; },
       "cases[0].encoder_counts: must be in [16, 2^31] counts per revolution, got 8"},
      {[](ScenarioPerturbation& p) { p.encoder_counts = kMaxEncoderCounts + 1; },
       "cases[0].encoder_counts: must be in [16, 2^31] counts per revolution, got 2147483649"},
      {[](ScenarioPerturbation& p) { p.delay_cycles = -1; }, "cases[0].delay_cycles: must be in [0, 100] cycles, got -1"},
      {[](ScenarioPerturbation& p) { p.delay_cycles = 101; }, "cases[0].delay_cycles: must be in [0, 100] cycles, got 101"},
      {[](ScenarioPerturbation& p) { p.noise_scale = -1.0; }, "cases[0].noise_scale: must be in [0, 1e4], got -1"},
      {[&](ScenarioPerturbation& p) { p.noise_scale = nan; }, "cases[0].noise_scale: must be in [0, 1e4], got nan"},
  };
  for (const auto& [change, message] : bad) {
    ScenarioPerturbation p;
    p.bump = TorquePulse{0.5, 0.05, 2, 0.5};
    p.payload_change = PayloadChange{0.5, 0.3};
    p.encoder_counts = 4096;
    p.delay_cycles = 2;
    p.noise_scale = 20.0;
    EXPECT_NO_THROW(p.validate(3, "cases[0]"));
    change(p);
    testing::expect_invalid([&] { p.validate(3, "cases[0]"); }, message);
  }
  ScenarioPerturbation bounds;
  bounds.bump = TorquePulse{1e4, 1e4, 0, -1e6};
  bounds.encoder_counts = kMinEncoderCounts;
  bounds.delay_cycles = kMaxSensorDelayCycles;
  bounds.noise_scale = kMaxNoiseScale;
  EXPECT_NO_THROW(bounds.validate(3));
  bounds.encoder_counts = kMaxEncoderCounts;
  EXPECT_NO_THROW(bounds.validate(3));
}

TEST(ScenarioPerturbation, CasesFileRoundTripsTheHoldFamiliesAndNamesTheirBadKeys) {
  ScenarioPerturbation p;
  p.name = "all";
  p.bump = TorquePulse{0.1, 0.02, 1, -0.7};
  p.payload_change = PayloadChange{0.3, 0.25};
  p.encoder_counts = 1 << 20;
  p.delay_cycles = 0;  // set to 0 differs from unset: it overrides the scenario's delay
  p.noise_scale = 0.0;
  const std::string text = io::perturbations_to_yaml({p, ScenarioPerturbation{}});
  const std::vector<ScenarioPerturbation> back = io::parse_perturbations(text, 3);
  ASSERT_EQ(back.size(), 2u);
  const ScenarioPerturbation& b = back[0];
  ASSERT_TRUE(b.bump && b.payload_change && b.encoder_counts && b.delay_cycles);
  EXPECT_EQ(b.bump->time, 0.1);
  EXPECT_EQ(b.bump->duration, 0.02);
  EXPECT_EQ(b.bump->joint, 1);
  EXPECT_EQ(b.bump->amplitude, -0.7);
  EXPECT_EQ(b.payload_change->time, 0.3);
  EXPECT_EQ(b.payload_change->mass, 0.25);
  EXPECT_EQ(*b.encoder_counts, 1 << 20);
  EXPECT_EQ(*b.delay_cycles, 0);
  EXPECT_EQ(b.noise_scale, 0.0);
  EXPECT_FALSE(back[1].bump || back[1].payload_change || back[1].encoder_counts || back[1].delay_cycles);
  EXPECT_EQ(back[1].noise_scale, 1.0);
  EXPECT_EQ(io::perturbations_to_yaml(back), text);
  EXPECT_EQ(text.find("noise_scale", text.find("name: \"\"")), std::string::npos);  // unset fields stay out
  // bump.duration may be left out (50 ms)
  EXPECT_EQ(io::parse_perturbations("- {name: a, bump: {time: 0.5, joint: 2, amplitude: 1}}", 3)[0].bump->duration, 0.05);
  const std::pair<const char*, const char*> bad[] = {
      {"- {name: a, bump: {time: 0.5, joint: 3, amplitude: 1}}", "cases[0].bump.joint: must be in [0, 3), got 3"},
      {"- {name: a, bump: {time: 0.5, joint: 1}}", "cases[0].bump.amplitude: missing required key"},
      {"- {name: a, bump: {time: 0.5, joint: 1, amplitude: 1, side: motor}}", "cases[0].bump.side: unknown key"},
      {"- {name: a, bump: {time: 0.5, joint: 1.5, amplitude: 1}}", "cases[0].bump.joint"},
      {"- {name: a, payload_change: {time: 0.5}}", "cases[0].payload_change.mass: missing required key"},
      {"- {name: a, payload_change: {time: -1, mass: 0.2}}", "cases[0].payload_change.time: must be in [0, 1e4] s, got -1"},
      {"- {name: a, encoder_counts: 4}", "cases[0].encoder_counts: must be in [16, 2^31] counts per revolution, got 4"},
      {"- {name: a, encoder_counts: 4096.5}", "cases[0].encoder_counts"},
      {"- {name: a, delay_cycles: 1000}", "cases[0].delay_cycles: must be in [0, 100] cycles, got 1000"},
      {"- {name: a, noise_scale: -3}", "cases[0].noise_scale: must be in [0, 1e4], got -3"},
  };
  for (const auto& [yaml, message] : bad) testing::expect_invalid([&] { io::parse_perturbations(yaml, 3); }, message);
}

// Each family of the hold changes the run as stated, run on a planned move.
class HeldOutFamilies : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { plan_ = new Plan(Planner(testing::paper3(), small("pid", 1)).plan(kStart, kGoal, 1.5, 0.5)); }
  static void TearDownTestSuite() { delete plan_; }

  static std::unique_ptr<ControlLoop> loop(const ScenarioPerturbation& p) {
    const PerturbedScenario world = perturb(*plan_->robot, plan_->loop_options, p);
    return std::make_unique<ControlLoop>(world.model, *plan_->trajectory, *plan_->controller, world.options);
  }
  static std::unique_ptr<ControlLoop> run(const ScenarioPerturbation& p) {
    auto l = loop(p);
    l->run(l->options().steps);
    return l;
  }
  // The first log row where the true link angles of a and b differ; -1 when none.
  static int first_difference(const LoopLog& a, const LoopLog& b) {
    for (int k = 0; k < std::min(a.size, b.size); ++k) {
      if (a.q.row(k) != b.q.row(k)) return k;
    }
    return -1;
  }
  // The encoder reading minus the true link angle, every cycle from `from` on.
  static std::vector<double> reading_errors(ControlLoop& l, int from) {
    std::vector<double> errors;
    while (l.cycle() < l.options().steps) {
      const int k = l.cycle();
      l.step();
      if (k < from) continue;
      for (int j = 0; j < l.dof(); ++j) errors.push_back(l.measurement().q[j] - l.log().q(k, j));
    }
    return errors;
  }

  static Plan* plan_;
};
Plan* HeldOutFamilies::plan_ = nullptr;

TEST_F(HeldOutFamilies, ABumpMovesItsLinkFromItsStart) {
  ScenarioPerturbation longer, bumped;
  longer.extra_hold = bumped.extra_hold = 1.0;
  bumped.bump = TorquePulse{0.2, 0.05, 2, 0.5};
  const auto base = run(longer), hit = run(bumped);
  const int start = 1700;  // 1.5 s move + 0.2 s
  EXPECT_EQ(first_difference(base->log(), hit->log()), start + 1);  // the torque acts in cycle `start`'s step
  const Eigen::VectorXd swing = (hit->log().q - base->log().q).cwiseAbs().colwise().maxCoeff().transpose();
  EXPECT_GT(swing[2], 0.02);  // rad
  EXPECT_GT(swing[2], swing.head(2).maxCoeff());  // the bumped joint swings most
  EXPECT_FALSE(hit->in_safe_state());
}

TEST_F(HeldOutFamilies, AnInstrumentSwapChangesThePayloadAtItsTime) {
  ScenarioPerturbation longer, swapped;
  longer.extra_hold = swapped.extra_hold = 1.0;
  swapped.payload_change = PayloadChange{0.5, 0.3};
  const auto base = run(longer), heavy = run(swapped);
  EXPECT_EQ(first_difference(base->log(), heavy->log()), 2001);  // the change acts in cycle 2000's step
  const int last = base->log().size - 1;
  // The heavier instrument sags the tool (gravity is -z).
  EXPECT_LT(heavy->log().tool(last, 2), base->log().tool(last, 2) - 1e-5);
}

TEST_F(HeldOutFamilies, QuantizedEncodersReadMultiplesOfTheQuantum) {
  ScenarioPerturbation coarse;
  coarse.encoder_counts = 4096;
  auto l = loop(coarse);
  const double quantum = 2.0 * M_PI / 4096.0;
  for (int k = 0; k < 1600; ++k) {
    l->step();
    for (int j = 0; j < 3; ++j) {
      const Measurement& m = l->measurement();
      ASSERT_NEAR(m.q[j] / quantum, std::round(m.q[j] / quantum), 1e-9) << k;
      ASSERT_NEAR(m.theta[j] / quantum, std::round(m.theta[j] / quantum), 1e-9) << k;
    }
  }
}

TEST_F(HeldOutFamilies, ADelayedLoopReadsTheAnglesOfDelayCyclesBefore) {
  ScenarioPerturbation late;
  late.delay_cycles = 2;
  late.noise_scale = 0.0;  // readings are then the true angles
  auto l = loop(late);
  for (int k = 0; k < 1600; ++k) {
    l->step();
    // Before the first sample arrives: the angles at the start (row 0).
    const VectorJ expected = l->log().q.row(std::max(k - 2, 0)).transpose();
    ASSERT_EQ(l->measurement().q, expected) << k;
  }
  EXPECT_NE(l->measurement().q, VectorJ(l->log().q.row(1599).transpose()));
}

TEST_F(HeldOutFamilies, NoiseTwentyTimesNominalReadsTwentyTimesTheSigma) {
  const auto sigma = [](const std::vector<double>& e) {
    double sum = 0.0;
    for (const double v : e) sum += v * v;
    return std::sqrt(sum / static_cast<double>(e.size()));
  };
  ScenarioPerturbation nominal, noisy;
  noisy.noise_scale = 20.0;
  auto a = loop(nominal), b = loop(noisy);
  const double nominal_sigma = plan_->loop_options.sensors.link_noise;
  ASSERT_GT(nominal_sigma, 0.0);
  EXPECT_NEAR(sigma(reading_errors(*a, 0)) / nominal_sigma, 1.0, 0.05);
  EXPECT_NEAR(sigma(reading_errors(*b, 0)) / nominal_sigma, 20.0, 1.0);
}

TEST(ScenarioFamily, HeldOutCasesKeepTheFirstSixteenThenAddTheHoldFamilies) {
  const std::vector<ScenarioPerturbation> cases = held_out_cases(3);
  ASSERT_EQ(cases.size(), 21u);
  EXPECT_EQ(cases[0].name, "payload_0");
  EXPECT_EQ(cases[15].name, "light_stiff_fast_ripple");
  const std::vector<std::string> added = {"bump_j2_hold", "instrument_swap", "quantized_4096", "delay_2", "noise_x20"};
  for (std::size_t i = 0; i < added.size(); ++i) EXPECT_EQ(cases[16 + i].name, added[i]);
  EXPECT_TRUE(cases[16].bump && cases[16].bump->joint == 2);
  EXPECT_TRUE(cases[17].payload_change.has_value());
  EXPECT_EQ(*cases[18].encoder_counts, 4096);
  EXPECT_EQ(*cases[19].delay_cycles, 2);
  EXPECT_EQ(cases[20].noise_scale, 20.0);
  // A smaller arm is bumped on its last joint, named for it.
  EXPECT_EQ(held_out_cases(2)[16].name, "bump_j1_hold");
  EXPECT_EQ(held_out_cases(2)[16].bump->joint, 1);
  // None of the tuning family's draws holds these: the family stays as it was.
  ScenarioFamily family;
  family.count = 8;
  for (const ScenarioPerturbation& d : family.draw(testing::paper3(), kPlanned)) {
    EXPECT_FALSE(d.bump || d.payload_change || d.encoder_counts || d.delay_cycles);
    EXPECT_EQ(d.noise_scale, 1.0);
  }
}

// One scenario is the plan of before; more scenarios cost one loop each, allocation-free, the same on
// every worker, and a fault in any scenario costs at least the fault penalty.
TEST(RobustCost, AggregatesOverTheScenarioSet) {
  const RobotModel robot = testing::paper3();
  PlanProblem one = Planner(robot, small("pid", 1)).problem(kStart, kGoal, 1.5, 0.5);
  PlanProblem four = Planner(robot, small("pid", 4)).problem(kStart, kGoal, 1.5, 0.5);
  ASSERT_EQ(four.scenarios().size(), 4u);
  four.set_workers(2);
  const Eigen::VectorXd x = four.initial_guess();
  const double nominal = one.cost(x);
  const double robust = four.cost(x, 0);
  EXPECT_EQ(four.cost(x, 1), robust);
  EXPECT_EQ(four.last_scenario_breakdowns(0)[0].total, nominal);  // scenario 0 is the nominal run
  double worst = 0.0;
  for (const CostBreakdown& c : four.last_scenario_breakdowns(0)) worst = std::max(worst, c.total);
  EXPECT_LE(robust, worst + 1e-12);
  EXPECT_EQ(four.last_breakdown(0).total, robust);
  testing::AllocationCounter counter;
  four.cost(x, 0);
  EXPECT_EQ(counter.count(), 0u);
  // Each quality term is 1 for the untuned PID in its own scenario, so in the aggregate too.
  EXPECT_NEAR(four.baseline_cost().tracking, 1.0, 1e-12);
  // A huge payload in one scenario faults it: the aggregate carries the whole fault penalty.
  PlannerOptions heavy = small("pid", 2);
  heavy.family.payload = {20.0, 20.0};
  PlanProblem faulty = Planner(robot, heavy).problem(kStart, kGoal, 1.5, 0.5);
  const double cost = faulty.cost(faulty.initial_guess());
  ASSERT_GT(faulty.last_scenario_breakdowns(0)[1].fault, 0.0);
  EXPECT_EQ(faulty.last_scenario_breakdowns(0)[0].fault, 0.0);
  EXPECT_GE(cost, heavy.weights.fault_penalty);
}

TEST(RobustCost, PlanReportsItsCostInEveryTuningScenario) {
  const Plan plan = Planner(testing::paper3(), small("pid", 3)).plan(kStart, kGoal, 1.5, 0.5);
  ASSERT_EQ(plan.scenarios.size(), 3u);
  ASSERT_EQ(plan.scenario_costs.size(), 3u);
  EXPECT_EQ(plan.scenarios[0].name, "nominal");
  EXPECT_EQ(plan.pso.history.back(), plan.cost.total);  // the PSO's best is the plan's aggregate
}

TEST(Robustness, ReportsEveryCaseWithMeanAndWorst) {
  const Plan plan = Planner(testing::paper3(), small("pid", 1)).plan(kStart, kGoal, 1.5, 0.5);
  std::vector<ScenarioPerturbation> cases(3);
  cases[0].name = "same";
  cases[1].name = "heavy";
  cases[1].payload = 0.3;
  cases[2].name = "absurd";
  cases[2].payload = 20.0;  // far beyond the actuators: the loop must fault
  const RobustnessReport r = plan.robustness(cases);
  ASSERT_EQ(r.cases.size(), 3u);
  EXPECT_FALSE(r.cases[0].faulted);
  EXPECT_EQ(r.cases[0].metrics.tool_rms_mm, plan.metrics.tool_rms_mm);  // unchanged scenario: the nominal run
  EXPECT_GT(r.cases[1].metrics.tool_rms_mm, r.cases[0].metrics.tool_rms_mm);
  EXPECT_TRUE(r.cases[2].faulted);
  EXPECT_NE(r.cases[2].first_fault, FaultCode::None);
  EXPECT_GE(r.cases[2].fault_time, 0.0);
  EXPECT_EQ(r.faults, 1);
  double mean = 0.0, worst = 0.0;
  for (const CaseResult& c : r.cases) {
    mean += c.metrics.tool_rms_mm / 3.0;
    worst = std::max(worst, c.metrics.tool_rms_mm);
  }
  EXPECT_NEAR(r.mean.tool_rms_mm, mean, 1e-12 * mean);
  EXPECT_EQ(r.worst.tool_rms_mm, worst);
  // How a run ended (judged on the run left to itself: Robustness.RunIsJudgedLeftToItself).
  EXPECT_LT(r.cases[0].end_speed, 0.01);
  EXPECT_EQ(r.cases[0].limit_excess, 0.0);
  EXPECT_GT(r.cases[2].end_speed, 0.0);
  EXPECT_EQ(plan.robustness().cases.size(), held_out_cases(3).size());
  EXPECT_NE(testing::invalid_input([&] { evaluate_robustness(*plan.robot, *plan.trajectory, *plan.controller,
                                                    plan.loop_options, {}); })
                .find("at least one case"),
            std::string::npos);
}

// A run's end state is judged on the run left to itself: kRunOn past its configured end, and a
// faulted run until its brake has had its delay and kFaultSettle more; the metrics and the fault
// fields are the configured run's.
struct RunOn {
  CaseResult result;
  Metrics configured;  // of the configured run
  LoopLog log;         // of the run as judged
};

RunOn judged_run(const Plan& plan, const LoopOptions& options, int judged_cycles) {
  std::vector<ScenarioPerturbation> cases(1);
  cases[0].name = "late";
  RunOn out{evaluate_robustness(*plan.robot, *plan.trajectory, *plan.controller, options, cases).cases.front(), {},
            LoopLog(plan.robot->dof(), 1, options.period)};
  LoopOptions longer = options;
  longer.steps = judged_cycles;
  ControlLoop loop(*plan.robot, *plan.trajectory, *plan.controller, longer);
  loop.run(options.steps);
  out.configured = loop.evaluate(kSettleBandMm, kVibrationCutoffHz);
  loop.run(judged_cycles - options.steps);
  out.log = loop.log();
  return out;
}

double end_speed(const LoopLog& log) {
  const int window = static_cast<int>(std::lround(kEndWindow / log.period));
  return log.qd.middleRows(log.size - window, window).cwiseAbs().maxCoeff();
}

TEST(Robustness, RunIsJudgedLeftToItself) {
  const Plan plan = Planner(testing::paper3(), small("pid", 1)).plan(kStart, kGoal, 1.5, 0.5);
  const int run_on = static_cast<int>(std::lround(kRunOn / plan.loop_options.period));
  const int settle =
      static_cast<int>(std::lround((plan.loop_options.safety.brake_delay + kFaultSettle) / plan.loop_options.period));
  SensorFault nan;
  nan.joint = 1;
  for (const double after_end : {-0.02, 5.0}) {  // in the configured run's last cycles; late in the run-on
    SCOPED_TRACE(after_end);
    LoopOptions options = plan.loop_options;
    nan.start = options.steps * options.period + after_end;
    options.faults = {nan};
    const int fault_cycle = static_cast<int>(std::ceil(nan.start / options.period - 1e-9));
    const RunOn r = judged_run(plan, options, std::max(options.steps + run_on, fault_cycle + settle + 1));
    ASSERT_GE(r.log.fault_cycle, fault_cycle);
    const int judged = std::max(options.steps + run_on, r.log.fault_cycle + settle);
    ASSERT_LE(judged, r.log.size);
    LoopLog log = r.log;
    log.size = judged;
    EXPECT_EQ(r.result.end_speed, end_speed(log));
    EXPECT_LT(r.result.end_speed, 0.01);  // at rest, braked
    EXPECT_EQ(r.result.metrics.tool_rms_mm, r.configured.tool_rms_mm);
    EXPECT_EQ(r.result.faulted, after_end < 0.0);
    EXPECT_EQ(r.result.run_on_fault != FaultCode::None, after_end > 0.0);
  }
}

}  // namespace
}  // namespace psofnn
