// The safe state after every single-sensor fault, bump and divergence (docs/safety.md): a test
// matrix over the paper3 PID, computed-torque and FNN loops and arm7_flex's PID. After the fault no
// joint spins or keeps swinging (its range over the last 0.5 s of a 6 s run stays below kEndRange)
// and every joint stays inside its joint limits. The worst
// excursion from the fault-cycle angle and the worst time until every |qd| stays below 0.01 rad/s
// are printed per fault kind; docs/safety.md holds them against the goals (0.05 rad, 0.2 rad after
// a stuck motor encoder, 0.5 rad after a bump or a divergence; at rest within 1.5 s), some of which
// they miss.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "psofnn/io/loop_config.hpp"
#include "support.hpp"

namespace psofnn {
namespace {

constexpr double kRestSpeed = 0.01;    // [rad/s]
constexpr int kAfterFault = 6000;      // cycles run after the fault (6 s at 1 ms)
constexpr double kEndRange = 0.1;      // [rad] peak to peak in the last 0.5 s of the run
constexpr int kDetectionCycles = 24000;  // the longest a drift takes to trip the deflection check

using testing::config;

struct Case {
  std::string kind;  // the row of the worst-excursion table
  std::string label;
  std::vector<SensorFault> faults;
  std::vector<TorqueDisturbance> torques;
  std::string config;  // top-level keys replaced in the loop config (YAML)
  bool held = true;    // the test holds its outcome (else it is measured only)
};

struct Outcome {
  bool faulted = false;
  int fault_cycle = -1;
  double excursion = 0.0;  // largest |q - q(fault cycle)| of any joint after the fault [rad]
  double rest_time = 0.0;  // from the fault until every |qd| stays below kRestSpeed [s]
  // ... from the fault or the end of the loop's own disturbance torques, whichever is later: what no
  // hold short of a brake can stop while an external torque drives the arm [s]
  double rest_unforced = 0.0;
  double limit_overrun = 0.0;  // largest excursion beyond a joint limit over the run [rad]
  double final_range = 0.0;  // largest peak-to-peak q of any joint in the last 0.5 s [rad]
};

// Runs until the fault (or kDetectionCycles), then kAfterFault cycles more.
Outcome run_case(const std::string& loop_name, const Case& c) {
  io::LoopConfig loop_config = config(loop_name, c.config);
  const double start = !c.faults.empty() ? c.faults.front().start : !c.torques.empty() ? c.torques.front().start : 0.0;
  const int from = static_cast<int>(std::lround(start / loop_config.options.period));
  const int undisturbed = testing::undisturbed_from(loop_config.options);  // before the case's own torques
  loop_config.options.faults = c.faults;
  loop_config.options.disturbances.torques.insert(loop_config.options.disturbances.torques.end(), c.torques.begin(),
                                             c.torques.end());
  loop_config.options.steps = kDetectionCycles + kAfterFault;
  auto loop = loop_config.make_loop();
  while (!loop->in_safe_state() && loop->cycle() < kDetectionCycles) loop->step();
  loop->run(kAfterFault);
  const LoopLog& log = loop->log();
  Outcome o;
  o.faulted = log.fault_cycle >= 0;
  o.fault_cycle = o.faulted ? log.fault_cycle : from;
  const std::vector<JointLimits> limits = loop_config.robot->limits();
  const int unforced = std::max(o.fault_cycle, undisturbed);
  for (int j = 0; j < log.dof; ++j) {
    o.excursion = std::max(o.excursion, testing::drift(log, j, o.fault_cycle));
    int moving = log.size - 1;
    while (moving > o.fault_cycle && std::abs(log.qd(moving, j)) < kRestSpeed) --moving;
    o.rest_time = std::max(o.rest_time, (moving + 1 - o.fault_cycle) * log.period);
    o.rest_unforced = std::max(o.rest_unforced, std::max(0, moving + 1 - unforced) * log.period);
    const auto end = log.q.col(j).segment(log.size - 500, 500);
    o.final_range = std::max(o.final_range, end.maxCoeff() - end.minCoeff());
    const double q_max = log.q.col(j).head(log.size).maxCoeff(), q_min = log.q.col(j).head(log.size).minCoeff();
    o.limit_overrun = std::max({o.limit_overrun, q_max - limits[j].q_max, limits[j].q_min - q_min});
  }
  return o;
}

SensorFault fault(SensorFaultKind kind, bool motor, int joint, double start) {
  SensorFault f;
  f.kind = kind;
  f.motor_side = motor;
  f.joint = joint;
  f.start = start;
  return f;
}

// A jump of twice the implausible deflection, and a drift slow enough for brake_delay to bound
// what it moves a joint held on a drifting motor encoder within the 0.05 rad goal (0.02 rad/s x 2 s).
constexpr double kDriftRate = 0.02;

// Under the sanitizers each combination of the other dimensions runs on one joint, the joint turning
// with the combination: every kind, encoder, time and joint still runs, in a third of the cases.
bool runs_on(int joint, int combination, int dof) { return !testing::kSanitized || joint == combination % dof; }

std::vector<Case> sensor_cases(const RobotModel& model) {
  const SafetyOptions safety;
  const JointSprings springs = model.springs();
  const VectorJ tau_max = model.tau_max();
  const std::pair<SensorFaultKind, const char*> kinds[] = {{SensorFaultKind::Nan, "nan"},
                                                           {SensorFaultKind::Missing, "missing"},
                                                           {SensorFaultKind::Stuck, "stuck"},
                                                           {SensorFaultKind::Jump, "jump"},
                                                           {SensorFaultKind::Drift, "drift"}};
  std::vector<Case> cases;
  for (int j = 0; j < model.dof(); ++j) {
    for (bool motor : {false, true}) {
      // A rigid joint has one encoder: a jump or a drift of it is a plausible motion, seen by nothing.
      for (std::size_t k = 0; k < std::size(kinds); ++k) {
        const auto& [kind, name] = kinds[k];
        const bool redundant = springs.flexible[j];
        if (!redundant && (motor || kind == SensorFaultKind::Jump || kind == SensorFaultKind::Drift)) continue;
        const double starts[] = {0.0, 0.75, 2.0};
        for (int t = 0; t < 3; ++t) {
          if (!runs_on(j, static_cast<int>(motor) + static_cast<int>(k) + t, model.dof())) continue;
          const double start = starts[t];
          Case c;
          c.kind = std::string(motor ? "motor " : "link ") + name;
          c.label = c.kind + " joint " + std::to_string(j) + " at " + std::to_string(start) + " s";
          SensorFault f = fault(kind, motor, j, start);
          if (kind == SensorFaultKind::Jump) f.offset = 2.0 * safety.deflection_limit * tau_max[j] / springs.stiffness[j];
          if (kind == SensorFaultKind::Drift) f.rate = kDriftRate;
          c.faults = {f};
          cases.push_back(c);
        }
      }
    }
  }
  return cases;
}

// Both encoders of one joint fail together (both freezing: recognized by the whole joint's model).
std::vector<Case> double_cases(const RobotModel& model) {
  std::vector<Case> cases;
  for (int j = 0; j < model.dof(); ++j) {
    if (!model.springs().flexible[j]) continue;
    for (SensorFaultKind kind : {SensorFaultKind::Nan, SensorFaultKind::Missing, SensorFaultKind::Stuck}) {
      for (double start : {0.75, 2.0}) {
        Case c;
        c.kind = "both encoders " + std::string(name_of(kSensorFaultKindNames, kind));
        c.label = c.kind + " joint " + std::to_string(j) + " at " + std::to_string(start) + " s";
        c.faults = {fault(kind, false, j, start), fault(kind, true, j, start)};
        cases.push_back(c);
      }
    }
  }
  return cases;
}

// Link-side torque pulses up to 1.5 tau_max for up to 100 ms, in the move and in the hold.
std::vector<Case> bump_cases(const RobotModel& model) {
  std::vector<Case> cases;
  const VectorJ tau_max = model.tau_max();
  for (int j = 0; j < model.dof(); ++j) {
    for (int s = 0; s < 3; ++s) {
      const double scale = 0.5 * (s + 1);
      for (const double sign : {1.0, -1.0}) {
        for (const double duration : {0.05, 0.1}) {
          for (const double start : {0.75, 2.0}) {
            if (!runs_on(j, s + (sign < 0) + (duration > 0.07) + (start > 1.0), model.dof())) continue;
            Case c;
            c.kind = scale <= 1.0 ? "bump up to tau_max" : "bump 1.5 tau_max";
            c.label = "bump " + std::to_string(sign * scale) + " tau_max on joint " + std::to_string(j) + " for " +
                      std::to_string(duration) + " s at " + std::to_string(start) + " s";
            TorqueDisturbance d;
            d.kind = DisturbanceKind::Step;
            d.amplitude = sign * scale * tau_max[j];
            d.joint = j;
            d.start = start;
            d.stop = start + duration;
            d.side = DisturbanceSide::Link;
            c.torques = {d};
            // Beyond tau_max the pulse outweighs what the actuator (and a brake rated 2 tau_max
            // through the spring) can hold: measured only.
            c.held = scale <= 1.0;
            cases.push_back(c);
          }
        }
      }
    }
  }
  return cases;
}

// Controllers that diverge: a bang-bang PID, and computed torque and the FNN without damping.
std::vector<Case> diverging_cases(const std::string& loop_name) {
  Case c;
  c.kind = "divergence";
  if (loop_name.rfind("paper3_fnn", 0) == 0) {
    c.label = "FNN without damping at 100 times the gains";
    c.config = "controller: {type: fnn, kp: [4000, 4000, 1000], kd: [0, 0, 0], learning_rate: 0.001,"
               " network: {rules: 15, seed: 3, error_range: 0.02, rate_range: 0.2}}\n";
  } else if (loop_name.rfind("paper3_ct", 0) == 0) {
    c.label = "computed torque without damping";
    c.config = "controller: {type: computed_torque, kp: [40000, 40000, 40000], kd: [0, 0, 0], motor_kp: [40, 40, 10],"
               " motor_kd: [0, 0, 0]}\n";
  } else {
    c.label = "bang-bang PID";
    c.config = "controller: {type: pid, kp: 1000000, ki: 0, kd: 0}\n";
  }
  return {c};
}

void expect_safe(const Case& c, const Outcome& o) {
  EXPECT_LE(o.limit_overrun, 0.0) << c.label << ": beyond a joint limit";
  EXPECT_LT(o.final_range, kEndRange) << c.label << ": still moving at the end (fault cycle " << o.fault_cycle << ")";
}

// The worst excursion per kind over a loop's cases, printed for docs/safety.md.
void run_matrix(const std::string& loop_name, const std::vector<Case>& cases) {
  struct Worst {
    double excursion = 0.0, rest_time = 0.0, rest_unforced = 0.0;
    int faulted = 0, cases = 0;
    bool held = true;
  };
  std::map<std::string, Worst> worst;
  for (const Case& c : cases) {
    const Outcome o = run_case(loop_name, c);
    if (c.held) expect_safe(c, o);
    Worst& w = worst[c.kind];
    w.excursion = std::max(w.excursion, o.faulted ? o.excursion : 0.0);
    w.held = c.held;
    w.rest_time = std::max(w.rest_time, o.faulted ? o.rest_time : 0.0);
    w.rest_unforced = std::max(w.rest_unforced, o.faulted ? o.rest_unforced : 0.0);
    w.faulted += o.faulted;
    ++w.cases;
  }
  for (const auto& [kind, w] : worst) {
    std::printf("| %s | %s%s | %d of %d | %.3f rad | %.2f s | %.2f s |\n", loop_name.c_str(), kind.c_str(),
                w.held ? "" : " (measured only)", w.faulted, w.cases, w.excursion, w.rest_time, w.rest_unforced);
  }
}

class SafeStateMatrix : public ::testing::TestWithParam<std::string> {};

TEST_P(SafeStateMatrix, EverySingleSensorFault) {
  run_matrix(GetParam(), sensor_cases(*config(GetParam()).robot));
}

TEST_P(SafeStateMatrix, BothEncodersOfOneJoint) {
  const io::LoopConfig loop = config(GetParam());
  const RobotModel& model = *loop.robot;
  run_matrix(GetParam(), double_cases(model));
}

TEST_P(SafeStateMatrix, BumpsInTheMoveAndTheHold) {
  run_matrix(GetParam(), bump_cases(*config(GetParam()).robot));
}

TEST_P(SafeStateMatrix, DivergingControllers) {
  const std::vector<Case> cases = diverging_cases(GetParam());
  run_matrix(GetParam(), cases);
  EXPECT_TRUE(run_case(GetParam(), cases.front()).faulted) << cases.front().label << " does diverge";
}

// Under the sanitizers the matrix runs on one loop (and thinned, runs_on): what they look for is in the
// code paths, which paper3's PID loop takes as well.
#ifdef PSOFNN_SANITIZED
INSTANTIATE_TEST_SUITE_P(Loops, SafeStateMatrix, ::testing::Values("paper3_pid.yaml"),
#else
INSTANTIATE_TEST_SUITE_P(Loops, SafeStateMatrix,
                         ::testing::Values("paper3_pid.yaml", "paper3_ct.yaml", "paper3_fnn.yaml", "arm7_flex_pid.yaml"),
#endif
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return info.param.substr(0, info.param.find('.'));
                         });

}  // namespace
}  // namespace psofnn
