// The stable online learning rule: projection, leakage, normalized rate, dead zone; and saved
// PSO-NN plans holding for 10^6 cycles.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "psofnn/io/loop_config.hpp"
#include "robots.hpp"
#include "support.hpp"

namespace psofnn {
namespace {

FuzzyNeuralNetwork network(std::uint64_t seed = 3) {
  FuzzyNeuralNetwork net(2, 5, 1, seed);
  net.initialize_from_ranges(Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, 1));
  return net;
}

TEST(LearningRule, ProjectionKeepsEveryParameterInItsBoxWhateverTheRate) {
  FuzzyNeuralNetwork net = network();
  const Eigen::VectorXd p0 = net.parameters();
  const Eigen::VectorXd lower = p0.array() - 0.5, upper = p0.array() + 0.5;
  net.set_learning_bounds(lower, upper);
  FuzzyNeuralNetwork free = net;
  free.set_learning_bounds(Eigen::VectorXd::Constant(p0.size(), -INFINITY), Eigen::VectorXd::Constant(p0.size(), INFINITY));
  std::mt19937_64 rng(1);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector2d x(normal(rng), normal(rng));
    const Eigen::VectorXd e = Eigen::VectorXd::Constant(1, -5.0);  // a feedback that never stops pushing
    net.train_with_output_error(x, e, 100.0);
    free.train_with_output_error(x, e, 100.0);
  }
  EXPECT_TRUE(((net.parameters() - lower).array() >= 0.0).all());
  EXPECT_TRUE(((upper - net.parameters()).array() >= 0.0).all());
  // Without the box the same steps leave it: the projection is what bounds the network.
  EXPECT_GT((free.parameters() - p0).cwiseAbs().maxCoeff(), 100.0);
}

TEST(LearningRule, NormalizedStepIsShorterThanHalfTheRate) {
  FuzzyNeuralNetwork net = network();
  LearningRule rule;
  rule.normalized = true;
  net.set_learning_rule(rule);
  for (double error : {1e-3, 1.0, 1e3, 1e6}) {
    const Eigen::VectorXd before = net.parameters();
    net.train_with_output_error(Eigen::Vector2d(0.2, -0.1), Eigen::VectorXd::Constant(1, error), 0.5);
    EXPECT_LE((net.parameters() - before).norm(), 0.25 + 1e-12) << error;
  }
}

