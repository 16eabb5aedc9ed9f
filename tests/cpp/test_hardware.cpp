// The loop's boundary to the robot: a loop around any Hardware runs the same cycle as around its
// own simulated world (read, supervise, control, check, record, write), and what it commands, the
// brakes included, reaches the robot.
#include <gtest/gtest.h>

#include <memory>

#include "psofnn/control/control_loop.hpp"
#include "psofnn/io/loop_config.hpp"
#include "support.hpp"

namespace psofnn {
namespace {

using testing::config;

// A robot the loop cannot tell from another Hardware: a simulated world behind a forwarding
// boundary that counts what crosses it, and can report a diverged plant from a given cycle.
class Forwarding final : public Hardware {
 public:
  Forwarding(const io::LoopConfig& c, int diverge_at = -1)
      : world_(*c.robot, c.options.plant, c.options.sensors, c.options.faults, c.options.disturbances),
        diverge_at_(diverge_at) {}
  int dof() const override { return world_.dof(); }
  void reset(const VectorJ& q_start, VectorJ& q, VectorJ& theta) override {
    world_.reset(q_start, q, theta);
    reads = writes = braked_cycles = 0;
  }
  void read(double t, EncoderSample& sample) noexcept override {
    ++reads;
    world_.read(t, sample);
  }
  HardwareStatus write(double t, double period, const HardwareCommand& command) noexcept override {
    if (command.brake.any()) ++braked_cycles;
    if (writes++ == diverge_at_) return HardwareStatus::Diverged;
    return world_.write(t, period, command);
  }
  void record(LoopLog& log, int k) noexcept override { world_.record(log, k); }

  int reads = 0, writes = 0, braked_cycles = 0;

 private:
  SimulatedWorld world_;
  int diverge_at_;
};

std::unique_ptr<ControlLoop> around(const io::LoopConfig& c, std::unique_ptr<Hardware> hardware) {
  return std::make_unique<ControlLoop>(*c.robot, *c.reference, *c.controller, c.options, std::move(hardware));
}

TEST(Hardware, ALoopAroundAnyHardwareRunsAsAroundItsOwnWorldBitForBit) {
  for (const char* name : {"paper3_fnn.yaml", "paper3_ct.yaml", "arm7_flex_pid.yaml"}) {
    SCOPED_TRACE(name);
    // Both encoders of joint 1 fail at 0.8 s: the joint is braked at once, the others held.
    const io::LoopConfig c = config(name, "faults: [{type: sensor_nan, encoder: link, joint: 1, start: 0.8}, "
                                          "{type: sensor_missing, encoder: motor, joint: 1, start: 0.8}]");
    auto own = c.make_loop();
    auto forwarding = std::make_unique<Forwarding>(c);
    Forwarding& robot = *forwarding;
    auto other = around(c, std::move(forwarding));
    EXPECT_NE(own->plant(), nullptr);
    EXPECT_EQ(other->plant(), nullptr);
    const int steps = c.options.steps;
    own->run(steps);
    other->run(steps);
    EXPECT_TRUE(testing::same_log(own->log(), other->log()));
    EXPECT_NE(own->log().first_fault, FaultCode::None);
    EXPECT_EQ(robot.reads, steps);
    EXPECT_EQ(robot.writes, steps);
    EXPECT_GT(robot.braked_cycles, 2000);
    EXPECT_TRUE(other->command().brake[1]);
  }
}

TEST(Hardware, ARobotThatReportsADivergedPlantHaltsTheLoop) {
  const io::LoopConfig c = config("paper3_pid.yaml");
  auto loop = around(c, std::make_unique<Forwarding>(c, 100));
  EXPECT_EQ(loop->run(300), 101);  // run() stops at the halt
  EXPECT_TRUE(loop->halted());
  EXPECT_EQ(loop->log().first_fault, FaultCode::PlantDiverged);
  EXPECT_EQ(loop->log().fault_cycle, 100);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(loop->step(), LoopStatus::Halted);
  EXPECT_EQ(loop->log().size, 106);
  EXPECT_EQ(loop->log().tau.row(105).norm(), 0.0);
}

TEST(Hardware, AMissingOrMismatchedRobotIsRefused) {
  const io::LoopConfig c = config("paper3_pid.yaml");
  testing::expect_invalid([&] { around(c, nullptr); }, "hardware: must be given");
  const io::LoopConfig arm7 = config("arm7_flex_pid.yaml");
  testing::expect_invalid([&] { around(c, std::make_unique<Forwarding>(arm7)); },
                          "hardware.dof: must match the robot's dof 3, got 7");
}

TEST(Hardware, TheLoopAroundAnExternalRobotAllocatesNothingInStep) {
  io::LoopConfig c = config("paper3_fnn.yaml", testing::sensor_fault("sensor_nan", "link", 2, 0.5));
  auto loop = around(c, std::make_unique<Forwarding>(c));
  loop->step();
  testing::AllocationCounter counter;
  for (int k = 1; k < c.options.steps; ++k) loop->step();
  EXPECT_EQ(counter.count(), 0u);
}

}  // namespace
}  // namespace psofnn
