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

// Times call(x) on alternating states of robot range(0); make(model) builds the solver and its
// buffers once, before the timing.
template <typename Make>
void time_calls(benchmark::State& s, const Make& make) {
  const RobotModel& m = robot(s.range(0));
  auto call = make(m);
  States xs(m.dof());
  for (auto _ : s) {
    State& x = xs.next();
    benchmark::DoNotOptimize(call(x));
  }
  set_label(s, s.range(0));
}

// name/0 (paper3) and name/1 (arm7).
template <typename Make>
void add(const char* name, Make make) {
  benchmark::RegisterBenchmark(name, [make](benchmark::State& s) { time_calls(s, make); })->Arg(0)->Arg(1);
}

// KDL's inverse or forward dynamics solver (both CartToJnt(q, qd, qdd or tau, external wrenches, out)),
// with no external wrench.
template <typename Solver>
auto kdl_recursive_newton_euler(const RobotModel& m) {
  return [solver = Solver(m.chain(), kdl_gravity(m)),
          wrenches = KDL::Wrenches(m.chain().getNrOfSegments(), KDL::Wrench::Zero())](State& x) mutable {
    return solver.CartToJnt(x.kq, x.kqd, x.kqdd, wrenches, x.ktau);
  };
}

// Our workspace (Dynamics or Kinematics) of the model, timed on query(workspace, x).
template <typename Workspace, typename Query>
auto ours(Query query) {
  return [query](const RobotModel& m) {
    return [workspace = Workspace(m), query](State& x) mutable { return query(workspace, x); };
  };
}

// Ours, then KDL's solver of the same quantity.
bool register_benchmarks() {
  add("BM_Ours_Rnea",
      ours<Dynamics>([](Dynamics& d, State& x) { return d.inverse_dynamics(x.q, x.qd, x.qdd).data(); }));
  add("BM_Kdl_Rnea", &kdl_recursive_newton_euler<KDL::ChainIdSolver_RNE>);
  add("BM_Ours_Crba", ours<Dynamics>([](Dynamics& d, State& x) { return d.mass_matrix(x.q).data(); }));
  add("BM_Kdl_Crba", [](const RobotModel& m) {
    return [param = KDL::ChainDynParam(m.chain(), kdl_gravity(m)),
            mass = KDL::JntSpaceInertiaMatrix(m.dof())](State& x) mutable { return param.JntToMass(x.kq, mass); };
  });
  add("BM_Ours_ForwardDynamics",
      ours<Dynamics>([](Dynamics& d, State& x) { return d.forward_dynamics(x.q, x.qd, x.qdd).data(); }));
  add("BM_Kdl_ForwardDynamics", &kdl_recursive_newton_euler<KDL::ChainFdSolver_RNE>);
  add("BM_Ours_Fk", ours<Kinematics>([](Kinematics& k, State& x) { return k.tool_pose(x.q).data(); }));
  add("BM_Kdl_Fk", [](const RobotModel& m) {
    return [fk = KDL::ChainFkSolverPos_recursive(m.chain()), f = KDL::Frame()](State& x) mutable {
      return fk.JntToCart(x.kq, f);
    };
  });
  add("BM_Ours_Jacobian", ours<Kinematics>([](Kinematics& k, State& x) { return k.compute_jacobian(x.q).data(); }));
  add("BM_Kdl_Jacobian", [](const RobotModel& m) {
    return [solver = KDL::ChainJntToJacSolver(m.chain()), jac = KDL::Jacobian(m.dof())](State& x) mutable {
      return solver.JntToJac(x.kq, jac);
    };
  });
  return true;
}

[[maybe_unused]] const bool registered = register_benchmarks();

}  // namespace

BENCHMARK_MAIN();
