// Time per control step (reference, sensors, controller, safety checks, RK4 plant, log with
// forward kinematics) for paper3 rigid/flexible x PID/computed-torque/FNN and for arm7, beside
// one KDL ChainIdSolver_RNE call on the same robot for the ratio. Components are timed too.
#include <benchmark/benchmark.h>

#include <kdl/chainidsolver_recursive_newton_euler.hpp>

#include "psofnn/io/loop_config.hpp"
#include "psofnn/io/robot_file.hpp"

namespace {

using namespace psofnn;

const std::string kData = PSOFNN_DATA;

// arm7 needs gains that hold its 26 N m of gravity: the planner's bandwidth defaults at arm7's start
// pose, rounded (with paper3's gains it falls and over_speed stops the loop).
std::string controller_yaml(const std::string& type, bool arm7) {
  const std::string kp = arm7 ? "[1500, 3400, 700, 760, 15, 10, 0.33]" : "40";
  const std::string ki = arm7 ? "[760, 1700, 350, 380, 7.5, 5.3, 0.17]" : "20";
  const std::string kd = arm7 ? "[48, 110, 22, 24, 0.48, 0.33, 0.011]" : "1.0";
  if (type == "pid") return "{type: pid, kp: " + kp + ", ki: " + ki + ", kd: " + kd + "}";
  if (type == "computed_torque") return "{type: computed_torque, kp: 400, kd: 40, motor_kp: 40, motor_kd: 1.0}";
  return "{type: fnn, kp: " + kp + ", kd: " + kd + ", learning_rate: 0.001, network: {rules: 15, seed: 3}}";
}

// The paper3 scenario of docs/design.md §5 (payload, ripple, encoder noise) or an arm7 move.
io::LoopConfig scenario(const std::string& robot, bool flexible, const std::string& controller) {
  const bool arm7 = robot == "arm7";
  const std::string reference =
      arm7 ? "{type: quintic, q0: [0, 0.3, 0, -1.2, 0, 0.8, 0], qf: [0.6, 0.6, 0.3, -0.8, 0.2, 1.0, 0.3], duration: 1.5}"
           : "{type: quintic, q0: [0, 0.3, -0.6], qf: [1.0, 0.9, -1.2], duration: 1.5}";
  const std::string text = "robot: " + kData + "/" + robot + ".yaml\n" +
                           "plant: {flexible: " + (flexible ? "true" : "false") + ", payload: 0.1}\n" +
                           "sensors: {noise: 2.0e-5, seed: 1}\n"
                           "disturbances: {torques: [{type: sine, amplitude: 0.05, frequency_hz: 3, stop: 1.5},\n"
                           "                         {type: sine, amplitude: 0.02, frequency_hz: 7, stop: 1.5}]}\n"
                           "controller: " + controller_yaml(controller, arm7) + "\n" +
                           "reference: " + reference + "\nperiod: 0.001\nsteps: 3000\n";
  return io::parse_loop_config(text);
}

void control_step(benchmark::State& state, const std::string& robot, bool flexible, const std::string& controller) {
  const io::LoopConfig config = scenario(robot, flexible, controller);
  auto loop = config.make_loop();
  for (auto _ : state) {
    if (loop->step() == LoopStatus::LogFull) {
      state.PauseTiming();
      loop->reset();
      state.ResumeTiming();
    }
  }
  if (loop->log().first_fault != FaultCode::None) state.SkipWithError("the loop faulted");
}

void kdl_rnea(benchmark::State& state, const std::string& robot) {
  const RobotModel model = io::load_robot(kData + "/" + robot + ".yaml");
  const KDL::Chain& chain = model.chain();
  KDL::ChainIdSolver_RNE solver(chain, KDL::Vector(0, 0, -9.81));
  const unsigned n = chain.getNrOfJoints();
  KDL::JntArray q(n), qd(n), qdd(n), tau(n);
  for (unsigned i = 0; i < n; ++i) {
    q(i) = 0.1 * (i + 1);
    qd(i) = 0.2;
    qdd(i) = -0.3;
  }
  KDL::Wrenches wrenches(chain.getNrOfSegments(), KDL::Wrench::Zero());
  for (auto _ : state) {
    solver.CartToJnt(q, qd, qdd, wrenches, tau);
    benchmark::DoNotOptimize(tau.data.data());
  }
}

// Components of the paper3 flexible FNN step.
void plant_advance(benchmark::State& state, bool flexible) {
  RobotModel model = io::load_robot(kData + "/paper3.yaml");
  if (!flexible) model = model.rigid();
  Plant plant(model);
  VectorJ tau(3), zero = VectorJ::Zero(3);
  tau << 0.01, 0.8, 0.15;
  int k = 0;
  for (auto _ : state) {
    plant.advance(tau, zero, zero, 1e-3);
    if (++k == 3000) {
      plant.reset(zero);
      k = 0;
    }
  }
}

void fnn_compute(benchmark::State& state, double learning_rate) {
  const RobotModel model = io::load_robot(kData + "/paper3.yaml");
  FuzzyNeuralNetwork net(6, 15, 3, 3);
  net.initialize_from_ranges(Eigen::VectorXd::Constant(6, -0.05), Eigen::VectorXd::Constant(6, 0.05));
  VectorJ kp = VectorJ::Constant(3, 40.0), kd = VectorJ::Constant(3, 1.0);
  FnnController fnn(model, net, FnnControllerOptions{kp, kd, learning_rate, true});
  TrajectorySample ref;
  QuinticTrajectory move((Eigen::VectorXd(3) << 0, 0.3, -0.6).finished(), (Eigen::VectorXd(3) << 1, 0.9, -1.2).finished(), 1.5);
  move.sample(0.7, ref);
  // Two measurements alternate, as in a loop no two cycles see the same input.
  Measurement m[2] = {{ref.q, ref.qd, ref.q, ref.qd}, {ref.q, ref.qd, ref.q, ref.qd}};
  m[0].q[1] += 0.01;
  m[1].q[1] += 0.0101;
  int k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(fnn.compute(ref, m[k & 1], 1e-3).data());
    // The measurement never answers the learning here: restart as the loop does after a run.
    if (++k == 3000) {
      fnn.reset();
      k = 0;
    }
  }
}

