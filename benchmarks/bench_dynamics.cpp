// Kinematics and dynamics: ours and KDL's solvers on the same robots, in one binary.
#include <benchmark/benchmark.h>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfdsolver_recursive_newton_euler.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include <random>

#include "psofnn/algorithm/dynamics.hpp"
#include "psofnn/algorithm/kinematics.hpp"
#include "psofnn/io/robot_file.hpp"

using namespace psofnn;

namespace {

const RobotModel& robot(int which) {
  static const RobotModel paper3 = io::load_robot(PSOFNN_DATA "/paper3.yaml");
  static const RobotModel arm7 = io::load_robot(PSOFNN_DATA "/arm7.yaml");
  return which == 0 ? paper3 : arm7;
}

// Two states, alternated every call, so that no solver can reuse work from the previous call.
struct State {
  explicit State(int n, int seed = 7) : q(n), qd(n), qdd(n), kq(n), kqd(n), kqdd(n), ktau(n) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int i = 0; i < n; ++i) {
      q(i) = u(rng);
      qd(i) = u(rng);
      qdd(i) = u(rng);
    }
    kq.data = q;
    kqd.data = qd;
    kqdd.data = qdd;
  }
  VectorJ q, qd, qdd;
  KDL::JntArray kq, kqd, kqdd, ktau;
};

struct States {
  explicit States(int n) : pair{State(n, 7), State(n, 8)} {}
  State& next() { return pair[flip ^= 1]; }
  State pair[2];
  int flip = 0;
};

KDL::Vector kdl_gravity(const RobotModel& m) { return KDL::Vector(m.gravity().x(), m.gravity().y(), m.gravity().z()); }

void set_label(benchmark::State& s, int which) { s.SetLabel(which == 0 ? "paper3" : "arm7"); }

void BM_Ours_Rnea(benchmark::State& s) {
  const RobotModel& m = robot(s.range(0));
  Dynamics dyn(m);
  States xs(m.dof());
  for (auto _ : s) {
    State& x = xs.next();
    benchmark::DoNotOptimize(dyn.inverse_dynamics(x.q, x.qd, x.qdd).data());
  }
  set_label(s, s.range(0));
}

void BM_Kdl_Rnea(benchmark::State& s) {
  const RobotModel& m = robot(s.range(0));
  KDL::ChainIdSolver_RNE solver(m.chain(), kdl_gravity(m));
  KDL::Wrenches wrenches(m.chain().getNrOfSegments(), KDL::Wrench::Zero());
  States xs(m.dof());
  for (auto _ : s) {
    State& x = xs.next();
    benchmark::DoNotOptimize(solver.CartToJnt(x.kq, x.kqd, x.kqdd, wrenches, x.ktau));
  }
  set_label(s, s.range(0));
}

void BM_Ours_Crba(benchmark::State& s) {
  const RobotModel& m = robot(s.range(0));
  Dynamics dyn(m);
  States xs(m.dof());
  for (auto _ : s) {
    State& x = xs.next();
    benchmark::DoNotOptimize(dyn.mass_matrix(x.q).data());
  }
  set_label(s, s.range(0));
}

void BM_Kdl_Crba(benchmark::State& s) {
  const RobotModel& m = robot(s.range(0));
  KDL::ChainDynParam param(m.chain(), kdl_gravity(m));
  KDL::JntSpaceInertiaMatrix mass(m.dof());
  States xs(m.dof());
  for (auto _ : s) {
    State& x = xs.next();
    benchmark::DoNotOptimize(param.JntToMass(x.kq, mass));
  }
  set_label(s, s.range(0));
}

void BM_Ours_ForwardDynamics(benchmark::State& s) {
  const RobotModel& m = robot(s.range(0));
  Dynamics dyn(m);
  States xs(m.dof());
  for (auto _ : s) {
    State& x = xs.next();
    benchmark::DoNotOptimize(dyn.forward_dynamics(x.q, x.qd, x.qdd).data());
  }
  set_label(s, s.range(0));
}

void BM_Kdl_ForwardDynamics(benchmark::State& s) {
  const RobotModel& m = robot(s.range(0));
  KDL::ChainFdSolver_RNE solver(m.chain(), kdl_gravity(m));
  KDL::Wrenches wrenches(m.chain().getNrOfSegments(), KDL::Wrench::Zero());
  States xs(m.dof());
  for (auto _ : s) {
    State& x = xs.next();
    benchmark::DoNotOptimize(solver.CartToJnt(x.kq, x.kqd, x.kqdd, wrenches, x.ktau));
  }
  set_label(s, s.range(0));
}

void BM_Ours_Fk(benchmark::State& s) {
  const RobotModel& m = robot(s.range(0));
  Kinematics kin(m);
  States xs(m.dof());
  for (auto _ : s) {
    State& x = xs.next();
    benchmark::DoNotOptimize(kin.tool_pose(x.q).data());
  }
  set_label(s, s.range(0));
}

void BM_Kdl_Fk(benchmark::State& s) {
  const RobotModel& m = robot(s.range(0));
  KDL::ChainFkSolverPos_recursive fk(m.chain());
  KDL::Frame f;
  States xs(m.dof());
  for (auto _ : s) {
    State& x = xs.next();
    benchmark::DoNotOptimize(fk.JntToCart(x.kq, f));
  }
  set_label(s, s.range(0));
}

void BM_Ours_Jacobian(benchmark::State& s) {
  const RobotModel& m = robot(s.range(0));
  Kinematics kin(m);
  States xs(m.dof());
  for (auto _ : s) {
    State& x = xs.next();
    benchmark::DoNotOptimize(kin.compute_jacobian(x.q).data());
  }
  set_label(s, s.range(0));
}

void BM_Kdl_Jacobian(benchmark::State& s) {
  const RobotModel& m = robot(s.range(0));
  KDL::ChainJntToJacSolver solver(m.chain());
  KDL::Jacobian jac(m.dof());
  States xs(m.dof());
  for (auto _ : s) {
    State& x = xs.next();
    benchmark::DoNotOptimize(solver.JntToJac(x.kq, jac));
  }
  set_label(s, s.range(0));
}

}  // namespace

BENCHMARK(BM_Ours_Rnea)->Arg(0)->Arg(1);
BENCHMARK(BM_Kdl_Rnea)->Arg(0)->Arg(1);
BENCHMARK(BM_Ours_Crba)->Arg(0)->Arg(1);
BENCHMARK(BM_Kdl_Crba)->Arg(0)->Arg(1);
BENCHMARK(BM_Ours_ForwardDynamics)->Arg(0)->Arg(1);
BENCHMARK(BM_Kdl_ForwardDynamics)->Arg(0)->Arg(1);
BENCHMARK(BM_Ours_Fk)->Arg(0)->Arg(1);
BENCHMARK(BM_Kdl_Fk)->Arg(0)->Arg(1);
BENCHMARK(BM_Ours_Jacobian)->Arg(0)->Arg(1);
BENCHMARK(BM_Kdl_Jacobian)->Arg(0)->Arg(1);
BENCHMARK_MAIN();
