// The CSV log: the documented columns, a round trip bit for bit (infinity and NaN too), what the
// reader derives, and errors that name the line and the column.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "psofnn/io/log_csv.hpp"
#include "psofnn/io/loop_config.hpp"
#include "support.hpp"

namespace psofnn {
namespace {

using testing::invalid_input;

LoopLog run_pid(int steps) {
  io::LoopConfig config = io::load_loop_config(testing::data_path("control/paper3_pid.yaml"));
  config.options.steps = steps;
  auto loop = config.make_loop();
  loop->run(steps);
  return loop->log();
}

std::string csv_of(const LoopLog& log) {
  std::ostringstream out;
  io::write_log_csv(log, out);
  return out.str();
}

TEST(LogCsv, ColumnsAreTheDocumentedOnes) {
  const std::vector<std::string> expected{
      "t",       "q_ref0",  "q_ref1",  "qd_ref0", "qd_ref1", "q0",      "q1",      "qd0",     "qd1",
      "theta0",  "theta1",  "tau0",    "tau1",    "tool_x",  "tool_y",  "tool_z",  "link0_x", "link0_y",
      "link0_z", "link1_x", "link1_y", "link1_z", "faults"};
  EXPECT_EQ(io::log_csv_columns(2), expected);
  const LoopLog log = run_pid(3);
  const std::string text = csv_of(log);
  EXPECT_EQ(text.substr(0, text.find('\n')).rfind("t,q_ref0,q_ref1,q_ref2,qd_ref0", 0), 0u);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1 + 3);
}

TEST(LogCsv, ReadsBackBitForBit) {
  const LoopLog log = run_pid(200);
  const LoopLog back = io::parse_log_csv(csv_of(log));
  EXPECT_TRUE(testing::same_log(log, back));
  EXPECT_EQ(back.dof, 3);
  EXPECT_EQ(back.period, log.period);
  EXPECT_EQ(back.first_fault, FaultCode::None);
  EXPECT_EQ(back.fault_cycle, -1);
}

TEST(LogCsv, InfinityNanAndFaultsRoundTrip) {
  LoopLog log(1, 3, 0.5);
  log.size = 3;
  log.t << 0.0, 0.5, 1.0;
  log.tau(0, 0) = std::numeric_limits<double>::infinity();
  log.tau(1, 0) = -std::numeric_limits<double>::infinity();
  log.q(2, 0) = std::numeric_limits<double>::quiet_NaN();
  log.faults << 0, 6, 1;
  const std::string text = csv_of(log);
  EXPECT_NE(text.find(",.inf,"), std::string::npos) << text;
  EXPECT_NE(text.find(",-.inf,"), std::string::npos) << text;
  EXPECT_NE(text.find(",.nan,"), std::string::npos) << text;
  const LoopLog back = io::parse_log_csv(text);
  EXPECT_EQ(back.tau(0, 0), log.tau(0, 0));
  EXPECT_EQ(back.tau(1, 0), log.tau(1, 0));
  EXPECT_TRUE(std::isnan(back.q(2, 0)));
  EXPECT_EQ(back.period, 0.5);
  EXPECT_EQ(back.first_fault, FaultCode::SensorMissing);  // the lowest bit of 6
  EXPECT_EQ(back.fault_cycle, 1);
}

TEST(LogCsv, HeaderOnlyIsAnEmptyLog) {
  const std::string text = csv_of(run_pid(1));
  const LoopLog back = io::parse_log_csv(text.substr(0, text.find('\n') + 1));
  EXPECT_EQ(back.size, 0);
  EXPECT_EQ(back.period, 0.0);
}

TEST(LogCsv, ErrorsNameTheLineAndTheColumn) {
  const std::string header = csv_of(LoopLog(1, 1, 1e-3));
  const std::string row = "0,0,0,0,0,0,0,0,0,0,0,0,0,0";
  EXPECT_EQ(invalid_input([] { io::parse_log_csv("", "a.csv"); }), "a.csv: empty, expected a header line");
  EXPECT_NE(invalid_input([] { io::parse_log_csv("t,q0\n", "a.csv"); })
                .find("a.csv: line 1: not the header of a log (t,q_ref0,...,faults for 1 to 12 joints), got 't,q0'"),
            std::string::npos);
  EXPECT_EQ(invalid_input([&] { io::parse_log_csv(header + "0,1\n", "a.csv"); }),
            "a.csv: line 2: expected 14 values, got 2");
  EXPECT_EQ(invalid_input([&] { io::parse_log_csv(header + row + "\n0,0,x,0,0,0,0,0,0,0,0,0,0,0\n", "a.csv"); }),
            "a.csv: line 3: qd_ref0: not a number, got 'x'");
  EXPECT_EQ(invalid_input([&] { io::parse_log_csv(header + "0,0,0,0,0,0,0,0,0,0,0,0,0,0.5\n", "a.csv"); }),
            "a.csv: line 2: faults: not a set of fault bits, got '0.5'");
  EXPECT_NE(invalid_input([] { io::load_log_csv("/nonexistent/log.csv"); }).find("/nonexistent/log.csv"),
            std::string::npos);
  EXPECT_EQ(invalid_input([] { io::save_log_csv(LoopLog(1, 1, 1e-3), "/nonexistent/log.csv", "--csv"); }),
            "--csv: cannot write '/nonexistent/log.csv'");
}


// A row cut short by a killed writer: refused, naming the line, or left out when asked, with a note.
TEST(LogCsv, PartialLastRowIsReportedOrDropped) {
  const std::string text = csv_of(run_pid(5));
  const std::string cut = text.substr(0, text.size() - 7);
  EXPECT_EQ(invalid_input([&] { io::parse_log_csv(cut, "a.csv"); }),
            "a.csv: line 6: the last row has no line end: it was cut short while the log was written "
            "(drop_partial=true reads the rows before it)");
  std::string dropped;
  const LoopLog back = io::parse_log_csv(cut, "a.csv", true, &dropped);
  EXPECT_EQ(back.size, 4);
  EXPECT_EQ(dropped, "a.csv: line 6: the last row has no line end: it was cut short while the log was written; left out");
  const std::string path = testing::temp_path("cut.csv");
  io::write_file(path, cut, "test");
  EXPECT_NE(invalid_input([&] { io::load_log_csv(path); }).find("line 6: the last row has no line end"),
            std::string::npos);
  dropped.clear();
  EXPECT_TRUE(testing::same_log(io::load_log_csv(path, true, &dropped), back));
  EXPECT_NE(dropped.find("left out"), std::string::npos);
}

// The file reader streams: the same log as the text reader, for logs far beyond the 64 MiB a text
// file may have (shown on the line bound here; a whole line of every column is within it).
TEST(LogCsv, FileReaderStreamsAndBoundsItsLines) {
  const LoopLog log = run_pid(3000);
  const std::string path = testing::temp_path("log.csv");
  io::save_log_csv(log, path);
  EXPECT_TRUE(testing::same_log(io::load_log_csv(path), io::parse_log_csv(csv_of(log))));
  EXPECT_TRUE(testing::same_log(io::load_log_csv(path), log));
  const std::string header = csv_of(LoopLog(1, 1, 1e-3));
  io::write_file(path, header + std::string(200000, '1') + "\n", "test");
  EXPECT_NE(invalid_input([&] { io::load_log_csv(path); }).find("line 2: longer than"), std::string::npos);
  io::write_file(path, header.substr(0, header.size() - 1), "test");  // a header without its line end
  EXPECT_EQ(io::load_log_csv(path).size, 0);
  io::write_file(path, "", "test");
  EXPECT_NE(invalid_input([&] { io::load_log_csv(path); }).find("empty"), std::string::npos);
}

// The stream writes the file save_log_csv writes, byte for byte, whatever the order of publishing.
TEST(LogCsv, StreamWritesWhatSaveWrites) {
  io::LoopConfig config = io::load_loop_config(testing::data_path("control/paper3_pid.yaml"));
  auto loop = config.make_loop();
  const std::string streamed = testing::temp_path("streamed.csv"), saved = testing::temp_path("saved.csv");
  {
    io::LogCsvStream stream(loop->log(), streamed, 0.001);
    for (int k = 0; k < 3000; ++k) {
      loop->step();
      stream.publish(loop->log().size);
    }
    stream.finish();
    stream.finish();
  }
  io::save_log_csv(loop->log(), saved);
  EXPECT_EQ(io::read_file(streamed, "streamed"), io::read_file(saved, "saved"));
  EXPECT_EQ(invalid_input([&] { io::LogCsvStream(loop->log(), "/nonexistent/log.csv", 0.1, "--csv"); }),
            "--csv: cannot write '/nonexistent/log.csv'");
  EXPECT_EQ(invalid_input([&] { io::LogCsvStream(loop->log(), streamed, 0.0, "--csv"); }),
            "--csv: flush_interval: must be in (0, 60] s, got 0");
}

}  // namespace
}  // namespace psofnn
