#include <gtest/gtest.h>

#include <cstdio>
#include <functional>
#include <random>
#include <vector>

#include "psofnn/io/loop_config.hpp"
#include "psofnn/io/plan_file.hpp"
#include "psofnn/planning/planner.hpp"
#include "robots.hpp"
#include "support.hpp"

namespace psofnn {
namespace {

using testing::same_log;

// The paper3 move of docs/design.md §5.
const Eigen::Vector3d kStart(0.0, 0.3, -0.6);
const Eigen::Vector3d kGoal(1.0, 0.9, -1.2);
constexpr double kDuration = 1.5;
constexpr double kHold = 1.5;

PlannerOptions small(PlanMethod method, int particles = 4, int iterations = 3) {
  PlannerOptions o;
  o.method = method;
  o.pso.particles = particles;
  o.pso.iterations = iterations;
  return o;
}

Plan plan(PlanMethod method, int particles = 4, int iterations = 3, int threads = 0, std::uint64_t seed = 0) {
  PlannerOptions o = small(method, particles, iterations);
  o.pso.threads = threads;
  o.pso.seed = seed;
  return Planner(testing::paper3(), o).plan(kStart, kGoal, kDuration, kHold);
}

// A uniformly drawn point of the problem's box.
Eigen::VectorXd random_point(const PlanProblem& problem, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::VectorXd x(problem.dimension());
  for (int i = 0; i < x.size(); ++i) x[i] = problem.lower()[i] + u(rng) * (problem.upper()[i] - problem.lower()[i]);
  return x;
}

TEST(Planner, SameSeedSamePlanWithOneOrTwoThreads) {
  const Plan one = plan(PlanMethod::PsoNn, 4, 3, 1, 7);
  const Plan two = plan(PlanMethod::PsoNn, 4, 3, 2, 7);
  ASSERT_EQ(one.pso.history.size(), 3u);
  EXPECT_EQ(one.pso.history, two.pso.history);
  EXPECT_EQ(one.decision, two.decision);
  EXPECT_EQ(one.cost.total, two.cost.total);
  EXPECT_EQ(one.metrics.rms_error, two.metrics.rms_error);
  EXPECT_EQ(io::plan_to_yaml(one), io::plan_to_yaml(two));
  // A different seed searches elsewhere (the PID's 9 gains: at this budget the FNN's best stays its guess).
  EXPECT_NE(plan(PlanMethod::Pid, 4, 3, 2, 8).decision, plan(PlanMethod::Pid, 4, 3, 2, 7).decision);
}

TEST(Planner, CostEvaluationAllocatesNothing) {
  std::mt19937_64 rng(3);
  for (PlanMethod method : {PlanMethod::PsoNn, PlanMethod::Pid, PlanMethod::ComputedTorque, PlanMethod::Zvd}) {
    PlanProblem problem = Planner(testing::paper3(), small(method)).problem(kStart, kGoal, kDuration, kHold);
    problem.cost(problem.initial_guess());
    std::vector<Eigen::VectorXd> points;
    for (int k = 0; k < 3; ++k) points.push_back(random_point(problem, rng));
    testing::AllocationCounter counter;
    for (const Eigen::VectorXd& x : points) problem.cost(x);
    EXPECT_EQ(counter.count(), 0u) << to_string(method);
  }
}

TEST(Planner, CostIsTheSameOnEveryWorkerAndRepeatable) {
  PlanProblem problem = Planner(testing::paper3(), small(PlanMethod::PsoNn)).problem(kStart, kGoal, kDuration, kHold);
  problem.set_workers(2);
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::VectorXd x = random_point(problem, rng);
    const double first = problem.cost(x, 0);
    EXPECT_EQ(problem.cost(x, 1), first);
    EXPECT_EQ(problem.cost(x, 0), first);
    EXPECT_TRUE(std::isfinite(first));
  }
}

TEST(Planner, UntunedPidScoresOneOnEveryNormalizedTerm) {
  PlanProblem problem = Planner(testing::paper3(), small(PlanMethod::Pid)).problem(kStart, kGoal, kDuration, kHold);
  problem.cost(problem.initial_guess());
  const CostBreakdown& c = problem.last_breakdown();
  const CostWeights w;
  const Metrics& b = problem.baseline();
  // Frame 1 sits on the yaw axis: it never moves, has no error and is left out of the end term.
  EXPECT_LT(b.link_rms_mm[0], 1e-9);
  EXPECT_DOUBLE_EQ(c.tracking, w.tracking);
  EXPECT_DOUBLE_EQ(c.end_displacement, w.end_displacement);
  EXPECT_DOUBLE_EQ(c.jitter_peak, w.jitter_peak);
  EXPECT_DOUBLE_EQ(c.jitter_rms, w.jitter_rms);
  EXPECT_DOUBLE_EQ(c.static_error, w.static_error);
  EXPECT_DOUBLE_EQ(c.torque_smoothness, w.torque_smoothness);
  EXPECT_EQ(c.limit + c.fault, 0.0);
  EXPECT_EQ(c.total, problem.baseline_cost().total);
  EXPECT_DOUBLE_EQ(c.total, c.tracking + c.end_displacement + c.jitter_peak + c.jitter_rms + c.static_error +
                                c.torque_smoothness + c.saturation);
}

TEST(Planner, TunedMethodsShareTheBudgetAndNeverLoseToTheirInitialGuess) {
  // Which tuned method wins is a measurement over seeds (psofnn reproduce), not a unit test; what
  // holds by construction: the same budget, and never worse than the untuned controller.
  const Plan nn = plan(PlanMethod::PsoNn, 6, 10);
  const Plan pid = plan(PlanMethod::Pid, 6, 10);
  const Plan link = plan(PlanMethod::PidLink, 6, 10);
  const Plan fnn = plan(PlanMethod::Fnn);
  EXPECT_EQ(nn.pso.evaluations, pid.pso.evaluations);
  EXPECT_EQ(link.pso.evaluations, pid.pso.evaluations);
  EXPECT_LT(nn.cost.total, fnn.cost.total);
  for (const Plan* p : {&nn, &pid, &link}) EXPECT_LE(p->pso.history.back(), p->pso.history.front()) << to_string(p->method);
  // pid_link starts as the plain PID: link-side gains 0, the same cost.
  PlanProblem plain = Planner(testing::paper3(), small(PlanMethod::Pid)).problem(kStart, kGoal, kDuration, kHold);
  PlanProblem linked = Planner(testing::paper3(), small(PlanMethod::PidLink)).problem(kStart, kGoal, kDuration, kHold);
  EXPECT_EQ(linked.dimension(), plain.dimension() + 6);
  EXPECT_EQ(linked.cost(linked.initial_guess()), plain.cost(plain.initial_guess()));
}

TEST(Planner, SavedPlanReplaysBitForBitThroughTheLoopConfig) {
  for (PlanMethod method : {PlanMethod::PsoNn, PlanMethod::Pid, PlanMethod::ComputedTorque, PlanMethod::Fnn,
                            PlanMethod::SCurve, PlanMethod::Zvd}) {
    const Plan p = plan(method, 3, 2);
    const std::string path = ::testing::TempDir() + "plan_" + to_string(method) + ".yaml";
    io::save_plan(p, path);
    const io::LoopConfig config = io::load_loop_config(path);
    auto loop = config.make_loop();
    loop->run(config.options.steps);
    const LoopLog log = p.simulate();
    EXPECT_TRUE(same_log(loop->log(), log)) << to_string(method);
    const Plan back = io::load_plan(path);
    EXPECT_EQ(back.method, method);
    // The move as given, from the trajectory and the loop's steps, in the plan and in its file.
    for (const Plan* q : {&p, &back}) {
      EXPECT_TRUE(q->q_start() == kStart && q->q_goal() == kGoal) << to_string(method);
      EXPECT_EQ(q->duration(), kDuration) << to_string(method);
      EXPECT_EQ(q->hold(), kHold) << to_string(method);
    }
    EXPECT_TRUE(same_log(back.simulate(), log)) << to_string(method);
    EXPECT_EQ(back.metrics.rms_error, p.metrics.rms_error) << to_string(method);
    std::remove(path.c_str());
  }
}

TEST(Planner, AnEmptyPlanSaysSoInsteadOfReadingNothing) {
  const Plan empty;
  for (const std::function<void()>& call : std::vector<std::function<void()>>{
           [&] { empty.q_start(); }, [&] { empty.q_goal(); }, [&] { empty.duration(); }, [&] { empty.hold(); },
           [&] { empty.simulate(); }, [&] { io::plan_to_yaml(empty); }}) {
    testing::expect_invalid(call, "plan: empty");
  }
}

TEST(Planner, LoadedPlanSavesToTheSameBytes) {
  // Plans saved by psofnn reproduce --quick: a ZVD-shaped quintic and a PSO-shaped B-spline.
  for (const char* name : {"control/paper3_zvd_plan.yaml", "control/paper3_shaped_plan.yaml"}) {
    const std::string path = testing::data_path(name);
    EXPECT_EQ(io::plan_to_yaml(io::load_plan(path)), io::read_file(path, "plan")) << name;
  }
}

TEST(Planner, SimulateTakesOtherDisturbances) {
  const Plan p = plan(PlanMethod::Fnn);
  DisturbanceOptions push = p.loop_options.disturbances;
  TorqueDisturbance step;
  step.kind = DisturbanceKind::Step;
  step.amplitude = 0.3;
  step.joint = 1;
  step.start = 2.0;
  push.torques.push_back(step);
  const LoopLog nominal = p.simulate(), pushed = p.simulate(push);
  const int k = static_cast<int>(2.0 / p.loop_options.period);
  EXPECT_TRUE(nominal.q.topRows(k) == pushed.q.topRows(k));  // the step starts at 2 s
  EXPECT_GT((nominal.q.bottomRows(100) - pushed.q.bottomRows(100)).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(Planner, CallbackStopsTheSearchAndKeepsTheBest) {
  PlannerOptions o = small(PlanMethod::Pid, 4, 10);
  const Plan p = Planner(testing::paper3(), o).plan(kStart, kGoal, kDuration, kHold,
                                                    [](const PsoProgress& progress) { return progress.iteration < 2; });
  EXPECT_TRUE(p.pso.stopped_by_callback);
  EXPECT_EQ(p.pso.iterations, 2);
  EXPECT_EQ(p.pso.history.size(), 2u);
  EXPECT_LE(p.cost.total, p.pso.history.front());
}

TEST(Planner, FirstModeOfASingleFlexibleJointIsItsSpringOverItsInertia) {
  const RobotModel robot = testing::paper3();
  std::vector<JointFlexibility> flex(3);
  flex[2] = robot.links()[2].flexibility;
  const Planner planner(robot.with_flexibility(flex), small(PlanMethod::Zvd));
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 5; ++trial) {
    const VectorJ q = testing::random_vector(rng, 3, 1.5);
    Dynamics dynamics(planner.model());
    const double inertia = dynamics.mass_matrix(q)(2, 2);
    const Mode mode = first_mode(planner.model(), q);
    const double k = flex[2].stiffness, d = flex[2].damping;
    EXPECT_NEAR(mode.frequency_hz, std::sqrt(k / inertia) / (2.0 * M_PI), 1e-9);
    EXPECT_NEAR(mode.damping_ratio, d / (2.0 * std::sqrt(k * inertia)), 1e-9);
  }
  // The paper3 arm's lowest mode at the goal lies in docs/design.md §5's 6-22 Hz, lightly damped.
  const Mode paper = first_mode(Planner(robot, small(PlanMethod::Zvd)).model(), kGoal);
  EXPECT_GT(paper.frequency_hz, 6.0);
  EXPECT_LT(paper.frequency_hz, 22.0);
  EXPECT_GT(paper.damping_ratio, 0.0);
  EXPECT_LT(paper.damping_ratio, 0.05);
}

TEST(Planner, EveryReferenceArrivesAtTheDuration) {
  for (PlanMethod method : {PlanMethod::PsoNn, PlanMethod::Pid, PlanMethod::SCurve, PlanMethod::Zvd}) {
    const auto ref = Planner(testing::paper3(), small(method)).reference(kStart, kGoal, kDuration);
    EXPECT_NEAR(ref->duration(), kDuration, 1e-12) << to_string(method);
    TrajectorySample s;
    ref->sample(kDuration, s);
    EXPECT_LT((s.q - VectorJ(kGoal)).cwiseAbs().maxCoeff(), 1e-12) << to_string(method);
  }
}

TEST(Planner, ToolPoseGoalIsReachedThroughIk) {
  const RobotModel robot = testing::paper3();
  Kinematics kinematics(robot);
  const Eigen::Matrix4d pose = kinematics.tool_pose(VectorJ(kGoal)).matrix();
  const Plan p = Planner(robot, small(PlanMethod::Fnn)).plan_to_pose(kStart, pose, kDuration, kHold);
  EXPECT_LT((kinematics.tool_pose(VectorJ(p.q_goal())).translation() - pose.topRightCorner<3, 1>()).norm(), 1e-6);
  Eigen::Matrix4d far = pose;
  far(0, 3) = 2.0;  // the arm reaches 0.24 m from the shoulder
  EXPECT_THROW(Planner(robot, small(PlanMethod::Fnn)).plan_to_pose(kStart, far, kDuration, kHold), FailureError);
}

TEST(Planner, RejectsBadInputNamingTheValue) {
  const RobotModel robot = testing::paper3();
  const Planner planner(robot, small(PlanMethod::Fnn));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto plan_with = [&](const Eigen::VectorXd& q0, const Eigen::VectorXd& qf, double t, double hold) {
    return testing::invalid_input([&] { planner.plan(q0, qf, t, hold); });
  };
  EXPECT_NE(plan_with(kStart, Eigen::Vector3d(1.0, 3.5, -1.2), kDuration, kHold).find("q_goal[1]"), std::string::npos);
  EXPECT_NE(plan_with(kStart, kGoal, 0.0, kHold).find("duration"), std::string::npos);
  EXPECT_NE(plan_with(kStart, kGoal, -1.0, kHold).find("duration"), std::string::npos);
  EXPECT_NE(plan_with(kStart, kGoal, nan, kHold).find("duration"), std::string::npos);
  EXPECT_NE(plan_with(kStart, kGoal, kDuration, -0.1).find("hold"), std::string::npos);
  EXPECT_NE(plan_with(kStart, kGoal, kDuration, nan).find("hold"), std::string::npos);
  EXPECT_NE(plan_with(Eigen::Vector3d(nan, 0.3, -0.6), kGoal, kDuration, kHold).find("q_start"), std::string::npos);
  EXPECT_NE(plan_with(kStart, Eigen::Vector2d(1.0, 0.9), kDuration, kHold).find("q_goal"), std::string::npos);
  EXPECT_NE(plan_with(kStart, kGoal, 0.05, kHold).find("exceeds its limit"), std::string::npos);
  Eigen::Matrix4d skew = Eigen::Matrix4d::Identity();
  skew(0, 1) = 0.5;
  EXPECT_NE(testing::invalid_input([&] { planner.plan_to_pose(kStart, skew, kDuration, kHold); }).find("goal_pose"),
            std::string::npos);

  const auto options_error = [&](PlannerOptions o, const RobotModel& r) {
    return testing::invalid_input([&] { Planner(r, o); });
  };
  PlannerOptions o = small(PlanMethod::Pid);
  o.pso.particles = 1;
  EXPECT_NE(options_error(o, robot).find("particles"), std::string::npos);
  o = small(PlanMethod::Pid);
  o.weights.jitter_peak = -1.0;
  EXPECT_NE(options_error(o, robot).find("weights.jitter_peak"), std::string::npos);
  o = small(PlanMethod::SCurve);
  o.shape_trajectory = true;
  EXPECT_NE(options_error(o, robot).find("shape_trajectory"), std::string::npos);
  o = small(PlanMethod::PsoNn);
  o.interior_points = 0;
  EXPECT_NE(options_error(o, robot).find("interior_points"), std::string::npos);
  o = small(PlanMethod::Pid);
  o.kp = VectorJ::Constant(2, 10.0);
  EXPECT_NE(options_error(o, robot).find("kp"), std::string::npos);
  o = small(PlanMethod::Pid);
  o.scenario.payload = nan;
  EXPECT_NE(options_error(o, robot).find("scenario.payload"), std::string::npos);
  o = small(PlanMethod::Zvd);
  o.scenario.flexible = false;
  EXPECT_NE(testing::invalid_input([&] { Planner(robot, o).plan(kStart, kGoal, kDuration, kHold); }).find("no flexible joint"),
            std::string::npos);
}

TEST(Planner, RigidVariantPlans) {
  PlannerOptions o = small(PlanMethod::PsoNn, 3, 2);
  o.scenario.flexible = false;
  const Plan p = Planner(testing::paper3(), o).plan(kStart, kGoal, kDuration, kHold);
  EXPECT_FALSE(p.robot->is_flexible());
  EXPECT_TRUE(std::isfinite(p.cost.total));
  EXPECT_LT(p.metrics.rms_error.maxCoeff(), 0.05);
}

TEST(Planner, DefaultGainsFollowTheInertiaAndKeepTheUntunedPidStableOnEveryRobot) {
  std::mt19937_64 rng(5);
  const RobotModel chain = testing::random_chain(rng, 5, DhConvention::Standard, false);  // no torque limits
  for (const RobotModel& robot : {testing::paper3(), testing::arm7(), chain}) {
    PlannerOptions o = small(PlanMethod::Pid);
    const Planner planner(robot, o);
    const int n = robot.dof();
    const VectorJ q0 = VectorJ::Constant(n, 0.1), qf = VectorJ::Constant(n, 0.4);
    // kp = J w^2 with J = M_jj(q0) + rotor inertia.
    const PidOptions gains = planner.default_gains(q0);
    Dynamics dynamics(planner.model());
    const MatrixJ& mass = dynamics.mass_matrix(q0);
    const double w = 2.0 * M_PI * o.bandwidth_hz;
    for (int j = 0; j < n; ++j) {
      const double inertia = mass(j, j) + planner.model().links()[j].flexibility.rotor_inertia;
      EXPECT_NEAR(gains.kp[j], inertia * w * w, 1e-9 * gains.kp[j]) << robot.name() << " joint " << j;
      EXPECT_NEAR(gains.kd[j], 2.0 * o.damping_ratio * inertia * w, 1e-9 * gains.kd[j]);
      EXPECT_NEAR(gains.ki[j], gains.kp[j] / o.integral_time, 1e-9 * gains.ki[j]);
    }
    // The untuned baseline runs the move without a fault and (almost) without saturating.
    const PlanProblem problem = planner.problem(q0, qf, 1.0, 0.5);
    EXPECT_EQ(problem.baseline_cost().fault, 0.0) << robot.name();
    EXPECT_LT(problem.baseline_cost().saturation, 0.01 * o.weights.saturation_penalty) << robot.name();
    EXPECT_LT(problem.baseline().rms_error.maxCoeff(), 0.5 * 0.3) << robot.name();  // half the travel
  }
}

TEST(Planner, ARunThatHaltsEarlyIsCostedOverThePlannedLength) {
  // A huge link-side step from t = 2 s makes the plant diverge late in the 3 s run.
  PlannerOptions o = small(PlanMethod::Pid);
  TorqueDisturbance kick;
  kick.kind = DisturbanceKind::Step;
  kick.amplitude = 1e7;
  kick.joint = 2;
  kick.start = 2.0;
  kick.side = DisturbanceSide::Link;
  o.scenario.extra_disturbances.push_back(kick);
  PlanProblem problem = Planner(testing::paper3(), o).problem(kStart, kGoal, kDuration, kHold);
  problem.cost(problem.initial_guess());
  const Plan p = problem.make_plan(problem.initial_guess());
  const LoopLog log = p.simulate();
  ASSERT_EQ(log.first_fault, FaultCode::PlantDiverged);
  ASSERT_LT(log.size, p.loop_options.steps);
  ASSERT_GE(log.fault_cycle, 2000);
  // Every cycle from the fault to the planned end counts as faulted.
  const double steps = p.loop_options.steps;
  EXPECT_NEAR(problem.last_breakdown().fault, o.weights.fault_penalty * (1.0 + (steps - log.fault_cycle) / steps),
              1e-9);
}

}  // namespace
}  // namespace psofnn
