// psofnn_rt: runs a loop config (YAML) with no Python, optionally paced in real time, prints
// cycle-time statistics and streams the log as CSV (flushed every 100 ms, so a killed run keeps
// all but its last 100 ms). With --hardware the loop runs a robot in another process (over UDP or
// shared memory) instead of its simulated world; with --serve this process is that robot: the
// config's simulated world, answering a loop's requests until SIGINT or SIGTERM.
// Exit status: 0 ran without fault (--serve: stopped), 1 ran but the loop recorded a fault, 2 bad
// usage or config, 130 stopped by SIGINT or SIGTERM (after the current cycle; statistics and CSV
// cover the cycles run).
#include <sched.h>
#include <signal.h>
#include <sys/mman.h>
#include <time.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "psofnn/io/log_csv.hpp"
#include "psofnn/io/loop_config.hpp"
#include "psofnn/io/plan_file.hpp"
#include "psofnn/io/remote_hardware.hpp"

namespace {

using psofnn::LoopLog;

volatile std::sig_atomic_t stop_signal = 0;

extern "C" void on_stop_signal(int signal) { stop_signal = signal; }

// SIGINT and SIGTERM only raise a flag: the loop finishes its cycle and the run ends cleanly.
void install_stop_handlers() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  for (const int signal : {SIGINT, SIGTERM}) sigaction(signal, &action, nullptr);
}

std::int64_t now_ns() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

timespec to_timespec(std::int64_t ns) {
  timespec ts;
  ts.tv_sec = static_cast<time_t>(ns / 1000000000);
  ts.tv_nsec = static_cast<long>(ns % 1000000000);
  return ts;
}

// Locked memory and SCHED_FIFO when permitted; a warning for each that is not.
void enter_realtime() {
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    std::fprintf(stderr, "psofnn_rt: warning: mlockall failed (%s); memory may page\n", std::strerror(errno));
  }
  sched_param param{};
  param.sched_priority = 80;
  if (sched_setscheduler(0, SCHED_FIFO, &param) != 0) {
    std::fprintf(stderr, "psofnn_rt: warning: SCHED_FIFO refused (%s); running with the normal scheduler\n",
                 std::strerror(errno));
  }
}

struct Timing {
  std::vector<double> cycle_us;  // step() durations
  int overruns = 0;              // cycles that ended after their deadline
};

// Runs until the log is full or the plant halts; paced to absolute deadlines when realtime. Each
// cycle's row is handed to the CSV stream, if any (an atomic store).
Timing run(psofnn::ControlLoop& loop, bool realtime, psofnn::io::LogCsvStream* csv) {
  Timing timing;
  timing.cycle_us.reserve(loop.options().steps);
  const auto period_ns = static_cast<std::int64_t>(loop.options().period * 1e9);
  std::int64_t deadline = now_ns();
  for (;;) {
    const std::int64_t start = now_ns();
    const psofnn::LoopStatus status = loop.step();
    const std::int64_t end = now_ns();
    if (status == psofnn::LoopStatus::LogFull) break;
    if (csv != nullptr) csv->publish(loop.log().size);
    timing.cycle_us.push_back(1e-3 * static_cast<double>(end - start));
    deadline += period_ns;
    if (end > (realtime ? deadline : start + period_ns)) ++timing.overruns;
    if (status == psofnn::LoopStatus::Halted || stop_signal != 0) break;
    if (realtime) {
      const timespec ts = to_timespec(deadline);
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR && stop_signal == 0) {
      }
    }
  }
  return timing;
}

void print_statistics(Timing timing, bool realtime) {
  std::vector<double>& c = timing.cycle_us;
  if (c.empty()) return;
  std::sort(c.begin(), c.end());
  const auto at = [&](double f) { return c[static_cast<std::size_t>(f * static_cast<double>(c.size() - 1))]; };
  std::printf("cycles %zu  step time [us]: min %.3f  median %.3f  p99 %.3f  max %.3f  overruns %d (%s)\n", c.size(),
              c.front(), at(0.5), at(0.99), c.back(), timing.overruns,
              realtime ? "paced, deadline missed" : "unpaced, step longer than the period");
}

