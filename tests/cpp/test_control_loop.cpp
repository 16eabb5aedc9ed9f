#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "psofnn/io/loop_config.hpp"
#include "robots.hpp"
#include "support.hpp"

namespace psofnn {
namespace {

using testing::same_log;

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

using testing::config;

TEST(ControlLoop, BitForBitDeterministicAcrossLoopsAndResets) {
  const io::LoopConfig c = config("paper3_fnn.yaml");
  auto a = c.make_loop(), b = c.make_loop();
  EXPECT_EQ(a->run(3000), 3000);
  EXPECT_EQ(b->run(3000), 3000);
  EXPECT_TRUE(same_log(a->log(), b->log()));
  const LoopLog first = a->log();
  a->reset();
  a->run(3000);
  EXPECT_TRUE(same_log(first, a->log()));
  // Another sensor seed gives another run.
  io::LoopConfig other = config("paper3_fnn.yaml");
  other.options.sensors.seed = 99;
  auto c2 = other.make_loop();
  c2->run(3000);
  EXPECT_FALSE(same_log(first, c2->log()));
}

// keep_going is asked before every cycle, so a caller stops a run within one cycle of asking; the
// cycles run are those of run(), bit for bit.
TEST(ControlLoop, KeepGoingIsAskedEveryCycle) {
  const io::LoopConfig c = config("paper3_pid.yaml");
  auto loop = c.make_loop();
  int asked = 0;
  EXPECT_EQ(loop->run(3000, [&] { return ++asked <= 123; }), 123);
  EXPECT_EQ(asked, 124);
  EXPECT_EQ(loop->run(3000, [] { return true; }), 3000 - 123);
  auto whole = c.make_loop();
  whole->run(3000);
  EXPECT_TRUE(same_log(whole->log(), loop->log()));
}

TEST(ControlLoop, HundredThousandStepsAllocateNothing) {
  io::LoopConfig c = config("paper3_fnn.yaml");
  c.options.steps = 100000;
  c.options.disturbances.torques.push_back({DisturbanceKind::Noise, 0.01, 0, 0, -1, 0, 50, DisturbanceSide::Motor});
  c.options.disturbances.payload_changes.push_back({2.0, 0.3});
  auto loop = c.make_loop();
  const Eigen::VectorXd p = loop->controller().parameters();
  testing::AllocationCounter counter;
  for (int k = 0; k < 100000; ++k) ASSERT_EQ(loop->step(), LoopStatus::Ok) << k;
  loop->evaluate();
  // The PSO cycle: reset, new parameters, run, evaluate.
  loop->reset();
  loop->controller().set_parameters(p);
  loop->run(3000);
  loop->evaluate();
  EXPECT_EQ(counter.count(), 0u);
}

TEST(ControlLoop, LogRowsHoldTimeReferenceAndKinematics) {
  auto loop = config("paper3_pid.yaml").make_loop();
  loop->run(1000);
  const LoopLog& log = loop->log();
  EXPECT_EQ(log.size, 1000);
  EXPECT_EQ(loop->run(5000), 2000);  // stops when the log is full
  EXPECT_EQ(loop->step(), LoopStatus::LogFull);
  Kinematics kin(loop->model());
  TrajectorySample ref;
  for (int k : {0, 700, 2999}) {
    EXPECT_DOUBLE_EQ(log.t[k], k * 1e-3);
    loop->reference().sample(log.t[k], ref);
    EXPECT_EQ(VectorJ(log.q_ref.row(k).transpose()), ref.q);
    const VectorJ q = log.q.row(k).transpose();
    EXPECT_LT((log.tool.row(k).transpose() - kin.tool_pose(q).translation()).norm(), 1e-15);
    const auto& links = kin.compute_link_positions(q);
    for (int i = 0; i < 3; ++i) EXPECT_LT((log.links.block<1, 3>(k, 3 * i) - links.row(i)).norm(), 1e-15);
  }
}

TEST(ControlLoop, ControllersTrackThePaperMove) {
  for (const char* name : {"paper3_pid.yaml", "paper3_ct.yaml", "paper3_fnn.yaml"}) {
    SCOPED_TRACE(name);
    auto loop = config(name).make_loop();
    EXPECT_EQ(loop->run(3000), 3000);
    const Metrics& m = loop->evaluate();
    EXPECT_EQ(loop->log().first_fault, FaultCode::None);
    // docs/design.md §5: collocated feedback keeps RMS errors in the tens of mrad at most.
    EXPECT_LT(m.rms_error.maxCoeff(), 0.03);
    EXPECT_LT(m.static_error_mm, 6.0);
    EXPECT_GT(m.rms_error.maxCoeff(), 1e-4);  // the unmodelled payload and ripple do show
  }
}

// Checks the loop survived a fault: recorded at `cycle`, safe afterwards, finite bounded torques.
void expect_survived(ControlLoop& loop, FaultCode code, int cycle) {
  const LoopLog& log = loop.log();
  EXPECT_EQ(log.first_fault, code) << fault_name(log.first_fault);
  EXPECT_EQ(log.fault_cycle, cycle);
  EXPECT_NE(log.faults[cycle] & static_cast<std::int32_t>(code), 0);
  EXPECT_TRUE(loop.in_safe_state());
  const VectorJ tau_max = loop.model().tau_max();
  for (int k = 0; k < log.size; ++k) {
    ASSERT_TRUE(log.tau.row(k).allFinite()) << k;
    ASSERT_TRUE(log.q.row(k).allFinite()) << k;
    for (int j = 0; j < 3; ++j) ASSERT_LE(std::abs(log.tau(k, j)), tau_max[j]) << k;
  }
}

TEST(ControlLoop, SensorNanFaultHoldsTheArm) {
  auto loop = config("paper3_pid.yaml", "faults: [{type: sensor_nan, joint: 1, start: 0.8, stop: 0.9}]\n").make_loop();
  EXPECT_EQ(loop->run(800), 800);
  EXPECT_EQ(loop->step(), LoopStatus::Fault);
  EXPECT_EQ(loop->step(), LoopStatus::Safe);
  loop->run(3000);
  expect_survived(*loop, FaultCode::SensorNan, 800);
  // The hold keeps the arm near where it was at the fault, well short of the goal.
  const LoopLog& log = loop->log();
  EXPECT_LT((log.q.row(2999) - log.q.row(800)).cwiseAbs().maxCoeff(), 0.05);
  EXPECT_GT((log.q_ref.row(2999) - log.q.row(2999)).cwiseAbs().maxCoeff(), 0.2);
}

TEST(ControlLoop, MissingMotorEncoderFault) {
  auto loop = config("paper3_fnn.yaml",
                     "faults: [{type: sensor_missing, encoder: motor, joint: 2, start: 0.5}]\n"
                     "safety: {mode: zero_torque}\n")
                  .make_loop();
  loop->run(3000);
  expect_survived(*loop, FaultCode::SensorMissing, 500);
  EXPECT_EQ(loop->log().tau.bottomRows(2000).cwiseAbs().maxCoeff(), 0.0);
}

// A working controller that starts misbehaving at a given cycle.
class FaultyController final : public Controller {
 public:
  FaultyController(const Controller& inner, int cycle, double value)
      : inner_(inner.clone()), cycle_(cycle), value_(value) {}
  FaultyController(const FaultyController& other)
      : inner_(other.inner_->clone()), cycle_(other.cycle_), count_(other.count_), value_(other.value_) {}
  int dof() const override { return 3; }
  void reset() override {
    count_ = 0;
    inner_->reset();
  }
  const VectorJ& compute(const TrajectorySample& r, const Measurement& m, double dt) override {
    tau_ = inner_->compute(r, m, dt);
    if (count_++ >= cycle_) tau_.setConstant(value_);
    return tau_;
  }
  const Eigen::VectorXd& parameters() const override { return parameters_; }
  void set_parameters(const Eigen::Ref<const Eigen::VectorXd>&) override {}
  std::vector<ParameterBlock> parameter_blocks() const override { return {}; }
  std::unique_ptr<Controller> clone() const override { return std::make_unique<FaultyController>(*this); }