TEST(LearningRule, LeakagePullsBackToTheParametersLastSetAndTheDeadZoneStopsSmallErrors) {
  FuzzyNeuralNetwork net = network();
  const Eigen::VectorXd p0 = net.parameters();
  Eigen::VectorXd moved = p0;
  moved.tail(5).setConstant(1.0);  // weights away from zero
  net.set_parameters(moved);
  Eigen::VectorXd anchor = moved;
  LearningRule rule;
  rule.leakage = 0.5;
  rule.dead_zone = 0.1;
  net.set_learning_rule(rule);
  // Inside the dead zone nothing moves, leakage included.
  net.train_with_output_error(Eigen::Vector2d(0.1, 0.1), Eigen::VectorXd::Constant(1, 0.1), 0.2);
  EXPECT_EQ(net.parameters(), anchor);
  // Outside it, the gradient step is followed by a pull of rate x leakage = 10 % back to the anchor.
  FuzzyNeuralNetwork plain = net;
  plain.set_learning_rule(LearningRule());
  plain.train_with_output_error(Eigen::Vector2d(0.1, 0.1), Eigen::VectorXd::Constant(1, 0.5), 0.2);
  net.train_with_output_error(Eigen::Vector2d(0.1, 0.1), Eigen::VectorXd::Constant(1, 0.5), 0.2);
  const Eigen::VectorXd expected = plain.parameters() - 0.1 * (plain.parameters() - anchor);
  EXPECT_LT((net.parameters() - expected).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_NE(testing::invalid_input([&] {
              LearningRule bad;
              bad.leakage = -1.0;
              net.set_learning_rule(bad);
            }).find("leakage"),
            std::string::npos);
  EXPECT_NE(testing::invalid_input([&] { net.set_learning_bounds(p0, p0.array() - 1.0); }).find("upper[0]"),
            std::string::npos);
}

// A loop config whose controller learns at `rate`, holding at the paper3 goal for `seconds`.
io::LoopConfig holding(const std::string& plan, int cycles, std::optional<double> rate = std::nullopt) {
  io::LoopConfig config = io::load_loop_config(plan);
  config.options.steps = cycles;
  if (rate) {
    Eigen::VectorXd p = config.controller->parameters();
    p[2 * config.robot->dof()] = *rate;
    config.controller->set_parameters(p);
  }
  return config;
}

std::vector<std::string> saved_plans() {
  std::vector<std::string> plans;
  for (const auto& entry : std::filesystem::directory_iterator(testing::data_path("plans"))) {
    if (entry.path().extension() == ".yaml") plans.push_back(entry.path().string());
  }
  std::sort(plans.begin(), plans.end());
  return plans;
}

TEST(LearningRule, AtLeastTwoPsoNnPlansAreSaved) { EXPECT_GE(saved_plans().size(), 2u); }

// Every saved PSO-NN plan holds its goal for 10^6 cycles (1,000 s; 10^5 under the sanitizers) without a
// fault, its network stays in its box and does not drift further from its tuned values in the second
// half of the hold than in the first (by more than a tenth of the box), and the tool stays at the goal.
// One test per plan, so ctest runs the plans in parallel.
class SavedPsoNnPlan : public ::testing::TestWithParam<std::string> {};

TEST_P(SavedPsoNnPlan, HoldsLongWithoutFaultOrGrowingParameters) {
  const int half_hold = testing::kSanitized ? 50'000 : 500'000;
  io::LoopConfig config = holding(GetParam(), 2 * half_hold);
  std::unique_ptr<ControlLoop> loop = config.make_loop();
  const auto& fnn = dynamic_cast<const FnnController&>(loop->controller());
  const Eigen::VectorXd tuned = fnn.networks()[0].parameters();
  const Eigen::VectorXd box = fnn.networks()[0].learning_upper() - fnn.networks()[0].learning_lower();
  const auto drift = [&] { return ((fnn.networks()[0].parameters() - tuned).cwiseAbs().array() / box.array()).maxCoeff(); };
  loop->run(half_hold);
  const double half = drift();
  loop->run(half_hold);
  ASSERT_EQ(loop->log().fault_cycle, -1) << fault_name(loop->log().first_fault);
  EXPECT_LE(drift(), std::min(1.0, half + 0.1));
  const LoopLog& log = loop->log();
  double error = 0.0;
  for (int k = log.size - 10'000; k < log.size; ++k) error = std::max(error, (log.q_ref.row(k) - log.q.row(k)).cwiseAbs().maxCoeff());
  EXPECT_LT(error, 0.01) << "rad in the last 10 s";
}

INSTANTIATE_TEST_SUITE_P(LearningRule, SavedPsoNnPlan, ::testing::ValuesIn(saved_plans()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return std::filesystem::path(info.param).stem().string();
                         });

// The same plans given a learning rate 100 x the PSO's largest keep their networks finite and in
// their boxes. Each arm falls into a limit cycle: two at full torque (the nominal plan's link 3
// passes 8 qd_max; the K = 4 plan's chatters at 4.7 qd_max), which the saturation check sees; the
// third below the torque limit, which the hold's motion check sees. The safe state stops each arm
// within 0.5 rad of where it was and, once the move's ripple has ended, holds it still.
TEST(LearningRule, LargeLearningRateStaysBounded) {
  for (const std::string& plan : saved_plans()) {
    SCOPED_TRACE(plan);
    io::LoopConfig config = holding(plan, 20'000, 10.0);
    std::unique_ptr<ControlLoop> loop = config.make_loop();
    loop->run(20'000);
    const auto& net = dynamic_cast<const FnnController&>(loop->controller()).networks()[0];
    EXPECT_TRUE(net.parameters().allFinite());
    EXPECT_TRUE(((net.parameters() - net.learning_lower()).array() >= 0.0).all());
    EXPECT_TRUE(((net.learning_upper() - net.parameters()).array() >= 0.0).all());
    const LoopLog& log = loop->log();
    // The previous rule's plan swings link 3 at up to 1.6 qd_max for the whole hold, in a limit cycle
    // that never saturates: the hold's motion check catches it 2 s into the hold.
    const bool previous_rule = plan.find("previous_rule") != std::string::npos;
    ASSERT_EQ(log.first_fault, previous_rule ? FaultCode::OverSpeed : FaultCode::Saturation) << fault_name(log.first_fault);
    // 1 s after the fault and after the plan's ripple, which no hold short of a brake stops
    const int rest = std::max(log.fault_cycle, testing::undisturbed_from(config.options)) + 1000;
    for (int j = 0; j < log.dof; ++j) {
      EXPECT_LT(testing::drift(log, j, log.fault_cycle), 0.5) << j;
      EXPECT_LT(log.qd.col(j).tail(log.size - rest).cwiseAbs().maxCoeff(), 0.01) << j;
    }
  }
}

// That limit cycle is a real runaway, not the speed estimate: with every divergence check off the
// true link speed (the plant's, not the filtered encoder difference) stays beyond 8 qd_max into the
// 10th second (9.5 qd_max measured) while joint 3's torque sits at +-tau_max (38 % of the last 5 s).
TEST(LearningRule, LargeLearningRateRunawayIsReal) {
  io::LoopConfig config = holding(testing::data_path("plans/pso_nn_30x60_nominal.yaml"), 10'000, 10.0);
  SafetyOptions& safety = config.options.safety;
  safety.speed_limit = safety.hold_speed_limit = safety.hold_motion_limit = safety.hold_growth_limit = safety.tracking_limit = safety.saturation_time =
      safety.deflection_limit = safety.stuck_time = std::numeric_limits<double>::infinity();
  std::unique_ptr<ControlLoop> loop = config.make_loop();
  loop->run(10'000);
  const LoopLog& log = loop->log();
  ASSERT_EQ(log.fault_cycle, -1) << fault_name(log.first_fault);
  const double qd_max = config.robot->links()[2].limits.qd_max;
  const double tau_max = config.robot->links()[2].limits.tau_max;
  EXPECT_GT(log.qd.col(2).tail(1000).cwiseAbs().maxCoeff(), 8.0 * qd_max);
  const int saturated = (log.tau.col(2).tail(5000).array().abs() >= tau_max * (1.0 - 1e-9)).count();
  EXPECT_GT(saturated, 1500) << "of the last 5,000 cycles";
}

}  // namespace
}  // namespace psofnn