// The presets of the installed Python package, found from where this executable lies: pip puts it in
// the environment's scripts folder (<prefix>/bin, the package in <prefix>/lib*/python3.*/{site,dist}-
// packages/psofnn), a wheel repaired by auditwheel in <site-packages>/psofnn.scripts.
void add_installed_preset_dirs(std::vector<std::string>& dirs) {
  namespace fs = std::filesystem;
  std::error_code error;
  const fs::path exe = fs::read_symlink("/proc/self/exe", error);
  if (error) return;
  const fs::path prefix = exe.parent_path().parent_path();
  std::vector<fs::path> sites{prefix};
  for (const char* lib : {"lib", "lib64"}) {
    std::vector<fs::path> versions;
    for (fs::directory_iterator it(prefix / lib, error), end; !error && it != end; it.increment(error)) {
      if (it->path().filename().string().rfind("python3", 0) == 0) versions.push_back(it->path());
    }
    std::sort(versions.begin(), versions.end());
    for (const fs::path& version : versions) {
      for (const char* site : {"site-packages", "dist-packages"}) sites.push_back(version / site);
    }
  }
  for (const fs::path& site : sites) {
    const fs::path data = site / "psofnn" / "data";
    if (fs::is_directory(data, error)) dirs.push_back(data.string());
  }
}

// --data-dir, $PSOFNN_DATA_DIR, the installed package's presets, the source tree's data/ (a build-tree
// executable; an installed one must not depend on the machine it was built on).
std::vector<std::string> preset_dirs(const std::string& data_dir) {
  std::vector<std::string> installed;
  add_installed_preset_dirs(installed);
#ifdef PSOFNN_DATA
  installed.emplace_back(PSOFNN_DATA);
#endif
  return psofnn::io::preset_search_path(data_dir.empty() ? std::vector<std::string>{} : std::vector{data_dir},
                                        installed);
}

// The config's simulated world as a robot for a loop in another process.
int serve(const psofnn::io::LoopConfig& config, const std::string& endpoint, double watchdog, double spin) {
  const psofnn::LoopOptions& o = config.options;
  psofnn::SimulatedWorld world(*config.robot, o.plant, o.sensors, o.faults, o.disturbances);
  auto transport = psofnn::io::open_transport(endpoint, psofnn::io::TransportRole::Robot, "--serve", spin);
  install_stop_handlers();
  std::printf("serving %s\n", transport->endpoint().c_str());
  std::fflush(stdout);
  const std::int64_t answered = psofnn::io::serve_robot(world, *transport, watchdog, [] { return stop_signal == 0; });
  std::printf("answered %lld requests\n", static_cast<long long>(answered));
  return 0;
}

