#include <gtest/gtest.h>

#include <random>

#include "psofnn/io/cases_file.hpp"
#include "psofnn/planning/planner.hpp"
#include "robots.hpp"
#include "support.hpp"

namespace psofnn {
namespace {

const Eigen::Vector3d kStart(0.0, 0.3, -0.6);
const Eigen::Vector3d kGoal(1.0, 0.9, -1.2);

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
  const std::vector<ScenarioPerturbation> a = family.draw(3), b = family.draw(3);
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
  EXPECT_NE(*family.draw(3)[1].payload, *a[1].payload);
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
  EXPECT_EQ(plan.robustness().cases.size(), held_out_cases(3).size());
  EXPECT_NE(testing::invalid_input([&] { evaluate_robustness(*plan.robot, *plan.trajectory, *plan.controller,
                                                    plan.loop_options, {}); })
                .find("at least one case"),
            std::string::npos);
}

}  // namespace
}  // namespace psofnn