// What the loop logs per cycle: the frame origins and tool point at the plant's q. The loop
// computes them from the plant's own placements, which the plant's next RK4 stage then reuses;
// here q alternates, so the joint placements are recomputed every call (the full cost).
void log_kinematics(benchmark::State& state) {
  const RobotModel model = io::load_robot(kData + "/paper3.yaml");
  Dynamics dyn(model);
  VectorJ q[2] = {VectorJ(3), VectorJ(3)};
  q[0] << 0.3, 0.6, -0.9;
  q[1] << 0.31, 0.59, -0.91;
  int k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(dyn.frame_origins(q[k ^= 1]).data());
    benchmark::DoNotOptimize(dyn.tool_position.data());
  }
}

}  // namespace

BENCHMARK_CAPTURE(control_step, paper3_rigid_pid, "paper3", false, "pid");
BENCHMARK_CAPTURE(control_step, paper3_rigid_computed_torque, "paper3", false, "computed_torque");
BENCHMARK_CAPTURE(control_step, paper3_rigid_fnn, "paper3", false, "fnn");
BENCHMARK_CAPTURE(control_step, paper3_flexible_pid, "paper3", true, "pid");
BENCHMARK_CAPTURE(control_step, paper3_flexible_computed_torque, "paper3", true, "computed_torque");
BENCHMARK_CAPTURE(control_step, paper3_flexible_fnn, "paper3", true, "fnn");
BENCHMARK_CAPTURE(control_step, arm7_pid, "arm7", false, "pid");
BENCHMARK_CAPTURE(control_step, arm7_fnn, "arm7", false, "fnn");
BENCHMARK_CAPTURE(kdl_rnea, paper3, "paper3");
BENCHMARK_CAPTURE(kdl_rnea, arm7, "arm7");
BENCHMARK_CAPTURE(plant_advance, paper3_rigid, false);
BENCHMARK_CAPTURE(plant_advance, paper3_flexible, true);
BENCHMARK_CAPTURE(fnn_compute, learning_off, 0.0);
BENCHMARK_CAPTURE(fnn_compute, learning_on, 0.001);
BENCHMARK(log_kinematics);

BENCHMARK_MAIN();