void print_link(const psofnn::io::RemoteHardware& robot) {
  const psofnn::io::LinkCounts& c = robot.counts();
  std::printf("link %s: requests %lld  lost %lld  late %lld  corrupt %lld\n", robot.endpoint().c_str(),
              static_cast<long long>(c.requests), static_cast<long long>(c.lost), static_cast<long long>(c.late),
              static_cast<long long>(c.corrupt));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Runs a psofnn loop config (robot, plant, controller, reference) with no Python."};
  app.set_version_flag("--version", std::string("psofnn_rt ") + PSOFNN_VERSION);
  std::string config_path, csv_path, data_dir, hardware, serve_at;
  int steps = 0;
  bool realtime = false;
  double timeout = 1.0, watchdog = 1.0, spin = psofnn::io::kDefaultSpin;
  app.add_option("config", config_path, "loop config YAML (for instance a saved plan)")->required();
  app.add_option("--steps", steps, "cycles to run (default: the config's steps)")
      ->check(CLI::Range(1, psofnn::kMaxLoopSteps));
  app.add_flag("--realtime", realtime, "pace cycles to the period (absolute deadlines, SCHED_FIFO, locked memory)");
  app.add_option("--csv", csv_path, "stream the log to this CSV file (flushed every 100 ms)");
  app.add_option("--data-dir", data_dir,
                 "folder of robot presets (<name>.yaml); searched before $PSOFNN_DATA_DIR and the installed "
                 "package's presets");
  auto* hardware_option = app.add_option("--hardware", hardware,
                                         "run the robot at udp:HOST:PORT or shm:NAME (a psofnn_rt --serve, or a "
                                         "real robot's bridge) instead of the config's simulated world");
  app.add_option("--hardware-timeout", timeout, "how long each request waits for the robot's reply [s]")
      ->check(CLI::PositiveNumber)
      ->needs(hardware_option);
  auto* serve_option = app.add_option("--serve", serve_at,
                                      "be the robot: serve the config's simulated world at udp:HOST:PORT (port 0: any "
                                      "free one, printed) or shm:NAME until SIGINT or SIGTERM");
  app.add_option("--watchdog", watchdog, "with --serve: brake the robot when its loop is silent this long [s]")
      ->check(CLI::PositiveNumber)
      ->needs(serve_option);
  app.add_option("--spin", spin,
                 "with --serve shm:NAME: poll this long for the next request before sleeping [s]; longer than "
                 "the period for a loop paced in real time (it holds a core)")
      ->check(CLI::Range(0.0, 1.0))
      ->needs(serve_option);
  serve_option->excludes(hardware_option);
  for (const char* name : {"--csv", "--steps", "--realtime"}) serve_option->excludes(app.get_option(name));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    // Read as Plan.load reads it: a saved plan's `plan:` map is checked too.
    psofnn::io::LoopConfig config = psofnn::io::load_plan_config(config_path, preset_dirs(data_dir)).loop;
    if (!serve_at.empty()) return serve(config, serve_at, watchdog, spin);
    if (steps > 0) config.options.steps = steps;
    psofnn::io::RemoteHardware* remote = nullptr;
    std::unique_ptr<psofnn::ControlLoop> loop;
    if (hardware.empty()) {
      loop = config.make_loop();
    } else {
      auto robot = std::make_unique<psofnn::io::RemoteHardware>(
          *config.robot, psofnn::io::open_transport(hardware, psofnn::io::TransportRole::Loop, "--hardware"), timeout);
      remote = robot.get();
      loop = std::make_unique<psofnn::ControlLoop>(*config.robot, *config.reference, *config.controller, config.options,
                                                   std::move(robot));
    }
    // Started before SCHED_FIFO is entered, so the writer thread keeps the normal scheduler.
    std::unique_ptr<psofnn::io::LogCsvStream> csv;
    if (!csv_path.empty()) csv = std::make_unique<psofnn::io::LogCsvStream>(loop->log(), csv_path, 0.1, "--csv");
    install_stop_handlers();
    if (realtime) enter_realtime();
    print_statistics(run(*loop, realtime, csv.get()), realtime);
    if (remote != nullptr) print_link(*remote);
    const LoopLog& log = loop->log();
    if (csv) csv->finish();
    if (stop_signal != 0) {
      std::printf("stopped by %s after %d cycles\n", stop_signal == SIGINT ? "SIGINT" : "SIGTERM", log.size);
    }
    if (log.first_fault != psofnn::FaultCode::None) {
      std::printf("fault: %s at cycle %d (t = %.6f s); %s\n", psofnn::fault_name(log.first_fault), log.fault_cycle,
                  log.t[log.fault_cycle],
                  loop->halted() ? "the loop halted (nothing sent to the robot after it)"
                                 : "the loop ran on in its safe state");
    }
    if (stop_signal != 0) return 130;
    return log.first_fault != psofnn::FaultCode::None ? 1 : 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "psofnn_rt: error: %s\n", e.what());
    return 2;
  }
}
