#include <gtest/gtest.h>

#include <random>

#include "psofnn/io/cases_file.hpp"
#include "psofnn/planning/planner.hpp"
#include "psofnn/trajectory/limits.hpp"
#include "robots.hpp"
#include "support.hpp"

namespace psofnn {
namespace {

const Move kPlanned{testing::vec({0.0, 0.3, -0.6}), testing::vec({1.0, 0.9, -1.2}), 1.5};

PlannerOptions small(const std::string& method, int scenarios, int moves) {
  PlannerOptions o;
  o.method = plan_method_from_string(method);
  o.pso.particles = 4;
  o.pso.iterations = 2;
  o.family.count = scenarios;
  o.family.moves = moves;
  return o;
}

Plan plan_of(const std::string& method, int scenarios = 1, int moves = 0) {
  return Planner(testing::paper3(), small(method, scenarios, moves))
      .plan(kPlanned.q_start, kPlanned.q_goal, kPlanned.duration, 0.5);
}

// The largest difference of the two references' positions over [0, duration] [rad].
double largest_gap(const Trajectory& a, const Trajectory& b) {
  TrajectorySample sa, sb;
  double gap = 0.0;
  for (double t = 0.0; t <= a.duration(); t += 0.01) {
    a.sample(t, sa);
    b.sample(t, sb);
    gap = std::max(gap, (sa.q - sb.q).cwiseAbs().maxCoeff());
  }
  return gap;
}

TEST(Move, ValidatesSizesValuesAndLimitsNamingTheField) {
  const RobotModel robot = testing::paper3();
  kPlanned.validate(robot);
  Move m = kPlanned;
  m.q_goal = testing::vec({1.0, 0.9});
  EXPECT_NE(testing::invalid_input([&] { m.validate(robot); }).find("move.q_goal"), std::string::npos);
  m.q_goal = testing::vec({1.0, 3.5, -1.2});
  EXPECT_NE(testing::invalid_input([&] { m.validate(robot); }).find("move.q_goal[1]: must lie within"), std::string::npos);
  m.q_goal = kPlanned.q_goal;
  m.duration = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(testing::invalid_input([&] { m.validate(3); }).find("move.duration"), std::string::npos);
  EXPECT_EQ(kPlanned.describe(), "0/0.3/-0.6 -> 1/0.9/-1.2 rad in 1.5 s");
}

// A drawn move lies within the limits, and a quintic over its duration keeps the speed,
// acceleration and jerk limits; the same stream gives the same moves.
TEST(Move, DrawnMovesKeepTheLimitsAndRepeat) {
  const RobotModel robot = testing::paper3();
  std::mt19937_64 a(5), b(5);
  for (int k = 0; k < 50; ++k) {
    const Move m = draw_move(robot, kPlanned, 0.5, a);
    EXPECT_EQ(m.q_goal, draw_move(robot, kPlanned, 0.5, b).q_goal);
    m.validate(robot);
    EXPECT_GE(m.duration, kPlanned.duration);
    EXPECT_TRUE(check_limits(QuinticTrajectory(m.q_start, m.q_goal, m.duration), robot.limits(), 1e-3).empty());
    for (int j = 0; j < 3; ++j) {
      EXPECT_GE(std::min(m.q_start[j], m.q_goal[j]), std::min(kPlanned.q_start[j], kPlanned.q_goal[j]) - 0.5);
      EXPECT_LE(std::max(m.q_start[j], m.q_goal[j]), std::max(kPlanned.q_start[j], kPlanned.q_goal[j]) + 0.5);
    }
  }
  // A long reach needs more time than the planned move's.
  std::mt19937_64 far(1);
  bool longer = false;
  for (int k = 0; k < 20; ++k) longer = longer || draw_move(robot, kPlanned, 3.0, far).duration > kPlanned.duration;
  EXPECT_TRUE(longer);
  EXPECT_NE(testing::invalid_input([&] { draw_move(robot, kPlanned, -1.0, a); }).find("move_spread"), std::string::npos);
}

// The first `moves` draws get a move from a stream of their own: the other draws stay as they were.
TEST(Move, FamilyDrawsMovesWithoutChangingItsOtherDraws) {
  const RobotModel robot = testing::paper3();
  ScenarioFamily family;
  family.count = 4;
  const std::vector<ScenarioPerturbation> plain = family.draw(robot, kPlanned);
  family.moves = 2;
  const std::vector<ScenarioPerturbation> moved = family.draw(robot, kPlanned);
  EXPECT_FALSE(moved[0].move || moved[3].move);
  ASSERT_TRUE(moved[1].move && moved[2].move);
  EXPECT_NE(moved[1].move->q_goal, moved[2].move->q_goal);
  for (std::size_t k = 1; k < plain.size(); ++k) {
    EXPECT_EQ(*moved[k].payload, *plain[k].payload);
    EXPECT_EQ(moved[k].stiffness_scale, plain[k].stiffness_scale);
  }
  family.moves = 4;
  EXPECT_NE(testing::invalid_input([&] { family.validate(3); }).find("family.moves"), std::string::npos);
  // Held-out moves come from another stream than the family's.
  const std::vector<ScenarioPerturbation> held = held_out_moves(robot, kPlanned);
  ASSERT_EQ(held.size(), 5u);
  EXPECT_EQ(held[0].name, "move_1");
  EXPECT_NE(held[0].move->q_goal, moved[1].move->q_goal);
}

// Another move keeps the hold's cycles and moves the ripple's end and the hold's events with it.
TEST(Move, PerturbationMovesTheHoldAndTheRipple) {
  const RobotModel robot = testing::paper3();
  LoopOptions o;
  o.steps = 2001;
  o.hold_start = 1.5;
  TorqueDisturbance ripple;
  ripple.amplitude = 0.05;
  ripple.frequency_hz = 3.0;
  ripple.stop = 1.5;
  o.disturbances.torques.push_back(ripple);
  ScenarioPerturbation p;
  p.name = "x";
  p.move = Move{kPlanned.q_start, kPlanned.q_goal, 1.8};
  p.bump = TorquePulse{0.2, 0.05, 1, 0.5};
  const PerturbedScenario s = perturb(robot, o, p);
  EXPECT_EQ(*s.options.hold_start, 1.8);
  EXPECT_EQ(s.options.steps, 2301);
  EXPECT_EQ(s.options.disturbances.torques[0].stop, 1.8);
  EXPECT_DOUBLE_EQ(s.options.disturbances.torques[1].start, 2.0);
  p.move->q_start = testing::vec({0.0, -3.5, 0.0});
  EXPECT_NE(testing::invalid_input([&] { perturb(robot, o, p); }).find("perturbation 'x'.move.q_start[1]"),
            std::string::npos);
  p.move->q_start = kPlanned.q_start;
  o.hold_start.reset();
  EXPECT_NE(testing::invalid_input([&] { perturb(robot, o, p); }).find("hold_start"), std::string::npos);
}

TEST(Move, CasesFileRoundTripsAMove) {
  const std::vector<ScenarioPerturbation> cases = held_out_moves(testing::paper3(), kPlanned, 2);
  const std::vector<ScenarioPerturbation> back = io::parse_perturbations(io::perturbations_to_yaml(cases), 3);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[1].move->q_goal, cases[1].move->q_goal);  // bit for bit
  EXPECT_EQ(back[1].move->duration, cases[1].move->duration);
  EXPECT_NE(testing::invalid_input([] {
              io::parse_perturbations("- {name: a, move: {q_start: [0, 0, 0], q_goal: [1, 1], duration: 1}}", 3);
            }).find("cases[0].move.q_goal"),
            std::string::npos);
  EXPECT_NE(testing::invalid_input([] {
              io::parse_perturbations("- {name: a, move: {q_start: [0, 0, 0], q_goal: [1, 1, 1]}}", 3);
            }).find("cases[0].move.duration: missing"),
            std::string::npos);
}

// For the planned move the rule gives the plan's own reference; for another it ends where that move
// does, and a B-spline carries its tuned offsets scaled by the travels.
TEST(Move, ReferenceRuleTransfersEachMethodsReference) {
  const Plan shaped = plan_of("pso_nn");
  EXPECT_EQ(largest_gap(*shaped.reference_for(kPlanned), *shaped.trajectory), 0.0);
  Move other{testing::vec({0.2, 0.1, -0.4}), testing::vec({1.2, 1.3, -1.0}), 1.5};
  const std::unique_ptr<Trajectory> r = shaped.reference_for(other);
  EXPECT_EQ(r->start(), other.q_start);
  EXPECT_EQ(r->goal(), other.q_goal);
  const auto& planned = dynamic_cast<const BSplineTrajectory&>(*shaped.trajectory);
  const auto& moved = dynamic_cast<const BSplineTrajectory&>(*r);
  const Eigen::MatrixXd offsets = planned.interior() - BSplineTrajectory::quintic_interior(
                                                           kPlanned.q_start, kPlanned.q_goal, planned.interior_count());
  const Eigen::MatrixXd moved_offsets =
      moved.interior() - BSplineTrajectory::quintic_interior(other.q_start, other.q_goal, moved.interior_count());
  EXPECT_NEAR((moved_offsets.col(1) - 2.0 * offsets.col(1)).cwiseAbs().maxCoeff(), 0.0, 1e-12);  // 1.2 / 0.6
  EXPECT_NEAR((moved_offsets.col(0) - offsets.col(0)).cwiseAbs().maxCoeff(), 0.0, 1e-12);
  const Plan curved = plan_of("scurve");
  EXPECT_EQ(largest_gap(*curved.reference_for(kPlanned), *curved.trajectory), 0.0);
  EXPECT_EQ(curved.reference_for(other)->goal(), other.q_goal);
  other.q_goal[0] = 4.0;
  EXPECT_NE(testing::invalid_input([&] { curved.reference_for(other); }).find("move.q_goal[0]"), std::string::npos);
}

// A held-out move is run on the plan's reference rule; unchanged, the planned move is the nominal run.
TEST(Move, RobustnessRunsOtherMoves) {
  const Plan plan = plan_of("pso_nn");
  std::vector<ScenarioPerturbation> cases = held_out_moves(*plan.robot, kPlanned, 2);
  cases.push_back(ScenarioPerturbation{});
  cases.back().name = "same";
  cases.back().move = kPlanned;
  const RobustnessReport r = plan.robustness(cases);
  ASSERT_EQ(r.cases.size(), 3u);
  EXPECT_EQ(r.cases[2].metrics.tool_rms_mm, plan.metrics.tool_rms_mm);
  EXPECT_NE(r.cases[0].metrics.tool_rms_mm, plan.metrics.tool_rms_mm);
  EXPECT_NE(testing::invalid_input([&] {
              evaluate_robustness(*plan.robot, *plan.trajectory, *plan.controller, plan.loop_options, cases);
            }).find("reference rule"),
            std::string::npos);
}

// Tuning scenarios with moves of their own: each runs its own reference, the search stays
// allocation-free, and the plan's cost is the search's cost of its decision.
TEST(Move, PlannerTunesOverMoves) {
  PlanProblem problem = Planner(testing::paper3(), small("pso_nn", 3, 2))
                            .problem(kPlanned.q_start, kPlanned.q_goal, kPlanned.duration, 0.5);
  ASSERT_TRUE(problem.scenarios()[1].move.has_value());
  problem.set_workers(1);
  Eigen::VectorXd x = problem.initial_guess();
  x += 0.3 * (problem.upper() - x);  // shaped interior points, tuned gains
  const double cost = problem.cost(x, 0);
  testing::AllocationCounter counter;
  EXPECT_EQ(problem.cost(x, 0), cost);
  EXPECT_EQ(counter.count(), 0u);
  const Plan plan = problem.make_plan(x);
  EXPECT_EQ(plan.cost.total, cost);
  ASSERT_EQ(plan.scenario_costs.size(), 3u);
  EXPECT_EQ(plan.scenario_costs[1].total, problem.last_scenario_breakdowns(0)[1].total);
  // Each moved scenario's cost is its own run: the same plan on the planned move costs otherwise.
  EXPECT_NE(plan.scenario_costs[1].total, plan.scenario_costs[0].total);
}

}  // namespace
}  // namespace psofnn
