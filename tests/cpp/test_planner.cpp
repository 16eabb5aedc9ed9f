#include <gtest/gtest.h>

#include <cstdio>
#include <functional>
#include <random>
#include <vector>

#include "psofnn/io/loop_config.hpp"
#include "psofnn/io/plan_file.hpp"
#include "psofnn/planning/cost.hpp"
#include "psofnn/planning/planner.hpp"
#include "robots.hpp"
#include "support.hpp"

namespace psofnn {
namespace {

using testing::same_log;
using testing::vec;

// The paper3 move of docs/design.md §5.
const Eigen::Vector3d kStart(0.0, 0.3, -0.6);
const Eigen::Vector3d kGoal(1.0, 0.9, -1.2);
constexpr double kDuration = 1.5;
constexpr double kHold = 1.5;

PlannerOptions small(const std::string& method, int particles = 4, int iterations = 3) {
  PlannerOptions o;
  o.method = plan_method_from_string(method);
  o.pso.particles = particles;
  o.pso.iterations = iterations;
  return o;
}

Plan plan(const std::string& method, int particles = 4, int iterations = 3, int threads = 0, std::uint64_t seed = 0) {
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

TEST(PlanMethod, EveryValidMethodsNameReadsBack) {
  for (const std::string& name : plan_method_presets()) EXPECT_EQ(plan_method_from_string(name).name(), name);
  int valid = 0;  // 4 controllers x (quintic, bspline), pid on scurve, zvd and ei, and the untuned fnn
  for (const auto& [controller, c] : kControllerKindNames) {
    EXPECT_EQ(controller_kind_from_string(controller), c);
    for (const auto& [reference, r] : kReferenceKindNames) {
      EXPECT_EQ(reference_kind_from_string(reference), r);
      for (const bool tuned : {true, false}) {
        const PlanMethod m{c, r, tuned};
        if (testing::invalid_input([&] { m.validate(); }) != "no exception") continue;
        ++valid;
        EXPECT_EQ(plan_method_from_string(m.name()), m) << m.name();
      }
    }
  }
  EXPECT_EQ(valid, 12);
  // Composites are named by their parts.
  EXPECT_EQ(plan_method_from_string("pid+bspline").name(), "pid+bspline");
  EXPECT_EQ((PlanMethod{ControllerKind::Fnn, ReferenceKind::Quintic, true}).name(), "fnn+quintic");
  EXPECT_EQ(PlanMethod().name(), "pso_nn");
}

TEST(PlanMethod, UnavailableCombinationsAndUnknownNamesAreRejectedNamingTheKey) {
  EXPECT_EQ(testing::invalid_input([] { PlanMethod{ControllerKind::Fnn, ReferenceKind::Zvd, true}.validate("plan."); }),
            "plan.reference: 'zvd' is only tracked by controller pid, got controller 'fnn'");
  EXPECT_EQ(testing::invalid_input([] { PlanMethod{ControllerKind::Fnn, ReferenceKind::BSpline, false}.validate(); }),
            "tuned: false is only available for controller fnn on reference quintic (the fnn preset), got controller "
            "'fnn', reference 'bspline'");
  EXPECT_NE(testing::invalid_input([] { plan_method_from_string("lqr"); }).find("method: must be one of pso_nn, pid"),
            std::string::npos);
  EXPECT_NE(testing::invalid_input([] { plan_method_from_string("pid+spline"); }).find("reference: must be one of"),
            std::string::npos);
  EXPECT_NE(testing::invalid_input([] { plan_method_from_string("lqr+quintic"); }).find("controller: must be one of"),
            std::string::npos);
}

TEST(Planner, SameSeedSamePlanWithOneOrTwoThreads) {
  const Plan one = plan("pso_nn", 4, 3, 1, 7);
  const Plan two = plan("pso_nn", 4, 3, 2, 7);
  ASSERT_EQ(one.pso.history.size(), 3u);
  EXPECT_EQ(one.pso.history, two.pso.history);
  EXPECT_EQ(one.decision, two.decision);
  EXPECT_EQ(one.cost.total, two.cost.total);
  EXPECT_EQ(one.metrics.rms_error, two.metrics.rms_error);
  EXPECT_EQ(io::plan_to_yaml(one), io::plan_to_yaml(two));
  // A different seed searches elsewhere (the PID's 9 gains: at this budget the FNN's best stays its guess).
  EXPECT_NE(plan("pid", 4, 3, 2, 8).decision, plan("pid", 4, 3, 2, 7).decision);
}

TEST(Planner, WarningsNameACostAboveTheUntunedPidsALimitAndAFaultWithTheirScenarios) {
  Plan plan;
  plan.baseline_cost.total = 3.75;
  plan.cost.total = 3.5;
  plan.scenario_costs.assign(4, CostBreakdown());
  EXPECT_TRUE(plan_warnings(plan).empty());
  plan.cost.total = 3.987;
  plan.scenario_costs[1].limit = 100.0;
  plan.scenario_costs[2].fault = 5.0;
  plan.scenario_costs[3].fault = 5.0;
  EXPECT_EQ(plan_warnings(plan),
            (std::vector<std::string>{"the plan's cost 3.987 is above the untuned PID's 3.75 on the same scenarios: "
                                      "more particles or iterations, or another method, may do better",
                                      "the plan's reference leaves a joint limit (q, qd, qdd or jerk) in 1 of 4 "
                                      "tuning scenarios",
                                      "the plan's loop faults (enters its safe state) in 2 of 4 tuning scenarios"}));
}

TEST(Planner, CostEvaluationAllocatesNothing) {
  std::mt19937_64 rng(3);
  for (const char* method : {"pso_nn", "pid", "computed_torque", "zvd"}) {
    PlanProblem problem = Planner(testing::paper3(), small(method)).problem(kStart, kGoal, kDuration, kHold);
    problem.cost(problem.initial_guess());
    std::vector<Eigen::VectorXd> points;
    for (int k = 0; k < 3; ++k) points.push_back(random_point(problem, rng));
    testing::AllocationCounter counter;
    for (const Eigen::VectorXd& x : points) problem.cost(x);
    EXPECT_EQ(counter.count(), 0u) << method;
  }
}

TEST(Planner, CostIsTheSameOnEveryWorkerAndRepeatable) {
  PlanProblem problem = Planner(testing::paper3(), small("pso_nn")).problem(kStart, kGoal, kDuration, kHold);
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
  PlanProblem problem = Planner(testing::paper3(), small("pid")).problem(kStart, kGoal, kDuration, kHold);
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
  const Plan nn = plan("pso_nn", 6, 10);
  const Plan pid = plan("pid", 6, 10);
  const Plan link = plan("pid_link", 6, 10);
  const Plan fnn = plan("fnn");
  EXPECT_EQ(nn.pso.evaluations, pid.pso.evaluations);
  EXPECT_EQ(link.pso.evaluations, pid.pso.evaluations);
  EXPECT_LT(nn.cost.total, fnn.cost.total);
  for (const Plan* p : {&nn, &pid, &link}) EXPECT_LE(p->pso.history.back(), p->pso.history.front()) << p->method.name();
  // pid_link starts as the plain PID: link-side gains 0, the same cost.
  PlanProblem plain = Planner(testing::paper3(), small("pid")).problem(kStart, kGoal, kDuration, kHold);
  PlanProblem linked = Planner(testing::paper3(), small("pid_link")).problem(kStart, kGoal, kDuration, kHold);
  EXPECT_EQ(linked.dimension(), plain.dimension() + 6);
  EXPECT_EQ(linked.cost(linked.initial_guess()), plain.cost(plain.initial_guess()));
}

TEST(Planner, SavedPlanReplaysBitForBitThroughTheLoopConfig) {
  for (const char* method : {"pso_nn", "pid", "pid+bspline", "computed_torque", "fnn", "scurve", "zvd", "ei"}) {
    const Plan p = plan(method, 3, 2);
    const std::string path = ::testing::TempDir() + "plan_" + std::string(method) + ".yaml";
    io::save_plan(p, path);
    const io::LoopConfig config = io::load_loop_config(path);
    auto loop = config.make_loop();
    loop->run(config.options.steps);
    const LoopLog log = p.simulate();
    EXPECT_TRUE(same_log(loop->log(), log)) << method;
    const Plan back = io::load_plan(path);
    EXPECT_EQ(back.method.name(), method);
    // The move as given, from the trajectory and the loop's steps, in the plan and in its file.
    for (const Plan* q : {&p, &back}) {
      EXPECT_TRUE(q->q_start() == kStart && q->q_goal() == kGoal) << method;
      EXPECT_EQ(q->duration(), kDuration) << method;
      EXPECT_EQ(q->hold(), kHold) << method;
    }
    EXPECT_TRUE(same_log(back.simulate(), log)) << method;
    EXPECT_EQ(back.metrics.rms_error, p.metrics.rms_error) << method;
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
  const Plan p = plan("fnn");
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
  PlannerOptions o = small("pid", 4, 10);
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
  const Planner planner(robot.with_flexibility(flex), small("zvd"));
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
  const Mode paper = first_mode(Planner(robot, small("zvd")).model(), kGoal);
  EXPECT_GT(paper.frequency_hz, 6.0);
  EXPECT_LT(paper.frequency_hz, 22.0);
  EXPECT_GT(paper.damping_ratio, 0.0);
  EXPECT_LT(paper.damping_ratio, 0.05);
}

TEST(Planner, EveryReferenceArrivesAtTheDuration) {
  for (const char* method : {"pso_nn", "pid", "scurve", "zvd", "ei"}) {
    const auto ref = Planner(testing::paper3(), small(method)).reference(kStart, kGoal, kDuration);
    EXPECT_NEAR(ref->duration(), kDuration, 1e-12) << method;
    TrajectorySample s;
    ref->sample(kDuration, s);
    EXPECT_LT((s.q - VectorJ(kGoal)).cwiseAbs().maxCoeff(), 1e-12) << method;
  }
}

TEST(Planner, ToolPoseGoalIsReachedThroughIk) {
  const RobotModel robot = testing::paper3();
  Kinematics kinematics(robot);
  const Eigen::Matrix4d pose = kinematics.tool_pose(VectorJ(kGoal)).matrix();
  const Plan p = Planner(robot, small("fnn")).plan_to_pose(kStart, pose, kDuration, kHold);
  EXPECT_LT((kinematics.tool_pose(VectorJ(p.q_goal())).translation() - pose.topRightCorner<3, 1>()).norm(), 1e-6);
  Eigen::Matrix4d far = pose;
  far(0, 3) = 2.0;  // the arm reaches 0.24 m from the shoulder
  EXPECT_THROW(Planner(robot, small("fnn")).plan_to_pose(kStart, far, kDuration, kHold), FailureError);
}

TEST(Planner, RejectsBadInputNamingTheValue) {
  const RobotModel robot = testing::paper3();
  const Planner planner(robot, small("fnn"));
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
  PlannerOptions o = small("pid");
  o.pso.particles = 1;
  EXPECT_NE(options_error(o, robot).find("particles"), std::string::npos);
  o = small("pid");
  o.weights.jitter_peak = -1.0;
  EXPECT_NE(options_error(o, robot).find("weights.jitter_peak"), std::string::npos);
  o = small("scurve");
  o.method.controller = ControllerKind::ComputedTorque;
  EXPECT_NE(options_error(o, robot).find("reference: 'scurve' is only tracked by controller pid"), std::string::npos);
  o = small("pid");
  o.method.tuned = false;
  EXPECT_NE(options_error(o, robot).find("tuned: false is only available"), std::string::npos);
  o = small("pso_nn");
  o.interior_points = 0;
  EXPECT_NE(options_error(o, robot).find("interior_points"), std::string::npos);
  o = small("pid");
  o.pid.kp = VectorJ::Constant(2, 10.0);
  EXPECT_NE(options_error(o, robot).find("pid.kp"), std::string::npos);
  o = small("pid");
  o.loop.plant.payload = nan;
  EXPECT_NE(options_error(o, robot).find("loop.plant.payload"), std::string::npos);
  o = small("zvd");
  o.flexible = false;
  EXPECT_NE(testing::invalid_input([&] { Planner(robot, o).plan(kStart, kGoal, kDuration, kHold); }).find("no flexible joint"),
            std::string::npos);
}

TEST(Planner, RigidVariantPlans) {
  PlannerOptions o = small("pso_nn", 3, 2);
  o.flexible = false;
  const Plan p = Planner(testing::paper3(), o).plan(kStart, kGoal, kDuration, kHold);
  EXPECT_FALSE(p.robot->is_flexible());
  EXPECT_TRUE(std::isfinite(p.cost.total));
  EXPECT_LT(p.metrics.rms_error.maxCoeff(), 0.05);
}

TEST(Planner, DefaultGainsFollowTheInertiaAndKeepTheUntunedPidStableOnEveryRobot) {
  std::mt19937_64 rng(5);
  const RobotModel chain = testing::random_chain(rng, 5, DhConvention::Standard, false);  // no torque limits
  for (const RobotModel& robot : {testing::paper3(), testing::arm7(), chain}) {
    PlannerOptions o = small("pid");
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
  PlannerOptions o = small("pid");
  TorqueDisturbance kick;
  kick.kind = DisturbanceKind::Step;
  kick.amplitude = 1e7;
  kick.joint = 2;
  kick.start = 2.0;
  kick.side = DisturbanceSide::Link;
  o.loop.disturbances.torques.push_back(kick);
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

// The PSO cost of the initial guess with a NaN link encoder on joint 1 from `fault_time` [s].
double cost_with_fault(double fault_time, const SafetyOptions& safety = SafetyOptions()) {
  PlannerOptions o = small("pid");
  SensorFault nan;
  nan.joint = 1;
  nan.start = fault_time;
  o.loop.faults = {nan};
  o.loop.safety = safety;
  PlanProblem problem = Planner(testing::paper3(), o).problem(kStart, kGoal, kDuration, kHold);
  return problem.cost(problem.initial_guess());
}

TEST(Planner, AFaultedRunIsCostedUpToItsFault) {
  // Runs identical up to the fault and different after it (another safe state) cost the same.
  SafetyOptions zero_torque;
  zero_torque.mode = SafeMode::ZeroTorque;
  SafetyOptions stiff_hold;
  stiff_hold.kp = vec({80.0, 80.0, 40.0});
  const double held = cost_with_fault(1.0);
  EXPECT_EQ(held, cost_with_fault(1.0, zero_torque));
  EXPECT_EQ(held, cost_with_fault(1.0, stiff_hold));
  // A faulted run ranks behind the run without a fault, and a later fault before an earlier one.
  PlanProblem nominal = Planner(testing::paper3(), small("pid")).problem(kStart, kGoal, kDuration, kHold);
  const double fault_free = nominal.cost(nominal.initial_guess());
  const double penalty = CostWeights().fault_penalty;
  EXPECT_GT(held, fault_free + penalty);
  EXPECT_LT(cost_with_fault(2.0), held);
  EXPECT_LT(held, cost_with_fault(0.2));
  EXPECT_EQ(cost_with_fault(0.0), 2.0 * penalty);
}

TEST(Planner, RunCostIgnoresTheCyclesAfterTheFault) {
  // The same cost from a whole logged run (safe state included) as from one stopped at its fault.
  const io::LoopConfig c = io::load_loop_config(testing::data_path("control/paper3_pid.yaml"), {testing::preset_dir()});
  io::LoopConfig faulted = io::load_loop_config(testing::data_path("control/paper3_pid.yaml"), {testing::preset_dir()});
  faulted.options.faults = {SensorFault{SensorFaultKind::Missing, true, 2, 1.0}};
  auto nominal = c.make_loop();
  nominal->run(3000);
  const CostModel model(*c.robot, CostWeights(), nominal->evaluate(), 3000, std::vector<bool>(3, true));
  std::vector<std::uint8_t> reference_out(3000, 0);
  auto whole = faulted.make_loop(), stopped = faulted.make_loop();
  whole->run(3000);
  stopped->run_until_fault(3000);
  ASSERT_EQ(whole->log().fault_cycle, stopped->log().fault_cycle);
  ASSERT_LT(stopped->log().size, 3000);
  const CostBreakdown a = run_cost(*whole, model, reference_out, 0.1, kVibrationCutoffHz);
  const CostBreakdown b = run_cost(*stopped, model, reference_out, 0.1, kVibrationCutoffHz);
  EXPECT_EQ(a.total, b.total);
  EXPECT_EQ(a.tracking, b.tracking);
  EXPECT_GT(a.fault, CostWeights().fault_penalty);
}

// The loop of the default options is the paper3 scenario the planner always ran: the move adds its
// steps, hold window and the ripple (stopping with the move) ahead of the loop's own torques.
TEST(PlannerOptions, DefaultLoopIsThePaper3ScenarioAndTheMoveAddsItsOwn) {
  PlannerOptions o;
  TorqueDisturbance kick;
  kick.kind = DisturbanceKind::Step;
  kick.amplitude = 0.5;
  o.loop.disturbances.torques.push_back(kick);
  const LoopOptions l = Planner(testing::paper3(), o).loop_options(kDuration, kHold);
  EXPECT_EQ(l.period, 1e-3);
  EXPECT_EQ(l.steps, 3001);
  EXPECT_EQ(l.hold_start, kDuration);
  EXPECT_EQ(l.plant.payload, 0.1);
  EXPECT_EQ(l.plant.substeps, 1);
  EXPECT_EQ(l.sensors.link_noise, 2e-5);
  EXPECT_EQ(l.sensors.motor_noise, 2e-5);
  EXPECT_EQ(l.sensors.quantization, 0.0);
  EXPECT_EQ(l.sensors.velocity_cutoff_hz, 200.0);
  EXPECT_EQ(l.sensors.seed, 1u);
  EXPECT_EQ(l.disturbances.seed, 2u);
  EXPECT_TRUE(l.faults.empty());
  ASSERT_EQ(l.disturbances.torques.size(), 3u);
  const std::pair<double, double> ripple[] = {{0.05, 3.0}, {0.02, 7.0}};
  for (int i = 0; i < 2; ++i) {
    const TorqueDisturbance& d = l.disturbances.torques[i];
    EXPECT_EQ(d.kind, DisturbanceKind::Sine);
    EXPECT_EQ(d.amplitude, ripple[i].first);
    EXPECT_EQ(d.frequency_hz, ripple[i].second);
    EXPECT_EQ(d.joint, -1);
    EXPECT_EQ(d.stop, kDuration);
  }
  EXPECT_EQ(l.disturbances.torques[2].kind, DisturbanceKind::Step);
  EXPECT_EQ(l.disturbances.torques[2].stop, kick.stop);  // the loop's own torques are kept as given
}

TEST(PlannerOptions, BadLoopValuesNameTheirLoopKey) {
  const RobotModel robot = testing::paper3();
  const auto error = [&](const std::function<void(PlannerOptions&)>& change) {
    PlannerOptions o;
    change(o);
    return testing::invalid_input([&] { Planner(robot, o); });
  };
  EXPECT_NE(error([](PlannerOptions& o) { o.loop.period = 0.0; }).find("loop.period"), std::string::npos);
  EXPECT_NE(error([](PlannerOptions& o) { o.loop.plant.substeps = 0; }).find("loop.plant.substeps"), std::string::npos);
  EXPECT_NE(error([](PlannerOptions& o) { o.loop.sensors.link_noise = -1.0; }).find("loop.sensors.link_noise"),
            std::string::npos);
  EXPECT_NE(error([](PlannerOptions& o) { o.loop.disturbances.torques.emplace_back().joint = 5; })
                .find("loop.disturbances.torques[0]"),
            std::string::npos);
  EXPECT_NE(error([](PlannerOptions& o) { o.loop.safety.stuck_time = 0.0; }).find("loop.safety.stuck_time"),
            std::string::npos);
  EXPECT_NE(error([](PlannerOptions& o) { o.ripple[1].amplitude = std::nan(""); }).find("ripple[1].amplitude"),
            std::string::npos);
}

// steps and hold_start follow from the move: a value set for them is refused, not overwritten.
TEST(PlannerOptions, MoveFieldsOfTheLoopAreRefused) {
  PlannerOptions o;
  o.loop.steps = 500;
  EXPECT_EQ(testing::invalid_input([&] { o.validate(3); }),
            "loop.steps: is the move's ((duration + hold) / period + 1 cycles): leave it 0, got 500");
  o.loop.steps = 0;
  o.loop.hold_start = 1.0;
  EXPECT_EQ(testing::invalid_input([&] { o.validate(3); }),
            "loop.hold_start: is the move's duration: leave it unset, got 1");
}

}  // namespace
}  // namespace psofnn
