// psofnn_rt against the library: the same config gives the same log, bit for bit, in one process
// or as a loop and a served robot in two; bad configs give a message naming the key and exit
// status 2.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>

#include "psofnn/io/log_csv.hpp"
#include "psofnn/io/loop_config.hpp"
#include "psofnn/io/plan_file.hpp"
#include "support.hpp"

namespace psofnn {
namespace {

namespace fs = std::filesystem;

// <build>/tests/cpp/test_rt_app -> <build>/cpp/apps/psofnn_rt
fs::path rt_path() { return fs::read_symlink("/proc/self/exe").parent_path() / "../../cpp/apps/psofnn_rt"; }

struct Result {
  int status;
  std::string output;
};

Result run_rt(const std::string& args) {
  const std::string command = rt_path().string() + " " + args + " 2>&1";
  std::FILE* pipe = popen(command.c_str(), "r");
  std::string output;
  char buffer[4096];
  while (std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) output.append(buffer, n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

class RtApp : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(rt_path())) GTEST_SKIP() << "psofnn_rt not built (PSOFNN_BUILD_APPS=OFF)";
    unsetenv("PSOFNN_DATA_DIR");  // the preset search below is the one each test sets
    dir_ = fs::temp_directory_path() / ("psofnn_rt_test_" + std::to_string(getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(RtApp, SameLogAsTheLibraryBitForBit) {
  for (const std::string name : {"paper3_fnn.yaml", "paper3_ct.yaml", "paper3_fnn_model.yaml"}) {
    SCOPED_TRACE(name);
    const std::string config = testing::data_path("control/" + name);
    const fs::path csv = dir_ / "log.csv";
    const Result r = run_rt(config + " --csv " + csv.string());
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("median"), std::string::npos) << r.output;
    auto loop = io::load_loop_config(config).make_loop();
    loop->run(loop->options().steps);
    EXPECT_TRUE(testing::same_log(loop->log(), io::load_log_csv(csv.string())));
  }
}

TEST_F(RtApp, FaultGivesStatusOneAndStepsOptionLimitsTheRun) {
  std::ofstream(dir_ / "fault.yaml")
      << "robot: " << testing::preset_path("paper3") << "\n"
      << "controller: {type: pid, kp: [40, 40, 10], kd: [1, 1, 0.3]}\n"
      << "reference: {type: quintic, q0: [0, 0.3, -0.6], qf: [1.0, 0.9, -1.2], duration: 1.5}\n"
      << "faults: [{type: sensor_nan, joint: 0, start: 0.2}]\n";
  const Result r = run_rt((dir_ / "fault.yaml").string() + " --steps 400 --csv " + (dir_ / "f.csv").string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("fault: sensor_nan at cycle 200"), std::string::npos) << r.output;
  const LoopLog log = io::load_log_csv((dir_ / "f.csv").string());
  EXPECT_EQ(log.size, 400);
  EXPECT_EQ(log.first_fault, FaultCode::SensorNan);
  EXPECT_EQ(log.fault_cycle, 200);
}

TEST_F(RtApp, BadConfigNamesTheKeyAndExitsWithTwo) {
  std::ofstream(dir_ / "bad.yaml") << "robot: " << testing::preset_path("paper3") << "\n"
                                   << "controller: {type: pid, kp: [40, 40, -1], kd: 1}\n"
                                   << "reference: {type: quintic, q0: [0, 0, 0], qf: [1, 1, 1], duration: 1}\n";
  Result r = run_rt((dir_ / "bad.yaml").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("controller.kp[2]: must be finite and >= 0, got -1"), std::string::npos) << r.output;
  std::ofstream(dir_ / "broken.yaml") << "robot: [unclosed\n";
  r = run_rt((dir_ / "broken.yaml").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("invalid YAML"), std::string::npos) << r.output;
  r = run_rt((dir_ / "missing.yaml").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(run_rt("").status, 2);
  EXPECT_EQ(run_rt(testing::data_path("control/paper3_pid.yaml") + " --steps -5").status, 2);
}

// psofnn_rt reads a file as Plan.load reads it: a bad `plan:` map or a NaN hold_start is refused by
// both with the same message (before, psofnn_rt ignored `plan:` and took NaN for "unset").
TEST_F(RtApp, RefusesWhatPlanLoadRefuses) {
  const std::string parts = "robot: " + testing::preset_path("paper3") +
                            "\ncontroller: {type: pid, kp: 40, kd: 1}\n"
                            "reference: {type: quintic, q0: [0, 0, 0], qf: [1, 1, 1], duration: 1}\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"plan: {controller: pid, reference: quintic, tuned: maybe}\n", "plan.tuned"},
      {"plan: {controller: pid, reference: quintic}\n", "plan.tuned"},
      {"plan: {controller: pid, reference: quintic, tuned: true, tuning_scenarios: [{payload: -1}]}\n",
       "plan.tuning_scenarios[0]"},
      {"plan: {controller: lqr, reference: quintic, tuned: true}\n", "plan.controller"},
      {"hold_start: .nan\n", "hold_start: must be finite, got nan"}};
  for (const auto& [extra, key] : cases) {
    SCOPED_TRACE(extra);
    const fs::path file = dir_ / "plan.yaml";
    std::ofstream(file) << parts << extra;
    const Result r = run_rt(file.string() + " --steps 5");
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find(key), std::string::npos) << r.output;
    try {
      io::load_plan(file.string());
      ADD_FAILURE() << "load_plan accepted it";
    } catch (const InvalidInputError& e) {
      EXPECT_NE(r.output.find(e.what()), std::string::npos) << r.output << "\nload_plan: " << e.what();
    }
  }
}

// --csv streams: a run killed with SIGKILL leaves the rows flushed before it, bit for bit the
// library's (before, the CSV was written only at the end, so nothing was left).
TEST_F(RtApp, KilledRunKeepsItsStreamedRows) {
  const std::string config = testing::data_path("control/paper3_pid.yaml");
  const fs::path csv = dir_ / "killed.csv";
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const std::string exe = rt_path().string(), out = csv.string();
    execl(exe.c_str(), exe.c_str(), config.c_str(), "--realtime", "--steps", "60000", "--csv", out.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  // Paced at 1 kHz: wait until at least 500 rows are on disk, then kill it mid-run.
  std::size_t lines = 0;
  for (int waited = 0; waited < 300 && lines < 501; ++waited) {
    usleep(100000);
    std::ifstream in(csv);
    lines = static_cast<std::size_t>(std::count(std::istreambuf_iterator<char>(in), {}, '\n'));
  }
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "psofnn_rt ended before it was killed";
  ASSERT_GE(lines, 501u) << "fewer than 500 rows were written within 30 s";
  const LoopLog kept = io::load_log_csv(csv.string(), true);
  EXPECT_GE(kept.size, 500);
  EXPECT_LT(kept.size, 60000);
  io::LoopConfig whole = io::load_loop_config(config);
  whole.options.steps = kept.size;
  auto loop = whole.make_loop();
  loop->run(kept.size);
  EXPECT_TRUE(testing::same_log(loop->log(), kept));
}

// A psofnn_rt --serve process: its pid and the endpoint it printed once ready (-1 and the output
// when it printed none within 5 s).
struct Server {
  pid_t pid = -1;
  std::string endpoint;
};

Server serve(const std::string& config, const std::string& at, const fs::path& output) {
  const pid_t child = fork();
  if (child == 0) {
    const std::string exe = rt_path().string();
    if (!std::freopen(output.c_str(), "w", stdout)) _exit(127);
    execl(exe.c_str(), exe.c_str(), config.c_str(), "--serve", at.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  std::string line;
  for (int waited = 0; waited < 100 && line.rfind("serving ", 0) != 0; ++waited) {
    usleep(50000);
    std::ifstream in(output);
    std::getline(in, line);
  }
  return {child, line.rfind("serving ", 0) == 0 ? line.substr(8) : line};
}

// Stops a server with SIGTERM; its exit status and what it printed.
Result stop(const Server& server, const fs::path& output) {
  kill(server.pid, SIGTERM);
  int status = 0;
  waitpid(server.pid, &status, 0);
  std::ifstream in(output);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, std::string((std::istreambuf_iterator<char>(in)), {})};
}

// psofnn_rt --serve in one process, psofnn_rt --hardware in another: the log of one process.
TEST_F(RtApp, ALoopAgainstAServedWorldInAnotherProcessGivesTheSameLog) {
  const std::string config = testing::data_path("control/paper3_fnn.yaml");
  auto own = io::load_loop_config(config).make_loop();
  own->run(own->options().steps);
  for (const std::string at : {"shm:rt-test-" + std::to_string(getpid()), std::string("udp:127.0.0.1:0")}) {
    SCOPED_TRACE(at);
    const fs::path served = dir_ / "served.txt";
    const Server server = serve(config, at, served);
    ASSERT_GT(server.pid, 0);
    const fs::path csv = dir_ / "remote.csv";
    const Result r = run_rt(config + " --hardware " + server.endpoint + " --csv " + csv.string());
    EXPECT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("link " + server.endpoint + ": requests 6001  lost 0  late 0  corrupt 0"),
              std::string::npos)
        << r.output;
    EXPECT_TRUE(testing::same_log(own->log(), io::load_log_csv(csv.string())));
    const Result stopped = stop(server, served);
    EXPECT_EQ(stopped.status, 0);
    EXPECT_NE(stopped.output.find("answered 6001 requests"), std::string::npos) << stopped.output;
  }
  Result r = run_rt(config + " --hardware tcp:x");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("--hardware: must be udp:HOST:PORT or shm:NAME, got 'tcp:x'"), std::string::npos) << r.output;
  r = run_rt(config + " --serve shm:a --hardware shm:a");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("excludes"), std::string::npos) << r.output;
  r = run_rt(config + " --hardware shm:nobody-here --hardware-timeout 0");
  EXPECT_EQ(r.status, 2);
}

// Paced at 1 kHz against a served world: a robot paused (SIGSTOP) for less than the timeout only
// delays the run (the same log); one killed (SIGKILL) mid-run faults it (its unconfirmed write halts
// it) with the CSV complete up to the halt; one restarted on the same port
// serves the next run as the first.
TEST_F(RtApp, ARobotPausedKilledOrRestartedMidRun) {
  const std::string config = testing::data_path("control/paper3_pid.yaml");
  auto own = io::load_loop_config(config).make_loop();
  own->run(own->options().steps);
  const fs::path served = dir_ / "served.txt", csv = dir_ / "paced.csv";
  Server server = serve(config, "udp:127.0.0.1:0", served);
  ASSERT_GT(server.pid, 0);
  const auto paced = [&](const std::string& timeout, const std::function<void()>& meanwhile) {
    const pid_t loop = fork();
    if (loop == 0) {
      const std::string exe = rt_path().string(), out = (dir_ / "loop.txt").string(), file = csv.string();
      if (!std::freopen(out.c_str(), "w", stdout)) _exit(127);
      execl(exe.c_str(), exe.c_str(), config.c_str(), "--realtime", "--hardware", server.endpoint.c_str(),
            "--hardware-timeout", timeout.c_str(), "--csv", file.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    usleep(1'000'000);  // a third of the 3 s run
    meanwhile();
    int status = 0;
    waitpid(loop, &status, 0);
    std::ifstream in(dir_ / "loop.txt");
    return Result{WIFEXITED(status) ? WEXITSTATUS(status) : -1, std::string((std::istreambuf_iterator<char>(in)), {})};
  };
  Result r = paced("2", [&] {
    kill(server.pid, SIGSTOP);
    usleep(300'000);
    kill(server.pid, SIGCONT);
  });
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("lost 0  late 0  corrupt 0"), std::string::npos) << r.output;
  EXPECT_TRUE(testing::same_log(own->log(), io::load_log_csv(csv.string())));
  r = paced("0.1", [&] {
    kill(server.pid, SIGKILL);
    waitpid(server.pid, nullptr, 0);
  });
  // Killed between a read and its write, the write alone is lost (hardware_lost first); otherwise the
  // read (sensor_missing), then the write.
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_TRUE(r.output.find("fault: sensor_missing") != std::string::npos ||
              r.output.find("fault: hardware_lost") != std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("the loop halted"), std::string::npos) << r.output;
  const LoopLog cut = io::load_log_csv(csv.string());
  EXPECT_GT(cut.fault_cycle, 500);
  EXPECT_EQ(cut.size, cut.fault_cycle + 1);  // the halted cycle is the last
  EXPECT_TRUE(cut.faults[cut.fault_cycle] & static_cast<std::int32_t>(FaultCode::HardwareLost));
  for (int k = 0; k < cut.fault_cycle; ++k) ASSERT_EQ(cut.q.row(k), own->log().q.row(k)) << k;
  // A new robot on the same port.
  const std::string port = server.endpoint;
  server = serve(config, port, served);
  ASSERT_EQ(server.endpoint, port);
  r = run_rt(config + " --hardware " + port + " --csv " + csv.string());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(testing::same_log(own->log(), io::load_log_csv(csv.string())));
  EXPECT_EQ(stop(server, served).status, 0);
}

TEST_F(RtApp, RobotPathIsRelativeToTheConfigAndPresetsResolve) {
  // paper3_pid.yaml names ../../../data/paper3.yaml; run it from another working directory.
  const Result r = run_rt(testing::data_path("control/paper3_pid.yaml") + " --steps 5");
  EXPECT_EQ(r.status, 0) << r.output;
  std::ofstream(dir_ / "preset.yaml") << "robot: arm7\n"
                                      << "controller: {type: pid, kp: 100, kd: 5}\n"
                                      << "reference: {type: quintic, q0: [0, 0, 0, 0, 0, 0, 0], "
                                         "qf: [0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1], duration: 1}\n";
  const Result p = run_rt((dir_ / "preset.yaml").string() + " --steps 5 --data-dir " + testing::preset_dir());
  EXPECT_EQ(p.status, 0) << p.output;
}

}  // namespace
}  // namespace psofnn