 private:
  std::unique_ptr<Controller> inner_;
  int cycle_, count_ = 0;
  double value_;
  VectorJ tau_;
  Eigen::VectorXd parameters_;
};

TEST(ControlLoop, ControllerNanAndOutOfLimitFaults) {
  const io::LoopConfig c = config("paper3_pid.yaml");
  for (const auto& [value, code] : {std::pair{std::numeric_limits<double>::quiet_NaN(), FaultCode::ControllerNan},
                                    std::pair{50.0, FaultCode::ControllerLimit}}) {
    ControlLoop loop(*c.robot, *c.reference, FaultyController(*c.controller, 1234, value), c.options);
    loop.run(3000);
    expect_survived(loop, code, 1234);
  }
}

TEST(ControlLoop, PlantDivergenceHalts) {
  auto loop = config("paper3_pid.yaml",
                     "disturbances: {torques: [{type: step, amplitude: 1.0e9, joint: 0, side: link, start: 0.3}]}\n")
                  .make_loop();
  EXPECT_EQ(loop->run(3000), 301);
  EXPECT_EQ(loop->step(), LoopStatus::Halted);
  const LoopLog& log = loop->log();
  EXPECT_EQ(log.first_fault, FaultCode::PlantDiverged);
  EXPECT_EQ(log.fault_cycle, 300);
  EXPECT_TRUE(log.q.topRows(log.size).allFinite());
}

TEST(ControlLoop, JointLimitViolationFault) {
  io::LoopConfig c = config("paper3_pid.yaml");
  std::vector<JointLimits> limits = c.robot->limits();
  limits[0].q_max = 0.5;  // the move takes joint 0 to 1.0 rad
  const RobotModel limited = c.robot->with_limits(limits);
  ControlLoop loop(limited, *c.reference, *c.controller, c.options);
  loop.run(3000);
  const int cycle = loop.log().fault_cycle;
  expect_survived(loop, FaultCode::JointLimit, cycle);
  EXPECT_GT(loop.log().q(cycle, 0), 0.5 - 1e-3);
  EXPECT_LT(loop.log().q(cycle - 1, 0), 0.5 + 1e-3);
}

TEST(ControlLoop, DisturbancesAndPayloadChangeAct) {
  auto base = config("paper3_pid.yaml", "disturbances: {}\n").make_loop();
  base->run(3000);
  auto changed = config("paper3_pid.yaml", "disturbances: {payload_changes: [{time: 2.0, mass: 0.4}]}\n").make_loop();
  changed->run(3000);
  // Identical until the change, then the heavier tool sags.
  EXPECT_EQ(base->log().q.topRows(2001), changed->log().q.topRows(2001));
  EXPECT_GT((base->log().tool.row(2999) - changed->log().tool.row(2999)).norm(), 1e-4);
  auto noisy = config("paper3_pid.yaml", "disturbances: {seed: 5, torques: [{type: noise, amplitude: 0.05}]}\n").make_loop();
  noisy->run(3000);
  EXPECT_FALSE(noisy->log().q == base->log().q);
}

TEST(ControlLoop, QuantizedEncoders) {
  auto loop = config("paper3_pid.yaml", "sensors: {quantization: 1.0e-4, noise: 0}\n").make_loop();
  loop->run(100);
  const VectorJ q = loop->measurement().q;
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(q[j] / 1e-4, std::round(q[j] / 1e-4), 1e-6);
}

TEST(ControlLoop, JumpingAndDriftingEncodersReadOffsetValues) {
  // With every check off the loop runs on the wrong readings: they are the true angle plus the
  // offset, or plus the rate times the time since the start.
  const std::string off = "sensors: {noise: 0}\nsafety: {deflection_limit: .inf, stuck_time: .inf, speed_limit: .inf, hold_speed_limit: .inf, "
                          "tracking_limit: .inf, saturation_time: .inf}\n";
  auto loop = config("paper3_pid.yaml", off +
                                            "faults: [{type: sensor_jump, encoder: motor, joint: 1, start: 0.2, offset: 0.3},"
                                            " {type: sensor_drift, joint: 2, start: 0.1, rate: -0.5}]\n")
                  .make_loop();
  loop->run(500);
  ASSERT_FALSE(loop->in_safe_state());
  // The measurement is of the last cycle (t = 0.499 s), before that cycle's integration.
  const LoopLog& log = loop->log();
  EXPECT_NEAR(loop->measurement().theta[1], log.theta(499, 1) + 0.3, 1e-12);
  EXPECT_NEAR(loop->measurement().q[2], log.q(499, 2) - 0.5 * (0.499 - 0.1), 1e-12);
  EXPECT_NEAR(loop->measurement().q[0], log.q(499, 0), 1e-12);
  for (const auto& [fault, error] : std::vector<std::pair<std::string, std::string>>{
           {"{type: sensor_jump, joint: 0}", "faults[0].offset: missing"},
           {"{type: sensor_jump, joint: 0, offset: 0}", "faults[0].offset: must be nonzero and at most 1e3 rad in magnitude, got 0"},
           {"{type: sensor_drift, joint: 0, rate: .nan}", "faults[0].rate: must be nonzero and at most 1e3 rad/s in magnitude, got nan"},
           {"{type: sensor_drift, joint: 0, rate: 2e3}", "faults[0].rate: must be nonzero and at most 1e3 rad/s in magnitude, got 2000"}}) {
    testing::expect_invalid([&, fault = fault] { config("paper3_pid.yaml", "faults: [" + fault + "]\n"); }, error);
  }
}

// The log is preallocated: steps beyond what 4 GiB holds for the robot's joint count are refused,
// naming the key and the value, before anything is sized from them.
TEST(LoopOptions, ALogBeyondTheMemoryLimitIsRefusedBeforeAllocating) {
  LoopOptions o;
  o.steps = kMaxLoopSteps;
  EXPECT_NO_THROW(o.validate(3));  // 2.52 GB
  testing::expect_invalid([&] { o.validate(12); },
                          "steps: a 12-joint log of that many cycles needs 9.00 GB, more than the 4 GiB limit "
                          "(kMaxLogBytes: at most 4772185 cycles), got 10000000");
  o.steps = 4772185;
  EXPECT_NO_THROW(o.validate(12));
  EXPECT_LE(LoopLog::bytes(12, o.steps), kMaxLogBytes);
  EXPECT_GT(LoopLog::bytes(12, o.steps + 1), kMaxLogBytes);
  // Through the loop's constructor (an arm7 robot), before the log is sized.
  io::LoopConfig c = config("paper3_pid.yaml");
  c.options.steps = kMaxLoopSteps;
  const RobotModel arm = testing::arm7();
  testing::expect_invalid([&] { ControlLoop(arm, *c.reference, *c.controller, c.options); }, "steps: a 7-joint log");
}

TEST(LoopConfig, ErrorsNameTheKeyPath) {
  auto message = [](const std::string& name, const std::string& extra) {
    try {
      config(name, extra);
    } catch (const InvalidInputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string pid = read_text(testing::data_path("control/paper3_pid.yaml"));
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string text = pid;
    text.replace(text.find(from), from.size(), to);
    try {
      io::parse_loop_config(text, testing::data_path("control"));
    } catch (const InvalidInputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(replaced("kp: [40, 40, 10]", "kp: [40, 40, -1]"), "controller.kp[2]: must be finite and >= 0, got -1");
  EXPECT_EQ(replaced("kp: [40, 40, 10]", "kp: [40, 40]"),
            "controller.kp: must have 3 entries (one per joint), got 2");
  EXPECT_EQ(replaced("type: pid", "type: lqr"), "controller.type: must be one of pid, computed_torque, fnn, got 'lqr'");
  EXPECT_EQ(replaced("period: 0.001", "period: fast"), "period: must be a number, got 'fast'");
  EXPECT_EQ(replaced("payload: 0.1", "payload: -0.1"), "plant.payload: must be finite and >= 0, got -0.1");
  EXPECT_EQ(replaced("substeps: 1", "substep: 1"),
            "plant.substep: unknown key (known: flexible, payload, coulomb_velocity, substeps, velocity_limit, "
            "viscous_friction, coulomb_friction, brake_torque, brake_frequency_hz)");
  EXPECT_EQ(replaced("robot: ../../../data/paper3.yaml", "robot: nowhere.yaml"), "robot: no robot file or preset named 'nowhere.yaml'");
  EXPECT_EQ(replaced("duration: 1.5", "duration: -1"), replaced("duration: 1.5", "duration: -1"));
  EXPECT_EQ(replaced("duration: 1.5", "duration: -1").rfind("reference: ", 0), 0u);
  EXPECT_EQ(replaced("frequency_hz: 7, joint: all", "frequency_hz: 7, joint: 3"),
            "disturbances.torques[1].joint: must be in [0, 3) or all, got 3");
  EXPECT_EQ(message("paper3_pid.yaml", "faults: [{type: sensor_nan, joint: 0, start: 1, stop: 0.5}]\n"),
            "faults[0].stop: must be > start, got 0.5");
  EXPECT_EQ(message("paper3_pid.yaml", "steps: 0\n"), "steps: must be >= 1, got 0");
  EXPECT_EQ(message("paper3_pid.yaml", "extra: 1\n").rfind("extra: unknown key", 0), 0u);
  EXPECT_EQ(replaced("seed: 1", "seed: -3"), "sensors.seed: must be >= 0, got -3");
  EXPECT_EQ(replaced("controller:", "controller: [1, 2]\nunused:").rfind("unused: unknown key", 0), 0u);
  EXPECT_NE(replaced("reference: {", "reference: {{").find("invalid YAML"), std::string::npos);
  EXPECT_EQ(replaced("steps: 3000", "steps: 3000\nsteps: 10"), "steps: duplicate key");
  EXPECT_EQ(replaced("steps: 3000", "steps: 2000000000"),
            "steps: must be <= 10000000 (the log is preallocated), got 2000000000");
  EXPECT_THROW(io::parse_loop_config("robot: paper3\n", ".", {testing::preset_dir()}), InvalidInputError);
}

TEST(LoopConfig, PresetsReferencesAndRigidPlant) {
  const std::string tail =
      "controller: {type: pid, kp: 30, kd: 1}\n"
      "plant: {flexible: false}\n"
      "steps: 10\n";
  for (const std::string reference :
       {"reference: {type: quintic, q0: [0, 0.3, -0.6], qf: [1.0, 0.9, -1.2], duration: 1.5}",
        "reference: {type: bspline, q0: [0, 0.3, -0.6], qf: [1.0, 0.9, -1.2], duration: 1.5, interior: [[0.5, 0.6, -0.9]]}",
        "reference: {type: scurve, q0: [0, 0.3, -0.6], qf: [1.0, 0.9, -1.2]}",
        "reference: {type: shaped, frequency_hz: 8, damping_ratio: 0.02, base: {type: quintic, q0: [0, 0.3, -0.6], "
        "qf: [1.0, 0.9, -1.2], duration: 1.5}}"}) {
    SCOPED_TRACE(reference);
    const io::LoopConfig c = io::parse_loop_config("robot: paper3\n" + reference + "\n" + tail, ".", {testing::preset_dir()});
    EXPECT_FALSE(c.robot->is_flexible());
    EXPECT_EQ(c.reference->dof(), 3);
    EXPECT_GT(c.reference->duration(), 0.3);
    EXPECT_EQ(c.make_loop()->run(10), 10);
  }
}

// ---- safe state that does not trust the failed sensor ---------------------------------------------

// The safety rule of docs/safety.md: after a sensor fault at 0.5 s the hold keeps every joint within
// 0.05 rad of where it was at the fault until the end of the run (2.5 s later).
constexpr double kHoldTolerance = 0.05;

TEST(SafeState, MissingLinkEncoderHoldsOnTheMotorEncoder) {
  auto loop = config("paper3_pid.yaml", "faults: [{type: sensor_missing, encoder: link, joint: 1, start: 0.5}]\n")
                  .make_loop();
  loop->run(3000);
  expect_survived(*loop, FaultCode::SensorMissing, 500);
  for (int j = 0; j < 3; ++j) EXPECT_LT(testing::drift(loop->log(), j, 500), kHoldTolerance) << j;
}

TEST(SafeState, NanMotorEncoderHoldsOnTheLinkEncoderThroughTheSpring) {
  for (const char* kind : {"sensor_nan", "sensor_missing"}) {
    SCOPED_TRACE(kind);
    auto loop = config("paper3_fnn.yaml", testing::sensor_fault(kind, "motor", 2, 0.5)).make_loop();
    loop->run(3000);
    expect_survived(*loop, std::string(kind) == "sensor_nan" ? FaultCode::SensorNan : FaultCode::SensorMissing, 500);
    for (int j = 0; j < 3; ++j) EXPECT_LT(testing::drift(loop->log(), j, 500), kHoldTolerance) << j;
  }
}

TEST(SafeState, StuckEncodersAreDetectedAndDistrusted) {
  for (const char* side : {"link", "motor"}) {
    for (int joint : {1, 2}) {
      SCOPED_TRACE(std::string(side) + " " + std::to_string(joint));
      auto loop = config("paper3_pid.yaml", testing::sensor_fault("sensor_stuck", side, joint, 0.5)).make_loop();
      loop->run(3000);
      const LoopLog& log = loop->log();
      ASSERT_TRUE(loop->in_safe_state());
      EXPECT_TRUE(log.first_fault == FaultCode::SensorStuck || log.first_fault == FaultCode::SensorImplausible)
          << fault_name(log.first_fault);
      EXPECT_LT(log.fault_cycle, 500 + 200) << "detected within 0.2 s";
      // A stuck motor encoder is recognized once the arm has sped up (the controller saw no motion):
      // braking from there on the motor model takes the joints up to 0.25 rad.
      const double tolerance = std::string(side) == "link" ? kHoldTolerance : 0.25;
      for (int j = 0; j < 3; ++j) EXPECT_LT(testing::drift(log, j, log.fault_cycle), tolerance) << j;
    }
  }
}

TEST(SafeState, StuckEncoderOfARigidJointWhilePushing) {
  io::LoopConfig c = config("paper3_pid.yaml", "plant: {flexible: false, payload: 0.1}\n"
                                           "faults: [{type: sensor_stuck, joint: 1, start: 0.5}]\n");
  auto loop = c.make_loop();
  loop->run(3000);
  const LoopLog& log = loop->log();
  ASSERT_TRUE(loop->in_safe_state());
  // Nothing to hold the joint on: gravity feed-forward only (brake-like); the move stops short.
  EXPECT_NE(log.faults[log.fault_cycle] & (static_cast<int>(FaultCode::SensorStuck) |
                                           static_cast<int>(FaultCode::TrackingError)),
            0)
      << fault_name(log.first_fault);
  EXPECT_LT(std::abs(log.q(2999, 1)), 3.1);
  EXPECT_LT(log.qd.col(1).tail(500).cwiseAbs().maxCoeff(), 1.0);
}

TEST(SafeState, BangBangPidIsStoppedAsDivergence) {
  auto loop = config("paper3_pid.yaml", "controller: {type: pid, kp: 1000000, ki: 0, kd: 0}\n").make_loop();
  loop->run(3000);
  const LoopLog& log = loop->log();
  ASSERT_TRUE(loop->in_safe_state());
  const int diverging = static_cast<int>(FaultCode::OverSpeed) | static_cast<int>(FaultCode::Saturation) |
                        static_cast<int>(FaultCode::TrackingError) | static_cast<int>(FaultCode::SensorImplausible);
  EXPECT_NE(static_cast<int>(log.first_fault) & diverging, 0) << fault_name(log.first_fault);
  EXPECT_LT(log.fault_cycle, 250);
  // The hold brings the arm to rest: no speed beyond 0.1 rad/s in the last second.
  EXPECT_LT(log.qd.bottomRows(1000).cwiseAbs().maxCoeff(), 0.1);
}

TEST(SafeState, NanAtCycleZeroHoldsGently) {
  for (const char* side : {"link", "motor"}) {
    SCOPED_TRACE(side);
    auto loop = config("paper3_pid.yaml", testing::sensor_fault("sensor_nan", side, 1, 0.0, 0.003)).make_loop();
    loop->run(3000);
    expect_survived(*loop, FaultCode::SensorNan, 0);
    const LoopLog& log = loop->log();
    // No speed spike from a stale previous value: the hold torque stays near gravity.
    for (int k = 0; k < 20; ++k) EXPECT_LT(std::abs(log.tau(k, 1)), 2.0) << k;
    for (int j = 0; j < 3; ++j) EXPECT_LT(testing::drift(log, j, 0), kHoldTolerance) << j;
  }
}

TEST(SafeState, ResetClearsEveryDetectorAndTheSpeedFilter) {
  for (const char* faults :
       {"faults: [{type: sensor_nan, joint: 1, start: 0.0, stop: 0.003}]\n",
        "faults: [{type: sensor_stuck, encoder: motor, joint: 2, start: 0.5}]\n",
        "faults: [{type: sensor_missing, encoder: motor, joint: 2, start: 0.5}]\n"}) {
    SCOPED_TRACE(faults);
    auto loop = config("paper3_pid.yaml", faults).make_loop();
    loop->run(3000);
    const LoopLog first = loop->log();
    loop->reset();
    loop->run(3000);
    EXPECT_TRUE(same_log(first, loop->log()));
    EXPECT_EQ(first.fault_cycle, loop->log().fault_cycle);
  }
}

// On quantized encoders a joint at rest repeats both values: not a stuck pair (the check of two frozen
// encoders is off there). A tuned PID plan whose hold the check took for one, at 4096 counts/rev.
TEST(SafeState, QuantizedEncodersAtRestAreNotStuck) {
  io::LoopConfig c = config("paper3_pid_plan.yaml");
  c.options.sensors.quantization = 2.0 * M_PI / 4096.0;
  auto loop = c.make_loop();
  loop->run(c.options.steps);
  EXPECT_EQ(loop->log().fault_cycle, -1) << fault_name(loop->log().first_fault);
}

TEST(SafeState, SafeStateIsAllocationFree) {
  // A stuck motor encoder (the joint observer), a NaN link encoder and two stuck encoders of one joint.
  auto loop = config("paper3_fnn.yaml", "faults: [{type: sensor_stuck, encoder: motor, joint: 2, start: 0.2},"
                                        " {type: sensor_stuck, encoder: link, joint: 1, start: 0.3},"
                                        " {type: sensor_stuck, encoder: motor, joint: 1, start: 0.3},"
                                        " {type: sensor_nan, encoder: link, joint: 0, start: 0.5}]\n")
                  .make_loop();
  loop->run(10);
  testing::AllocationCounter counter;
  loop->run(2990);
  loop->reset();
  loop->run(3000);
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_TRUE(loop->in_safe_state());
}

TEST(SafeState, ThresholdsAreValidatedAndCanBeTurnedOff) {
  for (const auto& [extra, error] : std::vector<std::pair<std::string, std::string>>{
           {"{deflection_limit: 0.5}", "safety.deflection_limit: must be > 1 (inf: off), got 0.5"},
           {"{stuck_torque: 1.5}", "safety.stuck_torque: must be in (0, 1], got 1.5"},
           {"{speed_limit: .nan}", "safety.speed_limit: must be > 0 (inf: off), got nan"},
           {"{tracking_limit: 0}", "safety.tracking_limit: must be > 0 rad (inf: off), got 0"},
           {"{saturation_time: -1}", "safety.saturation_time: must be > 0 s (inf: off), got -1"},
           {"{stuck_time: 0}", "safety.stuck_time: must be > 0 s (inf: off), got 0"},
           {"{hold_growth_limit: 1}", "safety.hold_growth_limit: must be > 1 (inf: off), got 1"},
           {"{hold_growth_time: .nan}", "safety.hold_growth_time: must be > 0 s (inf: off), got nan"}}) {
    testing::expect_invalid([&, extra = extra] { config("paper3_pid.yaml", "safety: " + extra + "\n"); }, error);
  }
  // Every check off: the bang-bang PID runs on without a fault, as it did before the checks.
  auto loop = config("paper3_pid.yaml",
                     "controller: {type: pid, kp: 1000000, ki: 0, kd: 0}\n"
                     "safety: {deflection_limit: .inf, stuck_time: .inf, speed_limit: .inf, hold_speed_limit: .inf, tracking_limit: .inf,"
                     " saturation_time: .inf}\n")
                  .make_loop();
  loop->run(3000);
  EXPECT_EQ(loop->log().first_fault, FaultCode::None);
}

}  // namespace
}  // namespace psofnn
