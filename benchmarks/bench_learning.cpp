// Learning components: one FNN control cycle (N = 6, M = 15, K = 3) and PSO throughput in
// objective evaluations per second, built-in functions and a >= 10 us objective, 1 vs 2 threads.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "psofnn/learning/fnn.hpp"
#include "psofnn/learning/objectives.hpp"
#include "psofnn/learning/pso.hpp"

namespace {

using psofnn::AdaptivePso;
using psofnn::BenchmarkFunction;
using psofnn::FuzzyNeuralNetwork;

Eigen::VectorXd random_vector(std::mt19937_64& rng, Eigen::Index n) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd v(n);
  for (Eigen::Index i = 0; i < n; ++i) v[i] = u(rng);
  return v;
}

FuzzyNeuralNetwork control_network() {
  FuzzyNeuralNetwork net(6, 15, 3, 1);
  std::mt19937_64 rng(2);
  Eigen::VectorXd p = net.parameters();
  p.tail(45) = random_vector(rng, 45);
  net.set_parameters(p);
  return net;
}

// Two inputs in turn: a repeated input would only return the stored pass.
void BM_FnnForward(benchmark::State& state) {
  FuzzyNeuralNetwork net = control_network();
  std::mt19937_64 rng(3);
  const Eigen::VectorXd inputs[2] = {random_vector(rng, 6), random_vector(rng, 6)};
  int k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(net.forward(inputs[k ^= 1]).data());
}
BENCHMARK(BM_FnnForward);

// One control cycle of online learning: the torque for this state, then the feedback-error update.
void BM_FnnForwardUpdate(benchmark::State& state) {
  FuzzyNeuralNetwork net = control_network();
  std::mt19937_64 rng(3);
  const Eigen::VectorXd x = random_vector(rng, 6), error = 1e-3 * random_vector(rng, 3);
  for (auto _ : state) {
    benchmark::DoNotOptimize(net.forward(x).data());
    net.train_with_output_error(x, error, 1e-4);
  }
}
BENCHMARK(BM_FnnForwardUpdate);

void BM_FnnTrainStep(benchmark::State& state) {
  FuzzyNeuralNetwork net = control_network();
  std::mt19937_64 rng(3);
  const Eigen::VectorXd x = random_vector(rng, 6), target = random_vector(rng, 3);
  for (auto _ : state) benchmark::DoNotOptimize(net.train_step(x, target, 1e-4));
}
BENCHMARK(BM_FnnTrainStep);

constexpr int kDimension = 30;
constexpr int kIterations = 300;

psofnn::PsoOptions pso_options(int threads) {
  psofnn::PsoOptions o;
  o.iterations = kIterations;
  o.threads = threads;
  o.inertia = psofnn::InertiaRule::Adaptive;
  return o;
}

// Evaluations per second of a whole 30-D, 30-particle run, updates included.
void BM_PsoBuiltin(benchmark::State& state, const char* name) {
  const BenchmarkFunction f = BenchmarkFunction::from_name(name);
  const auto [lo, hi] = f.domain();
  AdaptivePso pso(Eigen::VectorXd::Constant(kDimension, lo), Eigen::VectorXd::Constant(kDimension, hi),
                  pso_options(static_cast<int>(state.range(0))));
  const psofnn::PsoObjective objective = [&f](const Eigen::Ref<const Eigen::VectorXd>& x, int) { return f(x); };
  int evaluations = 0;
  for (auto _ : state) evaluations += pso.minimize(objective).evaluations;
  state.SetItemsProcessed(evaluations);
}
BENCHMARK_CAPTURE(BM_PsoBuiltin, sphere, "sphere")->Arg(1)->Arg(2)->UseRealTime();
BENCHMARK_CAPTURE(BM_PsoBuiltin, rosenbrock, "rosenbrock")->Arg(1)->Arg(2)->UseRealTime();
BENCHMARK_CAPTURE(BM_PsoBuiltin, rastrigin, "rastrigin")->Arg(1)->Arg(2)->UseRealTime();
BENCHMARK_CAPTURE(BM_PsoBuiltin, ackley, "ackley")->Arg(1)->Arg(2)->UseRealTime();

// A planner-like objective: fit the 45 output weights of a per-worker FNN (N = 6, M = 15, K = 3)
// to 100 samples, about 20 us per evaluation.
class FnnFitObjective {
 public:
  explicit FnnFitObjective(int workers)
      : networks_(static_cast<std::size_t>(workers), control_network()),
        parameters_(static_cast<std::size_t>(workers), control_network().parameters()) {
    std::mt19937_64 rng(4);
    for (int s = 0; s < 100; ++s) {
      inputs_.push_back(random_vector(rng, 6));
      targets_.push_back(random_vector(rng, 3));
    }
  }
  double operator()(const Eigen::Ref<const Eigen::VectorXd>& weights, int worker) {
    FuzzyNeuralNetwork& net = networks_[static_cast<std::size_t>(worker)];
    Eigen::VectorXd& p = parameters_[static_cast<std::size_t>(worker)];
    p.tail(weights.size()) = weights;
    net.set_parameters(p);
    double sum = 0.0;
    for (std::size_t s = 0; s < inputs_.size(); ++s) sum += (net.forward(inputs_[s]) - targets_[s]).squaredNorm();
    return sum;
  }

 private:
  std::vector<FuzzyNeuralNetwork> networks_;  // one network and parameter buffer per worker
  std::vector<Eigen::VectorXd> parameters_;
  std::vector<Eigen::VectorXd> inputs_, targets_;
};

void BM_FnnFitObjectiveAlone(benchmark::State& state) {
  FnnFitObjective objective(1);
  std::mt19937_64 rng(5);
  const Eigen::VectorXd w = random_vector(rng, 45);
  for (auto _ : state) benchmark::DoNotOptimize(objective(w, 0));
}
BENCHMARK(BM_FnnFitObjectiveAlone);

void BM_PsoCostlyObjective(benchmark::State& state) {
  psofnn::PsoOptions o = pso_options(static_cast<int>(state.range(0)));
  o.iterations = 20;
  AdaptivePso pso(Eigen::VectorXd::Constant(45, -2.0), Eigen::VectorXd::Constant(45, 2.0), o);
  FnnFitObjective objective(pso.max_workers());
  const psofnn::PsoObjective f = [&objective](const Eigen::Ref<const Eigen::VectorXd>& x, int worker) {
    return objective(x, worker);
  };
  int evaluations = 0;
  for (auto _ : state) evaluations += pso.minimize(f).evaluations;
  state.SetItemsProcessed(evaluations);
}
BENCHMARK(BM_PsoCostlyObjective)->Arg(1)->Arg(2)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
