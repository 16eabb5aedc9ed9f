// A run recorded outside the loop becomes a LoopLog whose metrics are the library's: rebuilt from
// a loop's own rows it is that loop's log, bit for bit, and bad rows are refused by name.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "psofnn/control/control_loop.hpp"
#include "psofnn/control/metrics.hpp"
#include "psofnn/control/recorded_run.hpp"
#include "psofnn/io/loop_config.hpp"
#include "support.hpp"

namespace psofnn {
namespace {

RecordedRun recorded(const LoopLog& log) {
  RecordedRun run;
  run.period = log.period;
  run.q_ref = log.q_ref.topRows(log.size);
  run.q = log.q.topRows(log.size);
  run.qd = log.qd.topRows(log.size);
  run.tau = log.tau.topRows(log.size);
  run.qd_ref = log.qd_ref.topRows(log.size);
  run.theta = log.theta.topRows(log.size);
  return run;
}

TEST(RecordedRun, RebuildsALoopsLogBitForBit) {
  const io::LoopConfig c = testing::config("paper3_pid.yaml");
  auto loop = c.make_loop();
  loop->run(c.options.steps);
  const LoopLog& log = loop->log();
  ASSERT_LT(log.fault_cycle, 0);
  const LoopLog back = make_log(*c.robot, recorded(log));
  ASSERT_EQ(back.size, log.size);
  EXPECT_EQ(back.t.head(log.size), log.t.head(log.size));
  EXPECT_EQ(back.tool, log.tool.topRows(log.size));
  EXPECT_EQ(back.links, log.links.topRows(log.size));
  EXPECT_EQ(back.faults.head(log.size), log.faults.head(log.size));
  EXPECT_EQ(back.first_fault, FaultCode::None);
  const Metrics a = evaluate(back, *c.robot, loop->hold_start());
  const Metrics b = evaluate(log, *c.robot, loop->hold_start());
  EXPECT_EQ(a.tool_rms_mm, b.tool_rms_mm);
  EXPECT_EQ(a.jitter_peak_mm, b.jitter_peak_mm);
  EXPECT_EQ(a.rms_error, b.rms_error);

  RecordedRun bare = recorded(log);  // the optional rows left out are zeros
  bare.qd_ref.resize(0, 0);
  bare.theta.resize(0, 0);
  const LoopLog zeros = make_log(*c.robot, bare);
  EXPECT_TRUE(zeros.theta.isZero());
  EXPECT_TRUE(zeros.qd_ref.isZero());
  EXPECT_EQ(zeros.tool, back.tool);
}

TEST(RecordedRun, RefusesBadRowsByName) {
  const io::LoopConfig c = testing::config("paper3_pid.yaml");
  auto loop = c.make_loop();
  loop->run(20);
  const RecordedRun good = recorded(loop->log());
  const auto refused = [&](auto change) {
    RecordedRun run = good;
    change(run);
    return testing::invalid_input([&] { make_log(*c.robot, run); });
  };
  EXPECT_NE(refused([](RecordedRun& r) { r.period = 0.0; }).find("recorded run: period"), std::string::npos);
  EXPECT_NE(refused([](RecordedRun& r) { r.q_ref.resize(0, 3); }).find("recorded run: q_ref: must have at least one row"),
            std::string::npos);
  EXPECT_NE(refused([](RecordedRun& r) { r.qd.conservativeResize(19, 3); }).find("recorded run: qd: must be 20 x 3"),
            std::string::npos);
  EXPECT_NE(refused([](RecordedRun& r) { r.theta.conservativeResize(20, 2); }).find("recorded run: theta: must be 20 x 3"),
            std::string::npos);
  EXPECT_NE(refused([](RecordedRun& r) { r.tau(4, 1) = std::numeric_limits<double>::quiet_NaN(); })
                .find("recorded run: tau"),
            std::string::npos);
}

}  // namespace
}  // namespace psofnn
